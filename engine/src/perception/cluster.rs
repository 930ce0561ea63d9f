//! Step 4: Euclidean clustering of the object points. Organized clouds search neighbours
//! in image space (a few pixels around each point); unorganized ones search neighbouring
//! voxels of the grid hash.

use rustc_hash::FxHashMap;

use super::voxel::{VoxelGrid, packed};
use crate::math::Point3;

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

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grandparent = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grandparent;
            x = grandparent;
        }
        x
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
    let height = points.len() / width.max(1);
    // Two pixels of very different colour are not joined (the sum of their channels'
    // differences above the limit): a target touching what stands behind it in the image.
    let alike = |i: usize, j: usize| {
        colours.is_none_or(|(c, limit)| {
            let (a, b) = (c[i], c[j]);
            let d: u16 = (0..3).map(|k| u16::from(a[k].abs_diff(b[k]))).sum();
            d <= limit
        })
    };
    // The forward half of the 8-neighbourhood: each pair is tested once.
    const DIRECTIONS: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
    let reach = radius.max(1) as isize;
    let t2 = tolerance * tolerance;
    let mut sets = DisjointSets::new(pixels.len());
    for (k, &p) in pixels.iter().enumerate() {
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
                    if (points[q] - a).norm_squared() < t2 && alike(p as usize, q) {
                        sets.union(k as u32, other);
                    }
                    break;
                }
            }
        }
    }
    sets.labels()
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
    let mut steps: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    let mut level: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for (&p, &mine) in pixels.iter().zip(labels) {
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
                let z = points[q].z;
                let other = label_at(q);
                if z.is_nan() || other == TRANSPARENT {
                    continue; // a shadow or a dropped sliver: look past it
                }
                if other != u32::MAX && other != mine {
                    let pair = if z < depth - min_gap {
                        steps.entry((other, mine))
                    } else if depth < z - min_gap {
                        steps.entry((mine, other))
                    } else {
                        level.entry((mine.min(other), mine.max(other)))
                    };
                    *pair.or_insert(0) += 1;
                }
                break;
            }
        }
    }
    let sorted = |counts: FxHashMap<(u32, u32), u32>| {
        let mut pairs: Vec<(u32, u32, u32)> = counts.into_iter().map(|((a, b), n)| (a, b, n)).collect();
        pairs.sort_unstable();
        pairs
    };
    Contacts {
        steps: sorted(steps),
        level: sorted(level),
    }
}
