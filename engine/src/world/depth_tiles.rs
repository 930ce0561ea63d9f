//! The depth image in tiles of 8 x 8 pixels: each tile's nearest and farthest depth and
//! whether it has holes, and the bounds over the tiles a cube's image covers, which tell
//! integration whether the cube is all free, all behind the surface, or mixed.

use std::borrow::Cow;
use std::cell::Cell;

use crate::math::Point3;
use crate::parallel::in_pieces;

/// Pixels along each side of a depth tile.
pub(crate) const TILE: usize = 8;

/// Nearest and farthest valid depth of a tile, and whether any of its pixels is NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TileDepth {
    min: f32,
    max: f32,
    holes: bool,
}

/// Tiles along each side of a block of tiles, whose [`TileDepth`] is kept too: a cube near
/// the camera covers hundreds of tiles, and its query reads the blocks it covers whole.
const BLOCK: usize = 8;

/// Where a cube's depth bounds come from: each tile row's runs of 2^k tiles when every
/// tile's depth is known already (a steady camera's next cloud: a query reads two runs a
/// tile row), else tiles and blocks worked out as queries need them.
pub(super) enum DepthTiles<'a> {
    Runs(RowRuns<'a>),
    Lazy(LazyTiles<'a>),
}

/// Every tile's bounds, and each tile row's runs of them (shared by threads: nothing is
/// worked out as queries come).
pub(super) struct RowRuns<'a> {
    cols: usize,
    rows: usize,
    /// Every tile's bounds, row-major (the runs of one tile).
    known: Cow<'a, [TileDepth]>,
    /// `runs[k - 1][tv * cols + tu]`: tiles `tu..tu + 2^k` of tile row `tv`, k from 1 (where
    /// they fit).
    runs: Vec<Vec<TileDepth>>,
}

/// Per 8 x 8 pixel tile of the depth image, and per block of [`BLOCK`] x [`BLOCK`] tiles:
/// its [`TileDepth`], worked out the first time a cube's image covers it (a cloud integrated
/// by tiles looks at the few around what changed, not at the whole image).
pub(super) struct LazyTiles<'a> {
    points: &'a [Point3],
    width: usize,
    height: usize,
    cols: usize,
    rows: usize,
    tiles: Vec<Cell<Option<TileDepth>>>,
    block_cols: usize,
    blocks: Vec<Cell<Option<TileDepth>>>,
}

impl TileDepth {
    pub(crate) const EMPTY: Self = Self {
        min: f32::INFINITY,
        max: f32::NEG_INFINITY,
        holes: false,
    };

    /// A tile of holes only.
    #[cfg(test)]
    pub(crate) const EMPTY_WITH_HOLES: Self = Self {
        holes: true,
        ..Self::EMPTY
    };

    /// Takes in one more pixel's depth.
    #[inline]
    pub(crate) fn push(&mut self, d: f32) {
        // Without branches: a NaN compares false, so it leaves the bounds as they are.
        self.min = if d < self.min { d } else { self.min };
        self.max = if d > self.max { d } else { self.max };
        self.holes |= d.is_nan();
    }

    /// Takes in another tile's bounds (never NaN: plain comparisons).
    fn add(&mut self, other: &Self) {
        self.min = if other.min < self.min { other.min } else { self.min };
        self.max = if other.max > self.max { other.max } else { self.max };
        self.holes |= other.holes;
    }
}

impl<'a> DepthTiles<'a> {
    /// The tiles of `points`, an organized `width` x `height` cloud; `known`: every tile's
    /// depth already worked out (in row-major tile order), as [`TileMask`] keeps it.
    pub(super) fn new(
        points: &'a [Point3],
        width: usize,
        height: usize,
        known: Option<&'a [TileDepth]>,
    ) -> Self {
        let (cols, rows) = (width.div_ceil(TILE), height.div_ceil(TILE));
        match RowRuns::of_known(known, width, height) {
            Some(runs) => Self::Runs(runs),
            None => {
                let block_cols = cols.div_ceil(BLOCK);
                Self::Lazy(LazyTiles {
                    points,
                    width,
                    height,
                    cols,
                    rows,
                    tiles: vec![Cell::new(None); cols * rows],
                    block_cols,
                    blocks: vec![Cell::new(None); block_cols * rows.div_ceil(BLOCK)],
                })
            }
        }
    }

    /// Nearest and farthest depth and any hole over pixels `u0..=u1`, `v0..=v1`.
    pub(super) fn over(&self, u0: usize, u1: usize, v0: usize, v1: usize) -> (f32, f32, bool) {
        match self {
            Self::Runs(r) => r.over_pixels(u0, u1, v0, v1),
            Self::Lazy(l) => {
                let (tu0, tu1, tv0, tv1) = tile_range(l.cols, l.rows, u0, u1, v0, v1);
                l.over(tu0, tu1, tv0, tv1).bounds()
            }
        }
    }
}

/// The tiles of a `cols` x `rows` tile image that pixels `u0..=u1`, `v0..=v1` fall in.
fn tile_range(
    cols: usize,
    rows: usize,
    u0: usize,
    u1: usize,
    v0: usize,
    v1: usize,
) -> (usize, usize, usize, usize) {
    (
        u0 / TILE,
        (u1 / TILE).min(cols - 1),
        v0 / TILE,
        (v1 / TILE).min(rows - 1),
    )
}

impl TileDepth {
    fn bounds(&self) -> (f32, f32, bool) {
        (self.min, self.max, self.holes)
    }
}

impl RowRuns<'_> {
    fn new(known: Cow<'_, [TileDepth]>, cols: usize, rows: usize) -> RowRuns<'_> {
        let runs = row_runs(&known, cols);
        RowRuns {
            cols,
            rows,
            known,
            runs,
        }
    }

    /// The runs of `known` when it holds every tile of a `width` x `height` image (in
    /// row-major tile order, as [`TileMask`] keeps them).
    fn of_known(known: Option<&[TileDepth]>, width: usize, height: usize) -> Option<RowRuns<'_>> {
        let (cols, rows) = (width.div_ceil(TILE), height.div_ceil(TILE));
        known
            .filter(|k| k.len() == cols * rows)
            .map(|k| RowRuns::new(Cow::Borrowed(k), cols, rows))
    }

    /// Every tile of `points`, an organized `width` x `height` cloud, with its rows' runs:
    /// `known` when it holds every tile (as [`TileMask`] keeps them), else worked out at
    /// once (in parallel, a tile row at a time).
    pub(super) fn of_image<'k>(
        points: &[Point3],
        width: usize,
        height: usize,
        known: Option<&'k [TileDepth]>,
    ) -> RowRuns<'k> {
        if let Some(runs) = RowRuns::of_known(known, width, height) {
            return runs;
        }
        let (cols, rows) = (width.div_ceil(TILE), height.div_ceil(TILE));
        let known: Vec<TileDepth> = in_pieces(rows, 1, |r| {
            let mut tiles = vec![TileDepth::EMPTY; cols * r.len()];
            for v in r.start * TILE..(r.end * TILE).min(height) {
                let row = &mut tiles[(v / TILE - r.start) * cols..][..cols];
                for (u, p) in points[v * width..(v + 1) * width].iter().enumerate() {
                    row[u / TILE].push(p.z);
                }
            }
            tiles
        });
        RowRuns::new(Cow::Owned(known), cols, rows)
    }

    /// Nearest and farthest depth and any hole over pixels `u0..=u1`, `v0..=v1`.
    pub(super) fn over_pixels(&self, u0: usize, u1: usize, v0: usize, v1: usize) -> (f32, f32, bool) {
        let (tu0, tu1, tv0, tv1) = tile_range(self.cols, self.rows, u0, u1, v0, v1);
        self.over(tu0, tu1, tv0, tv1).bounds()
    }

    /// The bounds over tiles `tu0..=tu1`, `tv0..=tv1`: two runs of the longest power of two
    /// within the range cover each tile row (they may overlap: bounds do not mind).
    fn over(&self, tu0: usize, tu1: usize, tv0: usize, tv1: usize) -> TileDepth {
        let k = (tu1 - tu0 + 1).ilog2() as usize;
        let runs = if k == 0 {
            &self.known[..]
        } else {
            &self.runs[k - 1][..]
        };
        let last = tu1 + 1 - (1 << k);
        let mut all = TileDepth::EMPTY;
        for tv in tv0..=tv1 {
            let row = tv * self.cols;
            all.add(&runs[row + tu0]);
            all.add(&runs[row + last]);
        }
        all
    }
}

impl LazyTiles<'_> {
    fn tile(&self, tu: usize, tv: usize) -> TileDepth {
        let cell = &self.tiles[tv * self.cols + tu];
        if let Some(t) = cell.get() {
            return t;
        }
        let mut t = TileDepth::EMPTY;
        let (u0, u1) = (tu * TILE, ((tu + 1) * TILE).min(self.width));
        for v in tv * TILE..((tv + 1) * TILE).min(self.height) {
            for p in &self.points[v * self.width + u0..v * self.width + u1] {
                t.push(p.z);
            }
        }
        cell.set(Some(t));
        t
    }

    fn block(&self, bu: usize, bv: usize) -> TileDepth {
        let cell = &self.blocks[bv * self.block_cols + bu];
        if let Some(b) = cell.get() {
            return b;
        }
        let b = self.tiles_over(
            bu * BLOCK,
            ((bu + 1) * BLOCK).min(self.cols) - 1,
            bv * BLOCK,
            ((bv + 1) * BLOCK).min(self.rows) - 1,
        );
        cell.set(Some(b));
        b
    }

    fn tiles_over(&self, tu0: usize, tu1: usize, tv0: usize, tv1: usize) -> TileDepth {
        let mut all = TileDepth::EMPTY;
        for tv in tv0..=tv1 {
            for tu in tu0..=tu1 {
                all.add(&self.tile(tu, tv));
            }
        }
        all
    }

    /// The bounds over tiles `tu0..=tu1`, `tv0..=tv1`: the blocks the range covers whole,
    /// and the tiles of those it covers in part.
    fn over(&self, tu0: usize, tu1: usize, tv0: usize, tv1: usize) -> TileDepth {
        let mut all = TileDepth::EMPTY;
        for bv in tv0 / BLOCK..=tv1 / BLOCK {
            let (rv0, rv1) = (tv0.max(bv * BLOCK), tv1.min((bv + 1) * BLOCK - 1));
            let rows_whole = rv0 == bv * BLOCK && rv1 == ((bv + 1) * BLOCK).min(self.rows) - 1;
            for bu in tu0 / BLOCK..=tu1 / BLOCK {
                let (ru0, ru1) = (tu0.max(bu * BLOCK), tu1.min((bu + 1) * BLOCK - 1));
                let whole = rows_whole && ru0 == bu * BLOCK && ru1 == ((bu + 1) * BLOCK).min(self.cols) - 1;
                all.add(&if whole {
                    self.block(bu, bv)
                } else {
                    self.tiles_over(ru0, ru1, rv0, rv1)
                });
            }
        }
        all
    }
}

/// Each tile row's runs of 2^k tiles of `tiles` (`cols` a row, row-major), for every k
/// from 1 with 2^k up to `cols`: `runs[k - 1][tv * cols + tu]` folds tiles `tu..tu + 2^k`
/// of row `tv`; a run that would pass the row's end is left empty.
fn row_runs(tiles: &[TileDepth], cols: usize) -> Vec<Vec<TileDepth>> {
    let mut runs: Vec<Vec<TileDepth>> = Vec::new();
    let mut span = 1;
    while span * 2 <= cols {
        let below = runs.last().map_or(tiles, |level| &level[..]);
        let mut level = Vec::with_capacity(tiles.len());
        for half in below.chunks_exact(cols) {
            // The runs that fit: a run of `span` and the next one; then the row's end.
            let fit = cols + 1 - span * 2;
            level.extend(half[..fit].iter().zip(&half[span..]).map(|(a, b)| {
                let mut run = *a;
                run.add(b);
                run
            }));
            level.resize(level.len() + cols - fit, TileDepth::EMPTY);
        }
        runs.push(level);
        span *= 2;
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn issue_19_a_queries_bounds_are_the_same_from_row_runs_as_from_tiles_and_blocks() {
        // 75 tiles a row (not a power of two), the last tile column and row cut short.
        let (width, height): (usize, usize) = (597, 203);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        let points: Vec<Point3> = (0..width * height)
            .map(|i| {
                let z = match rng.random_range(0..30) {
                    0 => f32::NAN,
                    _ => rng.random_range(0.4..3.0f32),
                };
                // A band of holes only: tiles of NaN.
                let z = if (40..56).contains(&(i / width)) && i % width < 90 {
                    f32::NAN
                } else {
                    z
                };
                Point3::new(0.0, 0.0, z)
            })
            .collect();
        let (cols, rows) = (width.div_ceil(TILE), height.div_ceil(TILE));
        let mut known = vec![TileDepth::EMPTY; cols * rows];
        for (i, p) in points.iter().enumerate() {
            known[(i / width / TILE) * cols + (i % width) / TILE].push(p.z);
        }
        let whole = RowRuns::of_image(&points, width, height, None);
        assert_eq!(&whole.known[..], &known[..], "every tile worked out at once");
        let lazy = DepthTiles::new(&points, width, height, None);
        let steady = DepthTiles::new(&points, width, height, Some(&known));
        assert!(matches!(lazy, DepthTiles::Lazy(_)) && matches!(steady, DepthTiles::Runs(_)));
        let pixels = |u0: usize, u1: usize, v0: usize, v1: usize| {
            let mut all = TileDepth::EMPTY;
            for v in (v0 / TILE * TILE)..((v1 / TILE + 1) * TILE).min(height) {
                for u in (u0 / TILE * TILE)..((u1 / TILE + 1) * TILE).min(width) {
                    all.push(points[v * width + u].z);
                }
            }
            (all.min, all.max, all.holes)
        };
        let mut ranges = vec![
            (0, width - 1, 0, height - 1),
            (0, 89, 320, 447),
            (592, 596, 200, 202),
        ];
        for _ in 0..2000 {
            let (a, b) = (rng.random_range(0..width), rng.random_range(0..width));
            let (c, d) = (rng.random_range(0..height), rng.random_range(0..height));
            ranges.push((a.min(b), a.max(b), c.min(d), c.max(d)));
        }
        for (u0, u1, v0, v1) in ranges {
            let want = pixels(u0, u1, v0, v1);
            assert_eq!(
                lazy.over(u0, u1, v0, v1),
                want,
                "tiles and blocks, {u0}..{u1}, {v0}..{v1}"
            );
            assert_eq!(
                steady.over(u0, u1, v0, v1),
                want,
                "row runs, {u0}..{u1}, {v0}..{v1}"
            );
            assert_eq!(
                whole.over_pixels(u0, u1, v0, v1),
                want,
                "row runs of the whole image, {u0}..{u1}, {v0}..{v1}"
            );
        }
    }
}
