//! The columns of voxels over the support, seen free or not: where a target standing there
//! would have been seen, how far each column is from one seen free, and what lies under a
//! footprint. Target samples and placements both ask it.

use super::geometry::Obb2;
use crate::math::{Point2, index_at_most};
use crate::perception::Rectangle;
use crate::world::{ColumnStates, WorldModel};

/// Per column of voxels over the support: whether any voxel between one voxel above the
/// support and `height` is known free (a target standing there would be seen).
pub(super) struct FreeColumns {
    origin: Point2,
    res: f32,
    nx: usize,
    ny: usize,
    free: Vec<bool>,
    /// Per row, the free columns before each column (`nx + 1` counts a row): whether a run
    /// of a row holds any free column, in two reads.
    free_before: Vec<u32>,
    /// Any voxel in the same band known occupied.
    occupied: Vec<bool>,
}

impl FreeColumns {
    pub(super) fn new(world: &WorldModel, from: f32, height: f32) -> Self {
        let dims = world.dims();
        let (nx, ny) = (dims[0] as usize, dims[1] as usize);
        let o = world.origin();
        let res = world.resolution();
        let z0 = (((from - o.z) / res).floor().max(0.0) as u32).min(dims[2]);
        let z1 = (((height - o.z) / res).ceil().max(0.0) as u32).min(dims[2]);
        let ColumnStates { free, occupied } = world.column_states(z0, z1);
        let mut free_before = Vec::with_capacity(ny * (nx + 1));
        for row in free.chunks_exact(nx.max(1)).take(ny) {
            let mut count = 0u32;
            free_before.push(0);
            for &f in row {
                count += u32::from(f);
                free_before.push(count);
            }
        }
        Self {
            origin: o.xy(),
            res,
            nx,
            ny,
            free,
            free_before,
            occupied,
        }
    }

    /// Whether any of columns `x0..=x1` of row `y` was seen free.
    fn any_free_in_row(&self, y: usize, x0: usize, x1: usize) -> bool {
        let counts = &self.free_before[y * (self.nx + 1)..(y + 1) * (self.nx + 1)];
        counts[x1 + 1] > counts[x0]
    }

    /// Calls `f` with the free flag of every column whose centre lies under `footprint`,
    /// stopping when it returns `false`; returns whether it never did.
    fn all_under(&self, footprint: &Rectangle, f: impl FnMut(Point2, bool, bool) -> bool) -> bool {
        self.all_under_obb(&Obb2::from(footprint), f)
    }

    fn all_under_obb(&self, obb: &Obb2, mut f: impl FnMut(Point2, bool, bool) -> bool) -> bool {
        let ((x0, x1), (y0, y1)) = self.cells_under(obb);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let centre = self.centre(x, y);
                if obb.contains(&centre)
                    && !f(centre, self.free[y * self.nx + x], self.occupied[y * self.nx + x])
                {
                    return false;
                }
            }
        }
        true
    }

    /// The columns (first and last, along x and along y) that `obb`'s axis-aligned bounds
    /// cover, clamped to the grid.
    fn cells_under(&self, obb: &Obb2) -> ((usize, usize), (usize, usize)) {
        let (lo, hi) = obb.bounds();
        let cell = |v: f32, o: f32, n: usize| {
            // Flooring first changes nothing: a negative cell clamps to 0 either way, and a
            // cast truncates a non-negative one (`floor` is a libm call here).
            index_at_most(((v - o) / self.res).max(0.0), n.saturating_sub(1))
        };
        (
            (
                cell(lo.x, self.origin.x, self.nx),
                cell(hi.x, self.origin.x, self.nx),
            ),
            (
                cell(lo.y, self.origin.y, self.ny),
                cell(hi.y, self.origin.y, self.ny),
            ),
        )
    }

    /// The centre of column `x`, `y`.
    fn centre(&self, x: usize, y: usize) -> Point2 {
        Point2::new(
            self.origin.x + (x as f32 + 0.5) * self.res,
            self.origin.y + (y as f32 + 0.5) * self.res,
        )
    }

    /// Per column, the distance (metres, chamfer 3-4 approximation from below) to the
    /// nearest column seen free.
    pub(super) fn free_distance(&self) -> Vec<f32> {
        let (nx, ny) = (self.nx, self.ny);
        let far = 1e9f32;
        let mut d: Vec<f32> = self.free.iter().map(|&f| if f { 0.0 } else { far }).collect();
        let (a, b) = (1.0f32, std::f32::consts::SQRT_2);
        for y in 0..ny {
            for x in 0..nx {
                let mut v = d[y * nx + x];
                if x > 0 {
                    v = v.min(d[y * nx + x - 1] + a);
                }
                if y > 0 {
                    v = v.min(d[(y - 1) * nx + x] + a);
                    if x > 0 {
                        v = v.min(d[(y - 1) * nx + x - 1] + b);
                    }
                    if x + 1 < nx {
                        v = v.min(d[(y - 1) * nx + x + 1] + b);
                    }
                }
                d[y * nx + x] = v;
            }
        }
        for y in (0..ny).rev() {
            for x in (0..nx).rev() {
                let mut v = d[y * nx + x];
                if x + 1 < nx {
                    v = v.min(d[y * nx + x + 1] + a);
                }
                if y + 1 < ny {
                    v = v.min(d[(y + 1) * nx + x] + a);
                    if x + 1 < nx {
                        v = v.min(d[(y + 1) * nx + x + 1] + b);
                    }
                    if x > 0 {
                        v = v.min(d[(y + 1) * nx + x - 1] + b);
                    }
                }
                d[y * nx + x] = v;
            }
        }
        d.iter().map(|v| v * self.res).collect()
    }

    /// The distance map entry under `p`.
    pub(super) fn at(&self, map: &[f32], p: &Point2) -> f32 {
        let x = index_at_most(((p.x - self.origin.x) / self.res).max(0.0), self.nx - 1);
        let y = index_at_most(((p.y - self.origin.y) / self.res).max(0.0), self.ny - 1);
        map[y * self.nx + x]
    }

    /// Centres of the columns inside `lo..hi` never seen free.
    pub(super) fn hidden_cells(&self, lo: &Point2, hi: &Point2) -> Vec<Point2> {
        let mut out = Vec::new();
        for y in 0..self.ny {
            for x in 0..self.nx {
                let c = self.centre(x, y);
                if !self.free[y * self.nx + x] && c.x >= lo.x && c.x <= hi.x && c.y >= lo.y && c.y <= hi.y {
                    out.push(c);
                }
            }
        }
        out
    }

    /// Whether any column under `obb` has a free voxel. The columns are those
    /// [`Self::all_under_obb`] walks, but a column's flag is read before whether its centre
    /// lies under `obb` is worked out: most columns near a footprint are not free.
    pub(super) fn any_free_under_obb(&self, obb: &Obb2) -> bool {
        let ((x0, x1), (y0, y1)) = self.cells_under(obb);
        // A row with no free column under the bounds needs no column's test.
        (y0..=y1).any(|y| {
            if !self.any_free_in_row(y, x0, x1) {
                return false;
            }
            let row = &self.free[y * self.nx..(y + 1) * self.nx];
            (x0..=x1).any(|x| row[x] && obb.contains(&self.centre(x, y)))
        })
    }

    /// Whether every column under `footprint`, except those under `except`, was seen free.
    pub(super) fn all_free_under(&self, footprint: &Rectangle, except: Option<&Rectangle>) -> bool {
        self.all_under(footprint, |centre, free, _| {
            free || except.is_some_and(|e| e.contains(&centre))
        })
    }

    /// Columns under `footprint`, except those under any of `except`: how many were seen
    /// free, and whether any holds a known occupied voxel.
    pub(super) fn survey_except(&self, footprint: &Rectangle, except: &[Rectangle]) -> (usize, usize, bool) {
        let (mut cells, mut free, mut occupied) = (0, 0, false);
        self.all_under(footprint, |centre, f, o| {
            if !except.iter().any(|e| e.contains(&centre)) {
                cells += 1;
                free += usize::from(f);
                occupied |= o;
            }
            true
        });
        (cells, free, occupied)
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::math::{Point3, Vector2};
    use crate::world::VoxelState;

    /// Issue 19: skipping the rows with no free column under a footprint's bounds answers as
    /// testing every column under it does.
    #[test]
    fn issue_19_any_free_under_a_footprint_is_what_its_columns_say() {
        let mut world =
            WorldModel::new(Point3::new(-0.3, 0.0, -0.02), Point3::new(0.3, 0.5, 0.2), 0.01).unwrap();
        let dims = world.dims();
        let mut rng = ChaCha8Rng::seed_from_u64(19);
        // Free columns alone and in clusters, as a cloud leaves them.
        for _ in 0..150 {
            let (x, y) = (rng.random_range(0..dims[0]), rng.random_range(0..dims[1]));
            for dx in 0..rng.random_range(1..4) {
                if x + dx < dims[0] {
                    world.set([x + dx, y, 5], VoxelState::Free);
                }
            }
        }
        let columns = FreeColumns::new(&world, 0.02, 0.12);
        let (mut free, mut clear) = (0, 0);
        for _ in 0..20_000 {
            let footprint = Rectangle {
                center: Point2::new(rng.random_range(-0.32..0.32), rng.random_range(-0.02..0.52)),
                size: Vector2::new(rng.random_range(0.01..0.09), rng.random_range(0.01..0.09)),
                yaw: rng.random_range(-3.2..3.2),
            };
            let mut any = false;
            columns.all_under(&footprint, |_, f, _| {
                any |= f;
                true
            });
            assert_eq!(
                columns.any_free_under_obb(&Obb2::from(&footprint)),
                any,
                "{footprint:?}"
            );
            if any {
                free += 1;
            } else {
                clear += 1;
            }
        }
        assert!(
            free > 2_000 && clear > 2_000,
            "{free} with a free column, {clear} without"
        );
    }
}
