//! The grid world's belief and its rules (paper III): what is visible, which moves are
//! valid, and what a move is predicted to reveal.

use super::board::{Board, CellMask, bit, cells_of, has};
use crate::planner::model::{ExplorationModel, Gain, ObjectKey};

/// What is known of every cell: known free, known occupied, or (neither) unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct GridBelief {
    /// Cells known to be free.
    pub free: CellMask,
    /// Cells known to hold an object.
    pub occupied: CellMask,
}

impl GridBelief {
    /// Cells neither known free nor known occupied.
    pub fn unknown(&self, board: &Board) -> CellMask {
        board.all() & !(self.free | self.occupied)
    }
}

/// Move the object at `from` to the free cell `to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GridMove {
    /// Cell the object leaves.
    pub from: u8,
    /// Cell it is placed in.
    pub to: u8,
}

/// The grid world as the planner sees it.
#[derive(Debug, Clone, Copy)]
pub struct GridModel {
    board: Board,
}

impl GridModel {
    /// The model of `board`.
    pub fn new(board: Board) -> Self {
        Self { board }
    }

    /// The board.
    pub fn board(&self) -> &Board {
        &self.board
    }

    /// The first cell of `col`, from the camera, that is not known free, treating `ignore`
    /// (a moving object) as free. `None` when the whole column is free.
    pub fn first_not_free(&self, belief: &GridBelief, col: usize, ignore: CellMask) -> Option<usize> {
        let free = belief.free | ignore;
        self.board.column(col).find(|&cell| !has(free, cell))
    }

    /// Known objects the camera sees: the first non-free cell of a column, if occupied.
    pub fn visible_objects(&self, belief: &GridBelief) -> CellMask {
        (0..self.board.cols())
            .filter_map(|col| self.first_not_free(belief, col, 0))
            .filter(|&cell| has(belief.occupied, cell))
            .fold(0, |mask, cell| mask | bit(cell))
    }

    /// Known-free cells in front of the first non-free cell of `col` (ignoring `ignore`).
    fn visible_free_in(&self, belief: &GridBelief, col: usize, ignore: CellMask) -> CellMask {
        let free = belief.free | ignore;
        self.board
            .column(col)
            .take_while(|&cell| has(free, cell))
            .fold(0, |mask, cell| mask | bit(cell))
            & !ignore
    }

    /// Where the visible object at `from` may go: any known-free cell the camera sees,
    /// where the moving object does not block its own column.
    pub fn destinations(&self, belief: &GridBelief, from: usize) -> CellMask {
        let own = self.board.col_of(from);
        (0..self.board.cols()).fold(0, |mask, col| {
            let ignore = if col == own { bit(from) } else { 0 };
            mask | self.visible_free_in(belief, col, ignore)
        })
    }

    /// Applies a move to a belief without observing: the object's old cell is free,
    /// its new cell occupied.
    pub fn moved(belief: &GridBelief, action: &GridMove) -> GridBelief {
        let (from, to) = (bit(action.from as usize), bit(action.to as usize));
        GridBelief {
            free: (belief.free | from) & !to,
            occupied: (belief.occupied & !from) | to,
        }
    }

    fn unknown_per_column(&self, belief: &GridBelief) -> impl Iterator<Item = u64> + '_ {
        let unknown = belief.unknown(&self.board);
        (0..self.board.cols())
            .map(move |col| self.board.column(col).filter(|&cell| has(unknown, cell)).count() as u64)
    }
}

impl ExplorationModel for GridModel {
    type Belief = GridBelief;
    type Action = GridMove;

    fn unknown(&self, belief: &GridBelief) -> u64 {
        belief.unknown(&self.board).count_ones() as u64
    }

    fn actions(&self, belief: &GridBelief, out: &mut Vec<GridMove>) {
        for from in cells_of(self.visible_objects(belief)) {
            for to in cells_of(self.destinations(belief, from)) {
                out.push(GridMove {
                    from: from as u8,
                    to: to as u8,
                });
            }
        }
    }

    fn object(&self, action: &GridMove) -> ObjectKey {
        // Objects carry no identity in the grid: the cell an object stands in names it.
        ObjectKey::from(action.from)
    }

    fn object_after(&self, action: &GridMove) -> ObjectKey {
        ObjectKey::from(action.to)
    }

    fn predict(&self, belief: &GridBelief, action: &GridMove) -> GridBelief {
        let mut next = Self::moved(belief, action);
        // The vacated column is seen up to its first object; unknown cells in front of it
        // are assumed free (planning assumes unknown space holds nothing new).
        let col = self.board.col_of(action.from as usize);
        for cell in self.board.column(col) {
            if has(next.occupied, cell) {
                break;
            }
            next.free |= bit(cell);
        }
        next
    }

    fn gain_bound(&self, belief: &GridBelief, remaining: usize) -> Gain {
        // A move reveals cells of the one column it vacates, and a column never yields more
        // than its unknown cells: the `remaining` richest columns bound the gain.
        let mut counts: Vec<u64> = self.unknown_per_column(belief).collect();
        counts.sort_unstable_by(|a, b| b.cmp(a));
        counts.iter().take(remaining).sum()
    }

    fn openness(&self, belief: &GridBelief) -> u32 {
        self.visible_objects(belief).count_ones()
    }

    fn default_horizon_cap(&self, belief: &GridBelief) -> usize {
        belief.occupied.count_ones() as usize + 1
    }
}
