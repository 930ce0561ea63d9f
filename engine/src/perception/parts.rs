//! Clusters that cannot be objects of their own, joined to the one they are part of.
//!
//! Objects stand on the support, and no two share floor space.
//!
//! - **Without a depth step.** The image search does not join neighbouring pixels of very
//!   different colours (a target standing against a box of another colour stays its own),
//!   so a label, or a painted band, cuts a box's face into clusters. Two clusters that meet
//!   in the image without a depth step (what only the colour test kept apart) are one
//!   object when one of them does not reach down to the support (the label, or the face
//!   above it) and lies on the other: most of its footprint is the other's (a label's
//!   voxels stand in the columns of the face around it). Two objects that each stand on the
//!   support stay two, whatever their colours, and so does an object seen only above a
//!   nearer one standing against it: its footprint lies behind the nearer one's, not on it.
//! - **Across a depth step.** A far part of one object can be seen apart from its front:
//!   the tall back of an L-shaped object above its low front, or the side of a bottle seen
//!   past a step in depth. Such a part is seen only behind the nearer cluster: it does not
//!   reach the support where it is seen, so what holds it up is hidden, its footprint
//!   comes within the cluster tolerance of the nearer cluster's box (no floor between them
//!   that one object's points could not span), and it has the nearer one's hue. It is
//!   joined to that cluster, the one it meets along the most pixels if several qualify.
//!   The hue tells it from a target standing against the front, which one view shows
//!   alike; a cloud without colour joins nothing across a step. A far object whose foot is
//!   in view stays its own (the real fixture's laptop behind the box standing against it),
//!   and so does one seen above a nearer one with floor between their footprints (two
//!   boxes 3.5 cm apart).

use rustc_hash::FxHashMap;

use super::cluster::{Contacts, DisjointSets};
use super::colours::hue_distance;
use super::config::PerceptionConfig;
use super::footprint::Rectangle;
use super::objects::ClusterShape;
use crate::math::{Point2, floor_i32};

/// Boundary pixels two clusters must meet along before they are weighed as one object.
pub const MIN_JOIN_PIXELS: u32 = 10;

/// The share of a part's footprint samples that must lie within a voxel of the other
/// cluster's for the part to lie on it.
pub const LIES_ON_SHARE: f32 = 0.75;

/// Farthest apart the hues of a far part and its front may be ([`hue_distance`] of their
/// mean colours): one object's colour in light and in shade. Simulated objects of distinct
/// colours were 0.57 (brown and red) to 1.33 apart (blue and red).
pub const SAME_HUE: f32 = 0.15;

/// A kept cluster as the joins weigh it: its shape and its box's footprint.
#[derive(Debug, Clone, Copy)]
pub struct Part<'a> {
    /// What the cluster contributes to its box.
    pub shape: &'a ClusterShape,
    /// Its box's footprint on the support (padded, and extended where the box was).
    pub footprint: Rectangle,
}

/// For every cluster, the cluster it is joined to (its group's first), given where the
/// kept clusters meet (`contacts`) and what they are (`None`: not kept).
pub fn join_parts(contacts: &Contacts, parts: &[Option<Part<'_>>], config: &PerceptionConfig) -> Vec<u32> {
    let part = |k: u32| parts.get(k as usize).copied().flatten();
    let stands = |s: &ClusterShape| s.bottom <= config.touch_tolerance;
    // A part that does not reach the support lies on the other.
    let lies_on = |part: &ClusterShape, other: &ClusterShape| {
        !stands(part) && share_within(&part.footprint, &other.footprint, config.voxel) >= LIES_ON_SHARE
    };
    let mut sets = DisjointSets::new(parts.len());
    for &(a, b, n) in &contacts.level {
        if let (Some(pa), Some(pb)) = (part(a), part(b))
            && n >= MIN_JOIN_PIXELS
            && (lies_on(pa.shape, pb.shape) || lies_on(pb.shape, pa.shape))
        {
            sets.union(a, b);
        }
    }
    // A far part seen only behind a nearer cluster, with no floor between them.
    let stands_against = |back: &ClusterShape, front: &Rectangle| {
        back.footprint
            .iter()
            .any(|p| front.distance_to(p) <= config.cluster_tolerance)
    };
    // Without colour there is no telling a part from a target standing against its front.
    let same_hue = |back: &ClusterShape, front: &ClusterShape| match (back.colour, front.colour) {
        (Some(b), Some(f)) => hue_distance(b, f) <= SAME_HUE,
        _ => false,
    };
    let mut best_front: Vec<Option<(u32, u32)>> = vec![None; parts.len()];
    for &(front, back, n) in &contacts.steps {
        if let (Some(f), Some(b)) = (part(front), part(back))
            && n >= MIN_JOIN_PIXELS
            && !stands(b.shape)
            && stands_against(b.shape, &f.footprint)
            && same_hue(b.shape, f.shape)
        {
            let best = &mut best_front[back as usize];
            // Steps come sorted by front: the first of the most pixels wins a tie.
            if best.is_none_or(|(_, most)| n > most) {
                *best = Some((front, n));
            }
        }
    }
    for (back, best) in best_front.iter().enumerate() {
        if let Some((front, _)) = best {
            sets.union(*front, back as u32);
        }
    }
    // Dense labels come in order of first appearance: each group's first cluster.
    let (labels, groups) = sets.labels();
    let mut first = vec![u32::MAX; groups];
    for (k, &label) in labels.iter().enumerate() {
        if first[label as usize] == u32::MAX {
            first[label as usize] = k as u32;
        }
    }
    labels.iter().map(|&label| first[label as usize]).collect()
}

/// The share of the samples of `part` that lie within `gap` of some sample of `other` (on
/// the support); 0 for an empty part.
fn share_within(part: &[Point2], other: &[Point2], gap: f32) -> f32 {
    if gap <= 0.0 || part.is_empty() {
        return 0.0;
    }
    let cell = |p: &Point2| (floor_i32(p.x / gap), floor_i32(p.y / gap));
    let mut cells: FxHashMap<(i32, i32), Vec<Point2>> = FxHashMap::default();
    for p in other {
        cells.entry(cell(p)).or_default().push(*p);
    }
    let g2 = gap * gap;
    let near = part
        .iter()
        .filter(|p| {
            let (x, y) = cell(p);
            (-1..=1).any(|dx| {
                (-1..=1).any(|dy| {
                    cells
                        .get(&(x + dx, y + dy))
                        .is_some_and(|near| near.iter().any(|q| (q - *p).norm_squared() <= g2))
                })
            })
        })
        .count();
    near as f32 / part.len() as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector2;

    fn shape(points: &[(f32, f32)], bottom: f32, colour: [u8; 3]) -> ClusterShape {
        ClusterShape {
            footprint: points.iter().map(|&(x, y)| Point2::new(x, y)).collect(),
            top: 0.2,
            bottom,
            points: 1000,
            colour: Some(colour),
            colours: Default::default(),
        }
    }

    #[test]
    fn parts_join_only_where_one_does_not_reach_the_support_and_lies_on_the_other() {
        let config = PerceptionConfig::default();
        let blue = [60, 90, 180];
        let red = [230, 40, 40];
        let shapes = [
            Some(shape(
                &[
                    (0.0, 0.30),
                    (0.01, 0.30),
                    (0.02, 0.30),
                    (0.03, 0.30),
                    (0.04, 0.30),
                    (0.05, 0.30),
                ],
                0.0,
                blue,
            )),
            // On 0's face, not reaching the support: a label.
            Some(shape(&[(0.01, 0.301), (0.04, 0.30)], 0.06, red)),
            // Beside 0, standing: an object of its own.
            Some(shape(&[(0.06, 0.30)], 0.0, red)),
            // Not reaching the support, 3.5 cm from 0: not a part of it.
            Some(shape(&[(0.0, 0.335)], 0.06, red)),
            None,
            // Above the label, not reaching the support either.
            Some(shape(&[(0.03, 0.30)], 0.12, red)),
            // Not reaching the support, against 0's back: seen above it, mostly behind it.
            Some(shape(&[(0.0, 0.312), (0.03, 0.33), (0.0, 0.35)], 0.1, red)),
        ];
        let level = |level: Vec<(u32, u32, u32)>| Contacts {
            steps: Vec::new(),
            level,
        };
        let parts: Vec<Option<Part>> = shapes.iter().map(|s| s.as_ref().map(around)).collect();
        let groups = |c: &Contacts| join_parts(c, &parts, &config);
        assert_eq!(groups(&level(vec![(0, 1, 40)]))[1], 0, "a label");
        assert_eq!(groups(&level(vec![(0, 1, 5)]))[1], 1, "too few pixels");
        assert_eq!(groups(&level(vec![(0, 2, 40)]))[2], 2, "both stand");
        assert_eq!(groups(&level(vec![(0, 3, 40)]))[3], 3, "floor between");
        assert_eq!(groups(&level(vec![(0, 6, 40)]))[6], 6, "behind 0, not on it");
        assert_eq!(groups(&level(vec![(0, 4, 40)]))[4], 4, "not kept");
        // Two parts of one object join its first cluster.
        let g = groups(&level(vec![(1, 5, 40), (0, 1, 40)]));
        assert_eq!((g[0], g[1], g[5]), (0, 0, 0));
    }

    #[test]
    fn issue_19_a_far_part_joins_the_front_it_stands_against_across_a_depth_step() {
        let config = PerceptionConfig::default();
        let blue = [60, 90, 180];
        let shapes = [
            // The front: its box spans x -0.005..0.055, y 0.295..0.305.
            shape(&[(0.0, 0.30), (0.05, 0.30)], 0.0, blue),
            // Behind 0, not reaching the support, 5 mm from its box (within the cluster
            // tolerance, 2 cm).
            shape(&[(0.02, 0.31), (0.03, 0.34)], 0.1, blue),
            // Behind 0, its foot in view.
            shape(&[(0.02, 0.31), (0.03, 0.34)], 0.0, blue),
            // Behind 0, not reaching the support, with 3 cm of floor between.
            shape(&[(0.02, 0.335), (0.03, 0.34)], 0.1, blue),
            // Another front, beside 0: 1 stands against it too (5 mm from its box).
            shape(&[(0.03, 0.31), (0.06, 0.30)], 0.0, blue),
            // As 1, red: an object of its own standing against 0 (a target).
            shape(&[(0.02, 0.31), (0.03, 0.34)], 0.1, [220, 30, 30]),
            // As 1, in shade: 0's hue.
            shape(&[(0.02, 0.31), (0.03, 0.34)], 0.1, [30, 45, 90]),
            // As 1, without colour.
            ClusterShape {
                colour: None,
                ..shape(&[(0.02, 0.31), (0.03, 0.34)], 0.1, blue)
            },
        ];
        let parts: Vec<Option<Part>> = shapes.iter().map(|s| Some(around(s))).collect();
        let groups = |steps: Vec<(u32, u32, u32)>| {
            let contacts = Contacts {
                steps,
                level: Vec::new(),
            };
            join_parts(&contacts, &parts, &config)
        };
        assert_eq!(groups(vec![(0, 1, 40)])[1], 0, "stands against 0");
        assert_eq!(groups(vec![(0, 1, 5)])[1], 1, "too few pixels");
        assert_eq!(groups(vec![(0, 2, 40)])[2], 2, "its foot in view");
        assert_eq!(groups(vec![(0, 3, 40)])[3], 3, "floor between");
        assert_eq!(groups(vec![(1, 0, 40)])[0], 0, "0 is the nearer");
        assert_eq!(groups(vec![(0, 5, 40)])[5], 5, "another hue");
        assert_eq!(groups(vec![(0, 6, 40)])[6], 0, "the same hue in shade");
        assert_eq!(groups(vec![(0, 7, 40)])[7], 7, "no colour to tell");
        // Against two fronts: the one met along more pixels, and never both.
        let g = groups(vec![(0, 1, 20), (4, 1, 40)]);
        assert_eq!((g[0], g[1], g[4]), (0, 1, 1));
        let g = groups(vec![(0, 1, 40), (4, 1, 40)]);
        assert_eq!((g[0], g[1], g[4]), (0, 0, 4), "a tie: the first front");
    }

    /// A part whose box is the axis-aligned bounds of its samples, padded by half a voxel.
    fn around(shape: &ClusterShape) -> Part<'_> {
        let (mut lo, mut hi) = (
            Point2::new(f32::INFINITY, f32::INFINITY),
            Point2::new(f32::NEG_INFINITY, f32::NEG_INFINITY),
        );
        for p in &shape.footprint {
            lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        let voxel = PerceptionConfig::default().voxel;
        Part {
            shape,
            footprint: Rectangle {
                center: nalgebra::center(&lo, &hi),
                size: hi - lo + Vector2::new(voxel, voxel),
                yaw: 0.0,
            },
        }
    }
}
