//! Step 4: Euclidean clustering of the object points. Organized clouds search neighbours
//! in image space (a few pixels around each point); unorganized ones search neighbouring
//! voxels of the grid hash.

use std::ops::Range;

use rustc_hash::FxHashMap;

use super::voxel::{VoxelGrid, packed};
use crate::math::Point3;
use crate::parallel::in_pieces_joined;

/// The fewest object pixels one parallel task of the clustering or the contacts takes (a
/// pixel's neighbours take tens of nanoseconds; handing out a task about a microsecond).
const PIXELS_PER_TASK: usize = 16_384;

/// Pixels a piece of `len` takes: a piece a thread (joining pieces costs more than a
/// task), none under [`PIXELS_PER_TASK`]. The clusters and the contacts are the same
/// however the pixels are cut.
fn piece_len(len: usize) -> usize {
    len.div_ceil(rayon::current_num_threads().max(1))
        .max(PIXELS_PER_TASK)
}

/// Disjoint sets with path halving and union by size.
pub(super) struct DisjointSets {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl DisjointSets {
    pub(super) fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    /// The elements of `next` joined on after these, as the elements `self.len()..`, their
    /// sets kept (a parallel pass gives each piece sets of its own elements).
    fn append(&mut self, next: Self) {
        let offset = self.parent.len() as u32;
        self.parent.extend(next.parent.iter().map(|p| p + offset));
        self.size.extend(next.size);
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grandparent = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grandparent;
            x = grandparent;
        }
        x
    }

    /// Whether `a` and `b` are in one set by their parents alone (one is the other's, or
    /// they share one): a quick test that may answer `false` for two in one set.
    fn joined_directly(&self, a: u32, b: u32) -> bool {
        let (pa, pb) = (self.parent[a as usize], self.parent[b as usize]);
        pa == pb || pa == b || pb == a
    }

    pub(super) fn union(&mut self, a: u32, b: u32) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a as usize] < self.size[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
    }

    /// Dense labels 0..k, numbered in order of first appearance.
    pub(super) fn labels(mut self) -> (Vec<u32>, usize) {
        let n = self.parent.len();
        let mut label_of_root = vec![u32::MAX; n];
        let mut labels = Vec::with_capacity(n);
        let mut count = 0;
        for i in 0..n as u32 {
            let root = self.find(i) as usize;
            if label_of_root[root] == u32::MAX {
                label_of_root[root] = count;
                count += 1;
            }
            labels.push(label_of_root[root]);
        }
        (labels, count as usize)
    }
}

/// Which entry of `pixels` each pixel of a `len`-pixel image is (`u32::MAX` for none).
pub fn pixel_slots(len: usize, pixels: &[u32]) -> Vec<u32> {
    let mut slot = vec![u32::MAX; len];
    for (k, &p) in pixels.iter().enumerate() {
        slot[p as usize] = k as u32;
    }
    slot
}

/// Clusters the points at `pixels` (indices into a `width`-wide organized cloud `points`,
/// `slot` their [`pixel_slots`]):
/// each point is joined to its 8-connected image neighbours closer than `tolerance`; where
/// such a neighbour is missing (NaN or not an object point) the search reaches up to
/// `radius` pixels along that direction, so thin gaps do not split an object. Returns a
/// label per entry of `pixels` and the number of clusters.
pub fn cluster_organized(
    points: &[Point3],
    width: usize,
    pixels: &[u32],
    slot: &[u32],
    radius: usize,
    tolerance: f32,
    colours: Option<(&[[u8; 3]], u16)>,
) -> (Vec<u32>, usize) {
    let image = Neighbours {
        points,
        width,
        height: points.len() / width.max(1),
        slot,
        reach: radius.max(1) as isize,
        t2: tolerance * tolerance,
        colours,
    };
    // Each piece of the pixels joins the pairs within it; a pair reaching another piece is
    // kept, and joined once the pieces' sets are. The sets, and so the labels, are those
    // of one loop over every pair, on any number of threads.
    let (mut sets, across) = in_pieces_joined(
        pixels.len(),
        piece_len(pixels.len()),
        |r| image.join(pixels, r),
        |joined, (sets, across)| {
            joined.0.append(sets);
            joined.1.extend(across);
        },
    );
    for (a, b) in across {
        sets.union(a, b);
    }
    sets.labels()
}

/// What clustering an organized cloud's object pixels compares (passed by value to each
/// piece, so that its loop keeps them in registers).
#[derive(Clone, Copy)]
struct Neighbours<'a> {
    points: &'a [Point3],
    width: usize,
    height: usize,
    slot: &'a [u32],
    reach: isize,
    /// The squared distance below which two pixels' points join.
    t2: f32,
    /// The colours, and the largest sum of channel differences that joins.
    colours: Option<(&'a [[u8; 3]], u16)>,
}

impl Neighbours<'_> {
    /// The sets of the pixels `pixels[r]` (numbered from 0) with the pairs among them
    /// joined, and the pairs reaching outside them (numbered in `pixels`).
    fn join(self, pixels: &[u32], r: Range<usize>) -> (DisjointSets, Vec<(u32, u32)>) {
        let Self {
            points,
            width,
            height,
            slot,
            reach,
            t2,
            colours,
        } = self;
        // Two pixels of very different colour are not joined (the sum of their channels'
        // differences above the limit): a target touching what stands behind it in the
        // image.
        let alike = |i: usize, j: usize| {
            colours.is_none_or(|(c, limit)| {
                let (a, b) = (c[i], c[j]);
                let d: u16 = (0..3).map(|k| u16::from(a[k].abs_diff(b[k]))).sum();
                d <= limit
            })
        };
        // The forward half of the 8-neighbourhood: each pair is tested once.
        const DIRECTIONS: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
        let mut sets = DisjointSets::new(r.len());
        let (start, end) = (r.start as u32, r.end as u32);
        let mut across: Vec<(u32, u32)> = Vec::new();
        for (k, &p) in pixels[r].iter().enumerate() {
            let k = k as u32;
            let (u, v) = ((p as usize % width) as isize, (p as usize / width) as isize);
            let a = points[p as usize];
            for (du, dv) in DIRECTIONS {
                for step in 1..=reach {
                    let (nu, nv) = (u + du * step, v + dv * step);
                    if nu < 0 || nu >= width as isize || nv >= height as isize {
                        break;
                    }
                    let q = nv as usize * width + nu as usize;
                    let other = slot[q];
                    if other != u32::MAX {
                        let inside = (start..end).contains(&other);
                        // Two pixels of one set already need no test: joining them again
                        // would change nothing (most neighbours inside an object).
                        let joined = inside && sets.joined_directly(k, other - start);
                        if !joined && (points[q] - a).norm_squared() < t2 && alike(p as usize, q) {
                            if inside {
                                sets.union(k, other - start);
                            } else {
                                across.push((start + k, other));
                            }
                        }
                        break;
                    }
                }
            }
        }
        (sets, across)
    }
}

/// Clusters the voxels of `grid`: voxels within `tolerance` (in whole voxels, at least one)
/// of each other are neighbours. Returns a label per voxel and the number of clusters.
pub fn cluster_voxels(grid: &VoxelGrid, tolerance: f32) -> (Vec<u32>, usize) {
    let reach = ((tolerance / grid.edge).ceil() as i32).max(1);
    let index: FxHashMap<u64, u32> = grid
        .keys
        .iter()
        .enumerate()
        .map(|(i, k)| (packed(*k), i as u32))
        .collect();
    let mut sets = DisjointSets::new(grid.keys.len());
    for (i, k) in grid.keys.iter().enumerate() {
        for dx in -reach..=reach {
            for dy in -reach..=reach {
                for dz in -reach..=reach {
                    if let Some(&j) = index.get(&packed([k[0] + dx, k[1] + dy, k[2] + dz]))
                        && (j as usize) > i
                    {
                        sets.union(i as u32, j);
                    }
                }
            }
        }
    }
    sets.labels()
}

/// Where two clusters meet in the image, counted in boundary pixels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Contacts {
    /// `(front, back, count)`: boundary pixels of the back cluster with a front-cluster
    /// neighbour nearer by more than the gap (occlusion seen in the image), sorted.
    pub steps: Vec<(u32, u32, u32)>,
    /// `(a, b, count)` with `a < b`: neighbouring pixels of the two within the gap in depth
    /// (what only the colour test, or a sideways gap, kept apart), sorted.
    pub level: Vec<(u32, u32, u32)>,
}

/// Where `kept` clusters meet in the image: for every pair whose pixels meet (within
/// `reach` pixels along the 8 directions, looking past NaN shadow pixels and the pixels of
/// clusters not kept, such as the few pixels of a face seen edge-on), how many boundary
/// pixels meet across a depth step of more than `min_gap` metres, and how many without one.
#[allow(clippy::too_many_arguments)] // the image, its object pixels, two thresholds
pub fn contacts(
    points: &[Point3],
    width: usize,
    pixels: &[u32],
    slot: &[u32],
    labels: &[u32],
    kept: &[bool],
    reach: usize,
    min_gap: f32,
) -> Contacts {
    const TRANSPARENT: u32 = u32::MAX - 1;
    let height = points.len() / width.max(1);
    // The label each object point counts as: its own if kept, else see-through.
    let tag: Vec<u32> = labels
        .iter()
        .map(|&l| {
            if kept.get(l as usize).copied().unwrap_or(false) {
                l
            } else {
                TRANSPARENT
            }
        })
        .collect();
    let label_at = |q: usize| match slot[q] {
        u32::MAX => u32::MAX,
        k => tag[k as usize],
    };
    // Half the 8 directions suffice: a pair met along d is met along -d from its other end,
    // so each meeting is judged here both ways.
    const DIRECTIONS: [(isize, isize); 4] = [(1, 0), (0, 1), (1, 1), (-1, 1)];
    type Counts = FxHashMap<(u32, u32), u32>;
    // Counted by pieces of the pixels in parallel, the pieces' counts added.
    let piece = |r: Range<usize>| {
        let (mut steps, mut level) = (Counts::default(), Counts::default());
        for (&p, &mine) in pixels[r.clone()].iter().zip(&labels[r]) {
            if label_at(p as usize) == TRANSPARENT {
                continue;
            }
            let (u, v) = ((p as usize % width) as isize, (p as usize / width) as isize);
            let depth = points[p as usize].z;
            for (du, dv) in DIRECTIONS {
                for step in 1..=reach.max(1) as isize {
                    let (nu, nv) = (u + du * step, v + dv * step);
                    if nu < 0 || nv < 0 || nu >= width as isize || nv >= height as isize {
                        break;
                    }
                    let q = nv as usize * width + nu as usize;
                    let other = label_at(q);
                    // The same cluster: nothing meets here (an object pixel's depth is
                    // finite, so there is no shadow to look past).
                    if other == mine {
                        break;
                    }
                    if other == TRANSPARENT {
                        continue; // a dropped sliver: look past it
                    }
                    let z = points[q].z;
                    if other == u32::MAX {
                        if z.is_nan() {
                            continue; // a shadow: look past it
                        }
                        break;
                    }
                    let pair = if z < depth - min_gap {
                        steps.entry((other, mine))
                    } else if depth < z - min_gap {
                        steps.entry((mine, other))
                    } else {
                        level.entry((mine.min(other), mine.max(other)))
                    };
                    *pair.or_insert(0) += 1;
                    break;
                }
            }
        }
        (steps, level)
    };
    let add = |into: &mut Counts, counts: Counts| {
        for (pair, n) in counts {
            *into.entry(pair).or_insert(0) += n;
        }
    };
    let (steps, level) = in_pieces_joined(
        pixels.len(),
        piece_len(pixels.len()),
        piece,
        |joined, (steps, level)| {
            add(&mut joined.0, steps);
            add(&mut joined.1, level);
        },
    );
    let sorted = |counts: Counts| {
        let mut pairs: Vec<(u32, u32, u32)> = counts.into_iter().map(|((a, b), n)| (a, b, n)).collect();
        pairs.sort_unstable();
        pairs
    };
    Contacts {
        steps: sorted(steps),
        level: sorted(level),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 256 x 160 organized cloud of a few boxes at different depths, with rows of NaN
    /// shadow between some, and its object pixels (every finite one).
    fn scene() -> (Vec<Point3>, usize, Vec<u32>) {
        let (width, height) = (256usize, 160usize);
        let mut points = Vec::with_capacity(width * height);
        for v in 0..height {
            for u in 0..width {
                let z = match (u / 64, v / 40) {
                    _ if v % 40 == 39 && u < 128 => f32::NAN, // a shadow row, two pixels of reach bridge it
                    (a, b) => 1.0 + 0.1 * ((a + 2 * b) % 3) as f32,
                };
                let (x, y) = ((u as f32 - 128.0) * z / 500.0, (v as f32 - 80.0) * z / 500.0);
                points.push(Point3::new(x, y, z));
            }
        }
        let pixels = (0..points.len() as u32)
            .filter(|&p| points[p as usize].z.is_finite())
            .collect();
        (points, width, pixels)
    }

    /// One loop over every pair, with plain disjoint sets: what the clustering gave before
    /// it ran in pieces.
    fn one_loop(
        points: &[Point3],
        width: usize,
        pixels: &[u32],
        slot: &[u32],
        reach: isize,
        t2: f32,
    ) -> Vec<u32> {
        let height = points.len() / width;
        let mut parent: Vec<u32> = (0..pixels.len() as u32).collect();
        fn root(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                x = parent[x as usize];
            }
            x
        }
        for (k, &p) in pixels.iter().enumerate() {
            let (u, v) = ((p as usize % width) as isize, (p as usize / width) as isize);
            for (du, dv) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
                for step in 1..=reach {
                    let (nu, nv) = (u + du * step, v + dv * step);
                    if nu < 0 || nu >= width as isize || nv >= height as isize {
                        break;
                    }
                    let q = nv as usize * width + nu as usize;
                    if slot[q] != u32::MAX {
                        if (points[q] - points[p as usize]).norm_squared() < t2 {
                            let (a, b) = (root(&mut parent, k as u32), root(&mut parent, slot[q]));
                            parent[a.max(b) as usize] = a.min(b);
                        }
                        break;
                    }
                }
            }
        }
        let mut label_of_root = vec![u32::MAX; pixels.len()];
        let mut count = 0;
        (0..pixels.len() as u32)
            .map(|k| {
                let r = root(&mut parent, k) as usize;
                if label_of_root[r] == u32::MAX {
                    label_of_root[r] = count;
                    count += 1;
                }
                label_of_root[r]
            })
            .collect()
    }

    #[test]
    fn issue_19_clustering_in_pieces_labels_what_one_loop_does() {
        let (points, width, pixels) = scene();
        let slot = pixel_slots(points.len(), &pixels);
        let want = one_loop(&points, width, &pixels, &slot, 2, 0.02 * 0.02);
        // A piece a thread: one piece on one thread, three on three.
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (labels, clusters, cut) = pool.install(|| {
                let (labels, clusters) = cluster_organized(&points, width, &pixels, &slot, 2, 0.02, None);
                (labels, clusters, piece_len(pixels.len()))
            });
            assert_eq!(labels, want, "{threads} threads");
            // Boxes side by side at one depth join across the pieces; depth steps part them.
            assert!((2..12).contains(&clusters), "{clusters} clusters");
            let spans = |label: u32| {
                let first = labels.iter().position(|&l| l == label).unwrap_or(0);
                let last = labels.iter().rposition(|&l| l == label).unwrap_or(0);
                first / cut != last / cut
            };
            assert_eq!(
                (0..clusters as u32).any(spans),
                threads > 1,
                "on {threads} threads, a cluster spans pieces of {cut}"
            );
        }
    }
}
