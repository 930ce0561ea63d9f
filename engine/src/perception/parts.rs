//! Clusters that cannot be objects of their own, joined to the one they are part of.
//!
//! The image search does not join neighbouring pixels of very different colours (a target
//! standing against a box of another colour stays its own), so a label, or a painted band,
//! cuts a box's face into clusters. Objects stand on the support, so two clusters that meet
//! in the image without a depth step (what only the colour test kept apart) are one object
//! when one of them does not reach down to the support (the label, or the face above it)
//! and lies on the other: most of its footprint is the other's (a label's voxels stand in
//! the columns of the face around it). Two objects that each stand on the support stay two,
//! whatever their colours, and so does an object seen only above a nearer one standing
//! against it: its footprint lies behind the nearer one's, not on it.
//!
//! Parts seen across a depth step (the far side of a bottle beside its front) are not
//! joined: the real fixture's laptop and the box standing against it meet so, their
//! footprints touching and their colours of one hue, and are two objects.

use rustc_hash::FxHashMap;

use super::cluster::{Contacts, DisjointSets};
use super::config::PerceptionConfig;
use super::objects::ClusterShape;
use crate::math::Point2;

/// Boundary pixels two clusters must meet along before they are weighed as one object.
pub const MIN_JOIN_PIXELS: u32 = 10;

/// The share of a part's footprint samples that must lie within a voxel of the other
/// cluster's for the part to lie on it.
pub const LIES_ON_SHARE: f32 = 0.75;

/// For every cluster, the cluster it is joined to (its group's first), given where the
/// kept clusters meet (`contacts`; only their meetings without a depth step count) and
/// their shapes (`None`: not kept).
pub fn join_parts(
    contacts: &Contacts,
    shapes: &[Option<&ClusterShape>],
    config: &PerceptionConfig,
) -> Vec<u32> {
    let shape = |k: u32| shapes.get(k as usize).copied().flatten();
    let stands = |s: &ClusterShape| s.bottom <= config.touch_tolerance;
    // A part that does not reach the support lies on the other.
    let part_of = |part: &ClusterShape, other: &ClusterShape| {
        !stands(part) && share_within(&part.footprint, &other.footprint, config.voxel) >= LIES_ON_SHARE
    };
    let mut sets = DisjointSets::new(shapes.len());
    for &(a, b, n) in &contacts.level {
        if let (Some(sa), Some(sb)) = (shape(a), shape(b))
            && n >= MIN_JOIN_PIXELS
            && (part_of(sa, sb) || part_of(sb, sa))
        {
            sets.union(a, b);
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
    let cell = |p: &Point2| ((p.x / gap).floor() as i32, (p.y / gap).floor() as i32);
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
        let shapes: Vec<Option<&ClusterShape>> = shapes.iter().map(Option::as_ref).collect();
        let groups = |c: &Contacts| join_parts(c, &shapes, &config);
        assert_eq!(groups(&level(vec![(0, 1, 40)]))[1], 0, "a label");
        assert_eq!(groups(&level(vec![(0, 1, 5)]))[1], 1, "too few pixels");
        assert_eq!(groups(&level(vec![(0, 2, 40)]))[2], 2, "both stand");
        assert_eq!(groups(&level(vec![(0, 3, 40)]))[3], 3, "floor between");
        assert_eq!(groups(&level(vec![(0, 6, 40)]))[6], 6, "behind 0, not on it");
        assert_eq!(groups(&level(vec![(0, 4, 40)]))[4], 4, "not kept");
        // Across a depth step nothing joins.
        let step = Contacts {
            steps: vec![(0, 1, 40)],
            level: Vec::new(),
        };
        assert_eq!(groups(&step)[1], 1);
        // Two parts of one object join its first cluster.
        let g = groups(&level(vec![(1, 5, 40), (0, 1, 40)]));
        assert_eq!((g[0], g[1], g[5]), (0, 0, 0));
    }
}
