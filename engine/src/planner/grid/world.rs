//! The true grid world: where the objects really are, and the camera that observes them.

use super::board::{Board, CellMask, GridError, bit, has};
use super::model::{GridBelief, GridModel, GridMove};
use crate::planner::explorer::Environment;

/// Objects' true cells, the belief built from observing them, and the executor of moves.
#[derive(Debug, Clone)]
pub struct GridWorld {
    model: GridModel,
    truth: CellMask,
    belief: GridBelief,
}

impl GridWorld {
    /// A world with objects at `cells` (0-based, row-major, row 0 nearest the camera),
    /// observed once.
    pub fn new(board: Board, cells: &[usize]) -> Result<Self, GridError> {
        let truth = board.placement_mask(cells)?;
        let mut world = Self {
            model: GridModel::new(board),
            truth,
            belief: GridBelief::default(),
        };
        world.observe();
        Ok(world)
    }

    /// The planner's model of this world.
    pub fn model(&self) -> &GridModel {
        &self.model
    }

    /// Where the objects really are.
    pub fn truth(&self) -> CellMask {
        self.truth
    }

    /// The camera's view: in each column, cells in front of the first object are seen free
    /// and the first object is seen; cells behind keep what was known of them.
    pub fn observe(&mut self) {
        let board = *self.model.board();
        for col in 0..board.cols() {
            for cell in board.column(col) {
                if has(self.truth, cell) {
                    self.belief.occupied |= bit(cell);
                    self.belief.free &= !bit(cell);
                    break;
                }
                self.belief.free |= bit(cell);
                self.belief.occupied &= !bit(cell);
            }
        }
    }

    /// Whether `action` can be carried out in the true world: the object is there and
    /// visible, the destination is free and visible (the moving object aside).
    fn feasible(&self, action: &GridMove) -> bool {
        let board = self.model.board();
        let (from, to) = (action.from as usize, action.to as usize);
        if from >= board.cells() || to >= board.cells() || from == to {
            return false;
        }
        let in_front_clear = |cell: usize, ignore: usize| {
            let col = board.col_of(cell);
            (0..board.row_of(cell))
                .map(|row| board.cell(row, col))
                .all(|c| c == ignore || !has(self.truth, c))
        };
        has(self.truth, from)
            && !has(self.truth, to)
            && in_front_clear(from, usize::MAX)
            && in_front_clear(to, from)
    }
}

impl Environment<GridModel> for GridWorld {
    fn belief(&self) -> &GridBelief {
        &self.belief
    }

    fn execute(&mut self, action: &GridMove) -> bool {
        let done = self.feasible(action);
        if done {
            self.truth = (self.truth & !bit(action.from as usize)) | bit(action.to as usize);
            self.belief = GridModel::moved(&self.belief, action);
        }
        self.observe();
        done
    }
}
