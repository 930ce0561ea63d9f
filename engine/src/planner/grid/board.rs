//! The grid world's geometry (paper III): cells as bits of a `u64`, row 0 nearest the camera,
//! the camera looking along each column.

use thiserror::Error;

/// A set of cells, one bit per cell, row-major (`index = row * cols + col`).
pub type CellMask = u64;

/// Errors in describing a grid or a placement on it.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GridError {
    /// A grid needs at least one row and one column.
    #[error("the grid must have at least one row and one column (got {rows} x {cols})")]
    Empty {
        /// Rows asked for.
        rows: usize,
        /// Columns asked for.
        cols: usize,
    },
    /// Cells are bits of a `u64`, so a grid holds at most 64 of them (8 x 8).
    #[error("a grid holds at most 64 cells (got {rows} x {cols} = {})", rows * cols)]
    TooLarge {
        /// Rows asked for.
        rows: usize,
        /// Columns asked for.
        cols: usize,
    },
    /// More objects than cells.
    #[error("{objects} objects do not fit in {cells} cells")]
    TooManyObjects {
        /// Objects asked for.
        objects: usize,
        /// Cells in the grid.
        cells: usize,
    },
    /// A placement names a cell outside the grid.
    #[error("cell index {index} is out of range for a grid of {cells} cells")]
    CellOutOfRange {
        /// The offending index.
        index: usize,
        /// Cells in the grid.
        cells: usize,
    },
    /// A placement names one cell twice.
    #[error("cell index {index} appears more than once")]
    RepeatedCell {
        /// The repeated index.
        index: usize,
    },
}

/// The size of a grid world and the masks derived from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Board {
    rows: u8,
    cols: u8,
    all: CellMask,
}

impl Board {
    /// A `rows` x `cols` grid (at most 64 cells).
    pub fn new(rows: usize, cols: usize) -> Result<Self, GridError> {
        if rows == 0 || cols == 0 {
            return Err(GridError::Empty { rows, cols });
        }
        if rows * cols > 64 {
            return Err(GridError::TooLarge { rows, cols });
        }
        let cells = rows * cols;
        let all = if cells == 64 {
            u64::MAX
        } else {
            (1u64 << cells) - 1
        };
        Ok(Self {
            rows: rows as u8,
            cols: cols as u8,
            all,
        })
    }

    /// Rows (row 0 is nearest the camera).
    pub fn rows(&self) -> usize {
        self.rows as usize
    }

    /// Columns.
    pub fn cols(&self) -> usize {
        self.cols as usize
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.rows() * self.cols()
    }

    /// Every cell.
    pub fn all(&self) -> CellMask {
        self.all
    }

    /// The cell at `row`, `col`.
    pub fn cell(&self, row: usize, col: usize) -> usize {
        row * self.cols() + col
    }

    /// The column of `cell`.
    pub fn col_of(&self, cell: usize) -> usize {
        cell % self.cols()
    }

    /// The row of `cell`.
    pub fn row_of(&self, cell: usize) -> usize {
        cell / self.cols()
    }

    /// The cells of column `col`, walked from the camera outwards.
    pub fn column(&self, col: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.rows()).map(move |row| self.cell(row, col))
    }

    /// Checks a placement (distinct in-range cell indices) and returns it as a mask.
    pub fn placement_mask(&self, cells: &[usize]) -> Result<CellMask, GridError> {
        if cells.len() > self.cells() {
            return Err(GridError::TooManyObjects {
                objects: cells.len(),
                cells: self.cells(),
            });
        }
        let mut mask = 0;
        for &index in cells {
            if index >= self.cells() {
                return Err(GridError::CellOutOfRange {
                    index,
                    cells: self.cells(),
                });
            }
            if mask & bit(index) != 0 {
                return Err(GridError::RepeatedCell { index });
            }
            mask |= bit(index);
        }
        Ok(mask)
    }
}

/// The mask of one cell.
pub fn bit(cell: usize) -> CellMask {
    1u64 << cell
}

/// Whether `cell` is in `mask`.
pub fn has(mask: CellMask, cell: usize) -> bool {
    mask & bit(cell) != 0
}

/// The cells of `mask`, lowest index first.
pub fn cells_of(mut mask: CellMask) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        if mask == 0 {
            return None;
        }
        let cell = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        Some(cell)
    })
}
