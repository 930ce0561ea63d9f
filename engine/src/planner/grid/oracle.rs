//! The omniscient grid planner, a yardstick and not a product: it knows where every object
//! really is, and finds the fewest moves after which every cell is known.
//!
//! Breadth-first over true states (where the objects are, what the camera has seen), with
//! the moves of [`ExplorationModel::actions`] on the belief, so it chooses among exactly the
//! moves the other planners may make. It ignores the no-consecutive-moves rule of one plan
//! (the other planners may move an object again in their next plan), so its count is a
//! lower bound for every planner.

use std::collections::VecDeque;

use rustc_hash::FxHashMap;

use super::board::CellMask;
use super::model::{GridBelief, GridMove};
use super::world::GridWorld;
use crate::planner::explorer::Environment;
use crate::planner::model::ExplorationModel;

/// What the oracle found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OracleOutcome {
    /// The fewest moves that make every cell known, in order (empty when nothing is unknown).
    Solved(Vec<GridMove>),
    /// Every reachable state was visited and none has every cell known. `best` is the
    /// shortest sequence to a state with the fewest unknown cells, `unknown` that count.
    Unsolvable {
        /// Moves to the best state reachable.
        best: Vec<GridMove>,
        /// Cells still unknown there.
        unknown: u64,
    },
    /// `max_states` ran out before either was shown.
    Budget {
        /// States visited.
        states: usize,
    },
}

/// A true state: where the objects are, and what is known of every cell.
type Key = (CellMask, GridBelief);

/// Solves `world` (from its current state) visiting at most `max_states` states.
pub fn oracle_plan(world: &GridWorld, max_states: usize) -> OracleOutcome {
    let model = *world.model();
    let key = |w: &GridWorld| (w.truth(), *w.belief());
    let root = key(world);
    // Each state's parent and the move from it (the root has none).
    let mut parents: FxHashMap<Key, Option<(Key, GridMove)>> = FxHashMap::default();
    parents.insert(root, None);
    let mut queue = VecDeque::from([world.clone()]);
    let mut best = (model.unknown(world.belief()), root);
    let mut actions = Vec::new();
    while let Some(state) = queue.pop_front() {
        let here = key(&state);
        let unknown = model.unknown(state.belief());
        if unknown == 0 {
            return OracleOutcome::Solved(path(&parents, here));
        }
        if unknown < best.0 {
            best = (unknown, here);
        }
        actions.clear();
        model.actions(state.belief(), &mut actions);
        for action in &actions {
            let mut next = state.clone();
            if !next.execute(action) {
                continue;
            }
            let child = key(&next);
            if parents.contains_key(&child) {
                continue;
            }
            if parents.len() >= max_states {
                return OracleOutcome::Budget {
                    states: parents.len(),
                };
            }
            parents.insert(child, Some((here, *action)));
            queue.push_back(next);
        }
    }
    OracleOutcome::Unsolvable {
        best: path(&parents, best.1),
        unknown: best.0,
    }
}

fn path(parents: &FxHashMap<Key, Option<(Key, GridMove)>>, mut at: Key) -> Vec<GridMove> {
    let mut moves = Vec::new();
    while let Some(Some((parent, action))) = parents.get(&at) {
        moves.push(*action);
        at = *parent;
    }
    moves.reverse();
    moves
}
