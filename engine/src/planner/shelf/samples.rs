//! Target samples (paper V-A c): poses of the target's box resting on the support, inside
//! the workspace, none of their voxels known free, clear of every object; and, for each,
//! which objects hide it, as a bitmask, and whether anything that never moves hides it.
//!
//! A sample is seen when all of its sample points are: the four top corners and the four
//! bottom corners raised by one and a half voxels (so the support it stands on does not
//! hide it), each pulled half a voxel inwards.

use std::ops::Range;

use rayon::prelude::*;

use super::free_columns::FreeColumns;
use super::geometry::{Obb2, Slab};
use super::mask::{MAX_OBJECTS, ObjectMask};
use super::sample_set::SampleSet;
use super::scene::{ShelfParams, ShelfScene};
use super::shadow::Shadow;
use crate::math::{Point2, Point3, Vector2, Vector3, index_at_most};
use crate::parallel::in_pieces_kept;
use crate::perception::Rectangle;
use crate::world::{UprightBox, VisibilityMap};

/// The fewest attempts, or samples, one parallel task takes: fewer cost more to hand out
/// than to do (an attempt or a classification takes a few hundred nanoseconds).
const PARALLEL_MIN_LEN: usize = 512;

/// Attempts a block of the draw tries beyond what the samples still wanted need.
const DRAW_BLOCK_MIN: u64 = 64;

/// The sampled target poses and what hides each.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSamples {
    /// Footprints of the samples.
    pub footprints: Vec<Rectangle>,
    /// The eight sample points of each.
    pub points: Vec<[Point3; 8]>,
    /// Bit j set: object j (in scene order) hides some point of the sample.
    pub occluders: Vec<ObjectMask>,
    /// Something that never moves (walls, unexplained occupied voxels) or the image's edge
    /// hides it: no plan can reveal it.
    pub static_hidden: Vec<bool>,
    /// How deep in the hidden space each sample's centre lies: its distance to the nearest
    /// floor column seen free, metres (what an unseen object could stand across).
    pub depth: Vec<f32>,
    /// Per sample: its points' image bounds (normalised x/z, y/z: min u, max u, min v,
    /// max v) and its farthest point's depth, to skip samples a box cannot hide.
    pub(super) bounds: Vec<[f32; 5]>,
    /// Per sample point: normalised image coordinates and depth.
    pub(super) projected: Vec<[[f32; 3]; 8]>,
    /// The samples binned by the centre of their image bounds.
    index: ImageIndex,
}

/// A grid over the normalised image holding sample indices by the centre of their image
/// bounds; a query widens the box's bounds by the largest sample half-extent. The cells'
/// indices lie in one list, cell after cell, each cell's in ascending order (a list per
/// cell cost an allocation or more for each of the thousands of cells).
#[derive(Debug, Clone, PartialEq)]
struct ImageIndex {
    origin: [f32; 2],
    cell: f32,
    cols: usize,
    rows: usize,
    pad: [f32; 2],
    /// Where each cell's indices start in `samples`, and after the last cell, their end.
    starts: Vec<u32>,
    /// The indexed samples, cell after cell.
    samples: Vec<u32>,
}

/// The centre of a sample's image bounds (`[u0, u1, v0, v1, depth]`).
fn centre(b: &[f32; 5]) -> [f32; 2] {
    [(b[0] + b[1]) / 2.0, (b[2] + b[3]) / 2.0]
}

impl ImageIndex {
    fn new(bounds: &[[f32; 5]], skip: &[bool]) -> Self {
        let cell = 0.02;
        let (mut lo, mut hi, mut pad) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2], [0.0f32; 2]);
        for b in bounds {
            let c = centre(b);
            for k in 0..2 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
                pad[k] = pad[k].max((b[2 * k + 1] - b[2 * k]) / 2.0);
            }
        }
        if bounds.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let cols = (((hi[0] - lo[0]) / cell) as usize + 1).min(4096);
        let rows = (((hi[1] - lo[1]) / cell) as usize + 1).min(4096);
        let mut index = Self {
            origin: lo,
            cell,
            cols,
            rows,
            pad,
            starts: vec![0u32; cols * rows + 1],
            samples: Vec::new(),
        };
        // Each indexed sample's cell, then the cells' counts, their starts, and the samples
        // placed in order (a counting sort, stable: a cell's samples stay ascending).
        let cells: Vec<Option<u32>> = bounds
            .iter()
            .zip(skip)
            .map(|(b, &skipped)| (!skipped).then(|| index.cell_of(b) as u32))
            .collect();
        let starts = &mut index.starts;
        for &c in cells.iter().flatten() {
            starts[c as usize + 1] += 1;
        }
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
        let mut next = starts.clone();
        index.samples = vec![0u32; starts[cols * rows] as usize];
        for (i, &c) in cells.iter().enumerate() {
            if let Some(c) = c {
                index.samples[next[c as usize] as usize] = i as u32;
                next[c as usize] += 1;
            }
        }
        index
    }

    /// The cell (row after row) holding the centre of bounds `b`.
    fn cell_of(&self, b: &[f32; 5]) -> usize {
        let c = centre(b);
        let x = index_at_most((c[0] - self.origin[0]) / self.cell, self.cols - 1);
        let y = index_at_most((c[1] - self.origin[1]) / self.cell, self.rows - 1);
        y * self.cols + x
    }

    /// The columns and rows of the cells whose samples' bounds may meet `u0..u1` x `v0..v1`.
    fn cells_near(&self, u0: f32, u1: f32, v0: f32, v1: f32) -> (Range<usize>, Range<usize>) {
        let span = |a: f32, b: f32, k: usize, n: usize| {
            let lo = ((a - self.pad[k] - self.origin[k]) / self.cell).floor().max(0.0) as usize;
            let hi = (((b + self.pad[k] - self.origin[k]) / self.cell).floor().max(-1.0) + 1.0) as usize;
            lo.min(n)..hi.min(n)
        };
        (span(u0, u1, 0, self.cols), span(v0, v1, 1, self.rows))
    }

    /// Calls `f` with every indexed sample whose bounds may meet `u0..u1` x `v0..v1`.
    fn for_each_near(&self, u0: f32, u1: f32, v0: f32, v1: f32, mut f: impl FnMut(usize)) {
        let (xs, ys) = self.cells_near(u0, u1, v0, v1);
        for y in ys {
            // The row's cells are adjacent: their samples are one run of the list.
            let (first, end) = (
                self.starts[y * self.cols + xs.start],
                self.starts[y * self.cols + xs.end],
            );
            for &s in &self.samples[first as usize..end as usize] {
                f(s as usize);
            }
        }
    }
}

/// Coordinate `k` of point `i` of Roberts' R4 sequence (additive recurrence on powers of
/// the generalised golden ratio for four dimensions).
fn r4(i: u64, k: usize) -> f64 {
    // 1 / φ^(k+1) for φ = 1.1673039782614187, the root of x^5 = x + 1.
    const ALPHA: [f64; 4] = [
        0.856_674_883_854_503,
        0.733_891_856_627_126,
        0.628_707_787_880_657,
        0.538_597_650_773_492,
    ];
    positive_fract(0.5 + ALPHA[k] * i as f64)
}

/// `x.fract()` for a non-negative `x` below 2^53, by an integer cast: `f64::fract` is a
/// libm call on the baseline x86-64 target (no SSE4.1 rounding), and the draw takes four
/// a sample. The same bits: truncating towards zero is what `fract` subtracts.
fn positive_fract(x: f64) -> f64 {
    x - (x as i64) as f64
}

impl TargetSamples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.footprints.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.footprints.is_empty()
    }
}

fn sample_points(footprint: &Obb2, height: f32, res: f32) -> [Point3; 8] {
    // The footprint pulled half a voxel in (never past half its size).
    let half = footprint.half - (Vector2::repeat(res) / 2.0).inf(&(footprint.half * 0.5));
    let (u, v) = (footprint.u * half.x, footprint.v * half.y);
    let o = footprint.center;
    let c = [o - u - v, o + u - v, o + u + v, o - u + v];
    let (low, high) = (1.5 * res, height - 0.5 * res);
    [
        Point3::new(c[0].x, c[0].y, low),
        Point3::new(c[1].x, c[1].y, low),
        Point3::new(c[2].x, c[2].y, low),
        Point3::new(c[3].x, c[3].y, low),
        Point3::new(c[0].x, c[0].y, high),
        Point3::new(c[1].x, c[1].y, high),
        Point3::new(c[2].x, c[2].y, high),
        Point3::new(c[3].x, c[3].y, high),
    ]
}

/// How far behind an object's box, away from the camera, occupied voxels count as its own:
/// the back of an object seen from another side in an earlier cloud (a box refit from its
/// front alone is shallower than what the earlier clouds marked occupied), metres.
pub const BACK_REACH: f32 = 0.05;

/// Draws up to `params.target_samples` target poses (Halton points over the workspace and
/// yaw, shifted by the seed) and classifies what hides each.
pub fn sample_targets(scene: &ShelfScene, params: &ShelfParams, columns: &FreeColumns) -> TargetSamples {
    let world = scene.world;
    let res = world.resolution();
    let (lo, hi) = scene.extent;
    let t = params.target_size;
    let boxes: Vec<UprightBox> = scene.objects.iter().map(|o| o.upright(&o.footprint)).collect();
    // Samples keep clear of what was seen of each object: the back of a box whose depth
    // perception only guessed may hold the target (it is hidden by that object).
    let object_obbs: Vec<Obb2> = scene
        .objects
        .iter()
        .map(|o| Obb2::from(&o.seen_footprint()))
        .collect();
    let shift = [
        (params.seed.wrapping_mul(0x9E37_79B9) % 1000) as f32 / 1000.0,
        (params.seed.wrapping_mul(0x85EB_CA6B) % 1000) as f32 / 1000.0,
        (params.seed.wrapping_mul(0xC2B2_AE35) % 1000) as f32 / 1000.0,
    ];
    // Candidate centres come from the columns never seen free (the hidden space), so few
    // are rejected; a four-dimensional low-discrepancy point (Roberts' R4 sequence, shifted
    // by the seed) picks the column, the offset within it and the yaw.
    // Hidden columns a target could stand on: not under an object (nor so close to one that
    // the target would overlap it).
    let grown: Vec<Obb2> = object_obbs
        .iter()
        .map(|o| Obb2 {
            half: o.half + Vector2::repeat(t.x.min(t.y) / 2.0),
            ..*o
        })
        .collect();
    let distance = columns.free_distance();
    // A footprint is clear of free columns when its circumradius (plus a column's
    // half-diagonal) is below the distance to the nearest one.
    let reach = t.xy().norm() / 2.0 + res;
    // A free column nearer the centre than this lies under the footprint whatever its yaw
    // (the chamfer distance overestimates by at most 8%).
    let inner = t.x.min(t.y) / 2.0 / 1.09 - 0.71 * res;
    // Columns no sample can be centred on are dropped before drawing: too near the
    // workspace's edge, or a free column, for any yaw.
    let edge = t.x.min(t.y) / 2.0 - res;
    let mut hidden_cells = columns.hidden_cells(
        &Point2::new(lo.x + edge, lo.y + edge),
        &Point2::new(hi.x - edge, hi.y - edge),
    );
    hidden_cells.retain(|c| !grown.iter().any(|o| o.contains(c)) && columns.at(&distance, c) >= inner);
    // Every footprint drawn has the target's size: how near each object it takes the
    // overlap's axes is the same for all of them.
    let target_obb = Obb2::from(&Rectangle {
        center: Point2::origin(),
        size: t.xy(),
        yaw: 0.0,
    });
    let object_reach: Vec<f32> = object_obbs.iter().map(|o| o.reach(&target_obb, 0.0)).collect();
    // The draw, beside the static occluders' view below (neither needs the other).
    let draw = || {
        let mut footprints = Vec::with_capacity(params.target_samples);
        let mut obbs = Vec::with_capacity(params.target_samples);
        let attempts = if hidden_cells.is_empty() {
            0
        } else {
            params.target_samples as u64 * 5
        };
        if let Some(truth) = params.known_target {
            // The oracle's one sample: where the target really is.
            footprints.push(truth);
            obbs.push(Obb2::from(&truth));
        }
        let attempts = if params.known_target.is_some() {
            0
        } else {
            attempts
        };
        // Attempt `i`, kept or not: what it keeps depends on `i` alone.
        let attempt = |i: u64| -> Option<(Rectangle, Obb2)> {
            let u = |k: usize| positive_fract(r4(i, k) + f64::from(shift[k % 3]) * (k as f64 + 1.0)) as f32;
            let cell = hidden_cells[index_at_most(u(0) * hidden_cells.len() as f32, hidden_cells.len() - 1)];
            let footprint = Rectangle {
                center: cell + Vector2::new(u(1) - 0.5, u(2) - 0.5) * res,
                size: t.xy(),
                yaw: (u(3) - 0.5) * std::f32::consts::PI,
            };
            let obb = Obb2::from(&footprint);
            let (blo, bhi) = obb.bounds();
            if blo.x < lo.x || blo.y < lo.y || bhi.x > hi.x || bhi.y > hi.y {
                return None;
            }
            if object_obbs
                .iter()
                .zip(&object_reach)
                .any(|(o, &reach)| o.overlaps_within(&obb, 0.0, reach))
            {
                return None;
            }
            // Far from every free column: accepted at once; a free column well inside the
            // footprint: rejected at once; in between, checked column by column.
            let clearance = columns.at(&distance, &footprint.center);
            if clearance < inner || (clearance < reach && columns.any_free_under_obb(&obb)) {
                return None;
            }
            Some((footprint, obb))
        };
        // The samples are the first `target_samples` attempts kept, in order. Attempts are
        // tried a block at a time in parallel, each block about what the samples still
        // wanted need (about two attempts in three are kept), so that however many threads
        // run them, the samples are the same and few attempts are tried past the last one
        // kept.
        let mut next = 1u64;
        while footprints.len() < params.target_samples && next <= attempts {
            let wanted = params.target_samples - footprints.len();
            let block = (wanted as u64 * 3 / 2 + DRAW_BLOCK_MIN).min(attempts - next + 1);
            let drawn = in_pieces_kept(block as usize, PARALLEL_MIN_LEN, |r| {
                (next + r.start as u64..next + r.end as u64).filter_map(attempt)
            });
            for (footprint, obb) in drawn.into_iter().take(wanted) {
                footprints.push(footprint);
                obbs.push(obb);
            }
            next += block;
        }
        (footprints, obbs)
    };
    // The static occluders: occupied voxels that no object explains (walls, unseen clutter),
    // the objects' own voxels (one voxel around their boxes) and the support layer left out.
    // A known target's own voxels (part of it may be seen, too little to recognise) are
    // left out too: they hide nothing of it.
    let known = params.known_target.map(|f| UprightBox {
        center: crate::math::Point3::new(f.center.x, f.center.y, t.z / 2.0),
        size: crate::math::Vector3::new(f.size.x, f.size.y, t.z),
        yaw: f.yaw,
    });
    let grown: Vec<UprightBox> = boxes
        .iter()
        .chain(known.iter())
        .map(|b| UprightBox {
            size: b.size + crate::math::Vector3::repeat(2.0 * res),
            ..*b
        })
        .collect();
    // A voxel is a box's own when the segment from it [`BACK_REACH`] towards the camera
    // (on the floor plane) meets the box: it lies in what the box sweeps moving away.
    let camera_xy = scene.model_from_camera.translation.vector.xy();
    let owners: Vec<Owner> = grown.iter().map(|b| Owner::new(b, &camera_xy)).collect();
    let ((footprints, obbs), view) = rayon::join(draw, || {
        VisibilityMap::with_filter(world, &scene.model_from_camera, &scene.intrinsics, |c| {
            c.z > res && !owners.iter().any(|o| o.owns(c))
        })
    });
    let camera_from_model = scene.model_from_camera.inverse();
    let shadows: Vec<Shadow> = boxes
        .iter()
        .map(|b| Shadow::new(b, &scene.model_from_camera))
        .collect();
    let rotation = camera_from_model.rotation.to_rotation_matrix().into_inner();
    let translation = camera_from_model.translation.vector;
    // Each sample is classified on its own, in parallel, and the results kept in order.
    let classify = |f: &Obb2| {
        let pts = sample_points(f, t.z, res);
        let mut b = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.0,
        ];
        let mut image = [[0.0f32; 3]; 8];
        let mut nearest = f32::INFINITY;
        for (k, p) in pts.iter().enumerate() {
            let c = rotation * p.coords + translation;
            let inverse = 1.0 / c.z.max(1e-3);
            let (x, y) = (c.x * inverse, c.y * inverse);
            image[k] = [x, y, c.z];
            // Comparisons, not `f32::min`: its NaN handling costs instructions, and no
            // coordinate here is NaN (the depth is clamped before the division), so the
            // bounds are the same.
            b[0] = if x < b[0] { x } else { b[0] };
            b[1] = if x > b[1] { x } else { b[1] };
            b[2] = if y < b[2] { y } else { b[2] };
            b[3] = if y > b[3] { y } else { b[3] };
            b[4] = if c.z > b[4] { c.z } else { b[4] };
            nearest = if c.z < nearest { c.z } else { nearest };
        }
        let hidden_for_good = !view.all_visible_normalised(&image, &[b[0], b[1], b[2], b[3], nearest]);
        let mut mask = ObjectMask::EMPTY;
        // What something static hides, no object's move reveals: no mask needed.
        for (j, shadow) in shadows
            .iter()
            .enumerate()
            .take(if hidden_for_good { 0 } else { MAX_OBJECTS })
        {
            if casts_over(shadow, &b, &pts, &image) {
                mask |= ObjectMask::of(j);
            }
        }
        (pts, (mask, (hidden_for_good, (b, image))))
    };
    #[allow(clippy::type_complexity)] // the five columns of the samples, unzipped in one pass
    let (points, (occluders, (static_hidden, (bounds, projected)))): (
        Vec<[Point3; 8]>,
        (Vec<ObjectMask>, (Vec<bool>, (Vec<[f32; 5]>, Vec<[[f32; 3]; 8]>))),
    ) = obbs
        .par_iter()
        .with_min_len(PARALLEL_MIN_LEN)
        .map(classify)
        .unzip();
    // The index beside the samples' depths (neither needs the other).
    let (index, depth) = rayon::join(
        || ImageIndex::new(&bounds, &static_hidden),
        || {
            footprints
                .iter()
                .map(|f| columns.at(&distance, &f.center))
                .collect()
        },
    );
    TargetSamples {
        depth,
        footprints,
        points,
        occluders,
        static_hidden,
        index,
        bounds,
        projected,
    }
}

/// An object's box (grown by a voxel) as the owner of the occupied voxels in what it sweeps
/// moving [`BACK_REACH`] away from the camera.
struct Owner {
    slab: Slab,
    /// `BACK_REACH` away from the camera, on the floor plane.
    back: Vector3,
    centre: Point2,
    /// The squared distance on the floor plane from `centre` beyond which no voxel is the
    /// box's: its footprint's circumradius, the back reach and a millimetre, far more than
    /// the segment test's rounding.
    reach_squared: f32,
}

impl Owner {
    fn new(b: &UprightBox, camera_xy: &Vector2) -> Self {
        let away = (b.center.xy().coords - camera_xy)
            .try_normalize(1e-6)
            .unwrap_or_else(Vector2::y);
        let reach = b.size.xy().norm() / 2.0 + BACK_REACH + 1e-3;
        Self {
            slab: Slab::from(b),
            back: Vector3::new(away.x, away.y, 0.0) * BACK_REACH,
            centre: b.center.xy(),
            reach_squared: reach * reach,
        }
    }

    /// Whether voxel centre `c` is the box's: the segment from it `BACK_REACH` towards the
    /// camera meets the box. Far from the box's footprint, no segment test is needed.
    fn owns(&self, c: &Point3) -> bool {
        (c.xy() - self.centre).norm_squared() <= self.reach_squared && self.slab.hit(c, &(c - self.back))
    }
}

/// Whether `shadow` hides some point of a sample (its points, their projections, and its
/// image bounds), after the cheap test of the bounds.
fn casts_over(shadow: &Shadow, bounds: &[f32; 5], points: &[Point3; 8], projected: &[[f32; 3]; 8]) -> bool {
    may_hide(shadow.bounds(), bounds) && points.iter().zip(projected).any(|(p, q)| shadow.hides(p, q))
}

/// Whether a box with image bounds `view` can hide a sample with bounds `sample`.
fn may_hide(view: Option<&[f32; 5]>, sample: &[f32; 5]) -> bool {
    view.is_none_or(|v| {
        sample[1] >= v[0] && sample[0] <= v[1] && sample[3] >= v[2] && sample[2] <= v[3] && sample[4] > v[4]
    })
}

/// The samples a box would hide (some sample point behind it).
pub fn hidden_by(
    samples: &TargetSamples,
    shape: &UprightBox,
    model_from_camera: &crate::math::Isometry3,
) -> SampleSet {
    let mut bits = SampleSet::empty(samples.len());
    let shadow = Shadow::new(shape, model_from_camera);
    // Only samples whose image bounds meet the box's silhouette, and that reach farther
    // than its nearest point, can be behind it; samples something static hides do not
    // matter.
    let mut test = |s: usize| {
        if !samples.static_hidden[s]
            && casts_over(
                &shadow,
                &samples.bounds[s],
                &samples.points[s],
                &samples.projected[s],
            )
        {
            bits.insert(s);
        }
    };
    match shadow.bounds() {
        Some(v) => samples.index.for_each_near(v[0], v[1], v[2], v[3], &mut test),
        None => (0..samples.len()).for_each(&mut test),
    }
    bits
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_19_the_image_index_visits_each_cells_samples_in_order() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        let bounds: Vec<[f32; 5]> = (0..3000)
            .map(|_| {
                let (u, v) = (rng.random_range(-0.6f32..0.6), rng.random_range(-0.4f32..0.4));
                let (w, h) = (rng.random_range(0.0f32..0.05), rng.random_range(0.0f32..0.05));
                [u - w, u + w, v - h, v + h, rng.random_range(0.5f32..2.0)]
            })
            .collect();
        let skip: Vec<bool> = (0..bounds.len()).map(|_| rng.random_bool(0.2)).collect();
        let index = ImageIndex::new(&bounds, &skip);
        // What a list per cell holds: the samples centred in it, ascending.
        let mut cells = vec![Vec::new(); index.cols * index.rows];
        for (i, b) in bounds.iter().enumerate().filter(|(i, _)| !skip[*i]) {
            cells[index.cell_of(b)].push(i);
        }
        let windows = [
            (-0.1, 0.05, -0.2, 0.1),
            (-1.0, 1.0, -1.0, 1.0),
            (0.3, 0.31, 0.0, 0.01),
            (2.0, 3.0, 2.0, 3.0),
        ];
        for (u0, u1, v0, v1) in windows {
            let mut got = Vec::new();
            index.for_each_near(u0, u1, v0, v1, |s| got.push(s));
            let (xs, ys) = index.cells_near(u0, u1, v0, v1);
            let want: Vec<usize> = ys
                .flat_map(|y| xs.clone().map(move |x| (x, y)))
                .flat_map(|(x, y)| cells[y * index.cols + x].iter().copied())
                .collect();
            assert_eq!(got, want, "{u0} {u1} {v0} {v1}");
            // Every sample near the window is visited: its centre within the padded window.
            for (i, b) in bounds.iter().enumerate().filter(|(i, _)| !skip[*i]) {
                let (cu, cv) = ((b[0] + b[1]) / 2.0, (b[2] + b[3]) / 2.0);
                if b[1] >= u0 && b[0] <= u1 && b[3] >= v0 && b[2] <= v1 {
                    assert!(
                        got.contains(&i),
                        "sample {i} ({cu}, {cv}) meets the window but is not visited"
                    );
                }
            }
        }
        assert!(!index.samples.is_empty() && index.samples.len() < bounds.len());
    }

    #[test]
    fn issue_19_the_draws_fract_is_f64_fract_bit_for_bit() {
        // What the draw takes the fraction of: R4's terms and those shifted by the seed.
        let alphas = [
            0.856_674_883_854_503,
            0.733_891_856_627_126,
            0.628_707_787_880_657,
            0.538_597_650_773_492,
        ];
        let shifts = [0.0, 0.123, 0.999];
        for i in 0..200_000u64 {
            for (k, alpha) in alphas.iter().enumerate() {
                let term = 0.5 + alpha * i as f64;
                assert_eq!(positive_fract(term).to_bits(), term.fract().to_bits(), "{term}");
                let shifted = r4(i, k) + shifts[k % 3] * (k as f64 + 1.0);
                assert_eq!(
                    positive_fract(shifted).to_bits(),
                    shifted.fract().to_bits(),
                    "{shifted}"
                );
            }
        }
        for x in [0.0, 1.0, 2.5, 0.999_999_999, 4_503_599_627_370_495.5, 1e15 + 0.25] {
            assert_eq!(positive_fract(x).to_bits(), x.fract().to_bits(), "{x}");
        }
    }
}
