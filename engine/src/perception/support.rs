//! Step 2, continued: the choice of the support among the planes RANSAC finds, the largest
//! plane roughly facing up with objects standing on it, and the vertical planes spanning it
//! (a shelf's back and side walls), found the same way so that they are not taken for
//! objects.

use std::borrow::Cow;
use std::iter::Peekable;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::config::PerceptionConfig;
use super::error::PerceptionError;
use super::frame::SupportFrame;
use super::passes::{PER_TASK, filter_pairs, filter_with};
use super::plane::{FoundPlane, Plane, PlaneTrack, ransac};
use crate::math::{Point2, Point3, Vector3};
use crate::parallel::{in_pieces_joined, in_pieces_kept};

/// The support plane, its frame, and the points standing on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    /// The plane and its inliers.
    pub found: FoundPlane,
    /// The support frame.
    pub frame: SupportFrame,
    /// The inliers' bounds in the support frame (min, max of x and y).
    pub extent: (Point2, Point2),
    /// Points above the support, between the object heights, over its extent.
    pub above: Vec<u32>,
    /// Each of those in the support frame (every later step reads them there).
    pub above_in_support: Vec<Point3>,
}

/// Planes a wall search draws at most.
const WALL_SEARCHES: usize = 6;

/// Walls kept at most (a shelf's back and two sides).
const MAX_WALLS: usize = 3;

/// Which indices a list of taken indices holds, asked in the order of a list `from`. When
/// `from` and the list are in ascending order (as a plane's inliers, a filter of the
/// candidates, always are), one walk along both answers without a flag per point: a large
/// zeroed allocation, which jemalloc (`rummaged`'s allocator) makes by handing a reused
/// block's pages back to the kernel, to fault again when written. In any other order, a
/// flag per point (searching the list for every index cost a quarter of a sim cloud's
/// perception).
enum Taken<'a> {
    Walk(Peekable<std::slice::Iter<'a, u32>>),
    Flags(Vec<bool>),
}

impl<'a> Taken<'a> {
    fn new(from: &[u32], taken: &'a [u32], len: usize) -> Self {
        if from.is_sorted() && taken.is_sorted() {
            return Self::Walk(taken.iter().peekable());
        }
        let mut flags = vec![false; len];
        for &i in taken {
            if let Some(flag) = flags.get_mut(i as usize) {
                *flag = true;
            }
        }
        Self::Flags(flags)
    }

    /// Whether the list holds `i` (the next index of `from`).
    fn holds(&mut self, i: u32) -> bool {
        match self {
            Self::Walk(cursor) => {
                while cursor.next_if(|&&t| t < i).is_some() {}
                cursor.peek() == Some(&&i)
            }
            Self::Flags(flags) => flags.get(i as usize).copied().unwrap_or(false),
        }
    }
}

/// Removes from `from` every index that `taken` holds (both index a cloud of `len` points),
/// keeping the order ([`Taken`]).
pub(super) fn remove_indices(from: &mut Vec<u32>, taken: &[u32], len: usize) {
    let mut taken = Taken::new(from, taken, len);
    from.retain(|&i| !taken.holds(i));
}

/// The frame, extent and standing points of `found`.
fn support_of(
    points: &[Point3],
    candidates: &[u32],
    found: FoundPlane,
    config: &PerceptionConfig,
) -> Support {
    let frame = SupportFrame::new(&found.plane);
    // Every other inlier bounds the support as well as all of them (they are dense); the
    // bounds of pieces of them in parallel, joined (a minimum's order does not matter).
    let nothing = (
        Point2::new(f32::INFINITY, f32::INFINITY),
        Point2::new(f32::NEG_INFINITY, f32::NEG_INFINITY),
    );
    let join = |(lo, hi): &mut (Point2, Point2), (l, h): (Point2, Point2)| {
        *lo = lo.inf(&l);
        *hi = hi.sup(&h);
    };
    let every_other = found.inliers.len().div_ceil(2);
    let extent = in_pieces_joined(
        every_other,
        PER_TASK,
        |r| {
            let mut bounds = nothing;
            for k in r {
                let p = frame.to_support(&points[found.inliers[2 * k] as usize]);
                join(&mut bounds, (p.xy(), p.xy()));
            }
            bounds
        },
        join,
    );
    let (above, above_in_support) = filter_with(candidates, |i| {
        // The height first (one dot product): most points lie on the support.
        let h = found.plane.distance(&points[i as usize]);
        if h <= config.min_object_height || h >= config.max_object_height {
            return None;
        }
        let p = frame.to_support(&points[i as usize]);
        (p.z > config.min_object_height
            && p.z < config.max_object_height
            && (extent.0.x..=extent.1.x).contains(&p.x)
            && (extent.0.y..=extent.1.y).contains(&p.y))
        .then_some(p)
    });
    Support {
        found,
        frame,
        extent,
        above,
        above_in_support,
    }
}

/// Finds the support: the largest up-facing plane that has objects standing on it, trying
/// up to `candidates` planes (each found after removing the previous one's inliers, which
/// then count as objects on none); the largest plane if none has.
///
/// With `track` (the support of the same camera's last cloud), the first plane is that one
/// refined when it still holds, RANSAC's otherwise.
pub fn find_support(
    points: &[Point3],
    candidates: &[u32],
    up: &Vector3,
    config: &PerceptionConfig,
    track: Option<&PlaneTrack>,
) -> Result<Support, PerceptionError> {
    let mut track = track;
    let plane_config = &config.plane;
    let max_tilt_deg = if config.world_from_camera.is_some() {
        plane_config.max_tilt_known_up_deg.min(plane_config.max_tilt_deg)
    } else {
        plane_config.max_tilt_deg
    };
    let cos_tilt = max_tilt_deg.to_radians().cos();
    // With the camera pose, up is known: the support is level, only its height is sought.
    let level = config.world_from_camera.is_some().then_some(up);
    let accept = |n: &Vector3| n.dot(up) >= cos_tilt;
    let mut rng = ChaCha8Rng::seed_from_u64(plane_config.seed);
    // Copied only when a plane's inliers are removed from it (the first plane is most
    // often the support).
    let mut remaining = Cow::Borrowed(candidates);
    let mut largest: Option<Support> = None;
    // Planes come largest first, so the first one with objects on it is the support.
    for _ in 0..plane_config.candidates.max(1) {
        let Some(plane) = ransac(
            points,
            &remaining,
            &accept,
            plane_config,
            &mut rng,
            level,
            track.take(),
            None,
        ) else {
            break;
        };
        if plane.inliers.len() < plane_config.min_inliers {
            break;
        }
        // Points of larger planes found before are not objects standing on this one.
        let support = support_of(points, &remaining, plane, config);
        if support.above.len() >= config.min_cluster_points {
            return Ok(support);
        }
        remove_indices(remaining.to_mut(), &support.found.inliers, points.len());
        if largest
            .as_ref()
            .is_none_or(|l| support.found.inliers.len() > l.found.inliers.len())
        {
            largest = Some(support);
        }
    }
    largest.ok_or(PerceptionError::NoSupportPlane {
        max_tilt_deg,
        min_inliers: plane_config.min_inliers,
    })
}

/// Finds up to three walls: vertical planes (within 20°) standing on the edges of the
/// support. Only the points over the support within `wall_band` of its left, right or back
/// edge are searched, so objects in the middle never look like walls; a plane there is a
/// wall when it has at least `wall_min_points` inliers and under 5% of the support lies
/// behind it. Every point of the support's `above` within twice the inlier threshold of a
/// wall leaves `above` (with its support-frame coordinates): what stays stands on the
/// support. A wall's inliers are those of its fit, among the points near the edges.
///
/// With `tracks` (the walls of the same camera's last cloud), those walls refined, when
/// every one of them still holds and still passes as a wall; the search otherwise. Returns
/// the walls and whether they are the tracked ones.
pub fn find_walls(
    points: &[Point3],
    support: &mut Support,
    config: &PerceptionConfig,
    tracks: Option<&[PlaneTrack]>,
) -> (Vec<FoundPlane>, bool) {
    let (lo, hi) = support.extent;
    let band = config.wall_band;
    let (above, in_support) = (&support.above, &support.above_in_support);
    let len = above.len().min(in_support.len());
    // Most of the points are near an edge (the walls').
    let near_edge: Vec<u32> = in_pieces_kept(len, PER_TASK, |r| {
        r.filter(|&k| {
            let p = in_support[k];
            p.x < lo.x + band || p.x > hi.x - band || p.y > hi.y - band
        })
        .map(|k| above[k])
    });
    let tracked = tracks.and_then(|tracks| walls_among(points, &near_edge, support, config, Some(tracks)));
    let from_tracks = tracked.is_some();
    let walls = tracked
        .or_else(|| walls_among(points, &near_edge, support, config, None))
        .unwrap_or_default();
    if walls.is_empty() {
        return (walls, from_tracks);
    }
    // The points on no wall, with their support-frame coordinates, in one pass over
    // `above` (a point within reach of one wall needs no test against the others).
    let reach = 2.0 * config.plane.threshold;
    let planes: Vec<Plane> = walls.iter().map(|w| w.plane).collect();
    let (standing, standing_in_support) = filter_pairs(len, |k| {
        let i = above[k];
        let p = &points[i as usize];
        (!planes.iter().any(|plane| plane.distance(p).abs() < reach)).then(|| (i, in_support[k]))
    });
    support.above = standing;
    support.above_in_support = standing_in_support;
    (walls, from_tracks)
}

/// The walls among the points `near_edge` (see [`find_walls`]): searched, or with `tracks`
/// those walls refined, `None` when one of them no longer holds or passes.
fn walls_among(
    points: &[Point3],
    near_edge: &[u32],
    support: &Support,
    config: &PerceptionConfig,
    tracks: Option<&[PlaneTrack]>,
) -> Option<Vec<FoundPlane>> {
    let up = support.found.plane.normal;
    let accept = |n: &Vector3| n.dot(&up).abs() < 20f32.to_radians().sin();
    let mut rng = ChaCha8Rng::seed_from_u64(config.plane.seed ^ 0x5741_4C4C);
    // A search stops at its first plane that fails and keeps what it found; the tracked
    // walls are all or nothing.
    let searching = tracks.is_none();
    let slots: Vec<Option<&PlaneTrack>> =
        tracks.map_or_else(|| vec![None; WALL_SEARCHES], |t| t.iter().map(Some).collect());
    let mut walls = Vec::new();
    let count = slots.len();
    let mut remaining = Cow::Borrowed(near_edge);
    for (n, track) in slots.into_iter().enumerate() {
        // The next plane is searched among the points on none found before, which the
        // inliers' pass leaves (after the last, nothing is).
        let searched_after = n + 1 < count;
        let mut rest = Vec::new();
        let wall = (remaining.len() >= config.wall_min_points && walls.len() < MAX_WALLS)
            .then(|| {
                let rest = searched_after.then_some(&mut rest);
                ransac(
                    points,
                    &remaining,
                    &accept,
                    &config.plane,
                    &mut rng,
                    None,
                    track,
                    rest,
                )
            })
            .flatten()
            .filter(|w| w.tracked == track.is_some());
        let Some(wall) = wall else {
            return searching.then_some(walls);
        };
        if searched_after {
            remaining = Cow::Owned(rest);
        }
        // The support behind it is counted only for a plane large enough to be a wall, and
        // not again for a tracked wall (it passed when it was found, and has barely moved).
        let is_wall = wall.inliers.len() >= config.wall_min_points
            && (wall.tracked || {
                let behind = support
                    .found
                    .inliers
                    .iter()
                    .filter(|&&i| wall.plane.distance(&points[i as usize]) < -config.plane.threshold)
                    .count();
                behind * 20 <= support.found.inliers.len()
            });
        if is_wall {
            walls.push(wall);
        } else if !searching {
            return None;
        }
    }
    Some(walls)
}

#[cfg(test)]
mod tests {
    use rand::Rng;

    use super::*;

    #[test]
    fn issue_19_a_planes_rest_is_its_candidates_less_its_inliers() {
        // A wall (x = 1) and points scattered off it, some candidates left out: what the
        // inliers' pass leaves is what removing the inliers leaves.
        let mut rng = ChaCha8Rng::seed_from_u64(19);
        let points: Vec<Point3> = (0..60_000)
            .map(|k| {
                let (y, z) = (rng.random_range(-1.0..1.0), rng.random_range(0.0..1.0));
                let x = if k % 3 == 0 {
                    rng.random_range(0.0..2.0)
                } else {
                    1.0 + rng.random_range(-0.003..0.003)
                };
                Point3::new(x, y, z)
            })
            .collect();
        let candidates: Vec<u32> = (0..points.len() as u32).filter(|i| i % 7 != 2).collect();
        let config = PerceptionConfig::default();
        let accept = |n: &Vector3| n.x.abs() > 0.9;
        let search = |rest| {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            ransac(
                &points,
                &candidates,
                &accept,
                &config.plane,
                &mut rng,
                None,
                None,
                rest,
            )
        };
        let mut rest = vec![7];
        let with_rest = search(Some(&mut rest)).expect("the wall");
        let without = search(None).expect("the wall");
        assert_eq!(with_rest, without, "the same plane and inliers");
        assert!(with_rest.inliers.len() > 30_000, "{}", with_rest.inliers.len());
        let mut removed = candidates.clone();
        remove_indices(&mut removed, &with_rest.inliers, points.len());
        assert_eq!(rest, removed);
        assert_eq!(rest.len() + with_rest.inliers.len(), candidates.len());
    }

    #[test]
    fn removing_sorted_indices_by_walking_them_removes_what_flags_do() {
        // Ascending lists, as perception's are: the walk; shuffled: the flags.
        let from: Vec<u32> = (0..500).filter(|i| i % 3 != 1).collect();
        let walls: [Vec<u32>; 3] = [
            (0..500).filter(|i| i % 7 == 0).collect(),
            (0..520).filter(|i| i % 11 == 5).collect(),
            vec![2, 2, 3, 499, 600],
        ];
        let shuffled: Vec<u32> = from.iter().rev().copied().collect();
        let len = 1000;
        for wall in &walls {
            let (mut walked, mut flagged) = (from.clone(), shuffled.clone());
            remove_indices(&mut walked, wall, len);
            remove_indices(&mut flagged, wall, len);
            flagged.reverse();
            assert_eq!(walked, flagged);
            assert!(walked.iter().all(|i| !wall.contains(i)));
            assert_eq!(walked.len(), from.iter().filter(|i| !wall.contains(i)).count());
        }
    }
}
