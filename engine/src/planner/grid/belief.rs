//! The grid's belief planner: exact expectimax over every placement of the hidden objects
//! that agrees with what has been seen, minimising the expected actions to explore.
//!
//! The prior is the paper's grid: the object count is known and placements are uniform, so
//! the posterior of a belief (cells known free, cells known occupied) is uniform over the
//! ways to put the `hidden = objects - known occupied` objects into its unknown cells. A move
//! that vacates a column with unknown cells in sight has one outcome per cell where the
//! first hidden object may stand, plus "all free", each with a hypergeometric probability;
//! any other move is deterministic and keeps the set of known cells.
//!
//! Values are the expected cost to the end: one per action, plus [`UNKNOWN_CELL_COST`] per
//! cell left unknown when nothing reachable reveals more (so a planner that can explore
//! everything always does, and then in the fewest expected actions). The set of known cells
//! only grows, so the beliefs sharing one set form a deterministic graph whose exits (moves
//! that reveal) lead to larger sets: each such graph is solved once by a shortest path from
//! its exits, with the larger sets solved first by recursion. Solved beliefs are kept, so a
//! whole exploration costs about one solve.
//!
//! This keeps the adaptive idea: the plan is the shortest run of deterministic moves to the
//! best revealing move, so it looks further exactly when no single move reveals enough.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use rand::Rng;
use rustc_hash::FxHashMap;

use super::board::{bit, has};
use super::model::{GridBelief, GridModel, GridMove};
use crate::planner::explorer::Policy;
use crate::planner::horizon::{Plan, PlanDecision, Strategy};
use crate::planner::model::ExplorationModel;
use crate::planner::search::SearchLimits;

/// The cost of a cell left unknown at the end, in actions: more than any exploration takes,
/// so that making a cell known always beats saving actions.
pub const UNKNOWN_CELL_COST: f64 = 1000.0;

/// The default cap on the beliefs one planner keeps solved.
pub const DEFAULT_MAX_BELIEFS: usize = 4_000_000;

/// Costs closer than this are equal (they are sums of products of small rationals).
const EPSILON: f64 = 1e-9;

/// What the planner does from a solved belief.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Choice {
    /// Nothing reachable reveals anything.
    Stop,
    /// This move reveals cells (the end of a plan).
    Reveal(GridMove),
    /// This move reveals nothing; the plan goes on from the belief after it.
    Step(GridMove),
}

#[derive(Debug, Clone, Copy)]
struct Solved {
    cost: f64,
    choice: Choice,
}

/// The solve needed more beliefs than the planner may keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct OverBudget;

/// Why [`GridBeliefPlanner::plan`] has no moves to give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoBeliefPlan {
    /// Nothing is unknown.
    Explored,
    /// No move is valid.
    NoMovesLeft,
    /// Moves are valid, but nothing any sequence reaches reveals anything.
    NoUsefulMoves,
    /// The solve needed more beliefs than the cap.
    OverBudget,
}

/// The belief planner of one grid exploration: it knows the object count, and keeps every
/// belief it has solved.
#[derive(Debug, Clone)]
pub struct GridBeliefPlanner {
    model: GridModel,
    objects: usize,
    max_beliefs: usize,
    solved: FxHashMap<GridBelief, Solved>,
    /// ln C(n, k) for n, k <= 64.
    ln_choose: Vec<Vec<f64>>,
    /// Planning steps that ran out of `max_beliefs` and used the adaptive search instead.
    fallbacks: usize,
}

impl GridBeliefPlanner {
    /// A planner for `model` holding `objects` objects in all, keeping at most
    /// [`DEFAULT_MAX_BELIEFS`] solved beliefs.
    pub fn new(model: GridModel, objects: usize) -> Self {
        Self::with_max_beliefs(model, objects, DEFAULT_MAX_BELIEFS)
    }

    /// As [`GridBeliefPlanner::new`] with a cap of `max_beliefs`: past it a planning step
    /// uses Algorithm 1 (adaptive, H0 = 1) and counts a fallback.
    pub fn with_max_beliefs(model: GridModel, objects: usize, max_beliefs: usize) -> Self {
        let n = model.board().cells();
        let mut ln_choose = vec![vec![f64::NEG_INFINITY; n + 1]; n + 1];
        for (total, row) in ln_choose.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (k, entry) in row.iter_mut().enumerate().take(total + 1) {
                if k > 0 {
                    acc += ((total + 1 - k) as f64).ln() - (k as f64).ln();
                }
                *entry = acc;
            }
        }
        Self {
            model,
            objects,
            max_beliefs,
            solved: FxHashMap::default(),
            ln_choose,
            fallbacks: 0,
        }
    }

    /// Planning steps that fell back to the adaptive search.
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }

    /// Beliefs solved so far.
    pub fn beliefs(&self) -> usize {
        self.solved.len()
    }

    /// The expected cost from `belief` (actions, plus [`UNKNOWN_CELL_COST`] per cell left
    /// unknown), or `None` when that needs more than the belief cap.
    pub fn expected_cost(&mut self, belief: &GridBelief) -> Option<f64> {
        self.solve(*belief).ok()
    }

    /// The plan from `belief`: deterministic moves to the best revealing move, and it.
    pub fn plan(&mut self, belief: &GridBelief) -> Result<Vec<GridMove>, NoBeliefPlan> {
        if self.model.unknown(belief) == 0 {
            return Err(NoBeliefPlan::Explored);
        }
        if self.solve(*belief).is_err() {
            return Err(NoBeliefPlan::OverBudget);
        }
        let mut actions = Vec::new();
        let mut at = *belief;
        // Costs fall by one per step, so the walk ends; the bound is a guard only.
        for _ in 0..=self.model.board().cells() * self.model.board().cells() {
            match self.solved.get(&at).map(|s| s.choice) {
                Some(Choice::Reveal(action)) => {
                    actions.push(action);
                    return Ok(actions);
                }
                Some(Choice::Step(action)) => {
                    actions.push(action);
                    at = GridModel::moved(&at, &action);
                }
                Some(Choice::Stop) | None => break,
            }
        }
        if actions.is_empty() {
            let mut any = Vec::new();
            self.model.actions(belief, &mut any);
            return Err(if any.is_empty() {
                NoBeliefPlan::NoMovesLeft
            } else {
                NoBeliefPlan::NoUsefulMoves
            });
        }
        Ok(actions)
    }

    /// The probability that the first hidden object in sight stands at the `j`-th (1-based)
    /// cell in sight, with `hidden` objects among `unknown` cells: the `j - 1` before it
    /// are free, and the other `hidden - 1` lie among the `unknown - j` cells not named.
    fn first_hidden_at(&self, unknown: usize, hidden: usize, j: usize) -> f64 {
        if hidden == 0 || j > unknown || hidden - 1 > unknown - j {
            return 0.0;
        }
        (self.ln_choose[unknown - j][hidden - 1] - self.ln_choose[unknown][hidden]).exp()
    }

    /// The probability that `k` cells in sight are all free.
    fn all_free(&self, unknown: usize, hidden: usize, k: usize) -> f64 {
        if hidden + k > unknown {
            return 0.0;
        }
        (self.ln_choose[unknown - k][hidden] - self.ln_choose[unknown][hidden]).exp()
    }

    fn solve(&mut self, root: GridBelief) -> Result<f64, OverBudget> {
        if let Some(s) = self.solved.get(&root) {
            return Ok(s.cost);
        }
        let board = *self.model.board();
        // The beliefs reachable from `root` by moves that reveal nothing.
        let mut layer = vec![root];
        let mut index: FxHashMap<GridBelief, usize> = FxHashMap::default();
        index.insert(root, 0);
        let mut edges: Vec<Vec<(usize, GridMove)>> = Vec::new();
        let mut exits: Vec<Solved> = Vec::new();
        let mut actions = Vec::new();
        let mut i = 0;
        while i < layer.len() {
            let belief = layer[i];
            let unknown_cells = belief.unknown(&board);
            let unknown = unknown_cells.count_ones() as usize;
            let hidden = self.objects.saturating_sub(belief.occupied.count_ones() as usize);
            let mut exit = Solved {
                cost: unknown as f64 * UNKNOWN_CELL_COST,
                choice: Choice::Stop,
            };
            let mut out = Vec::new();
            actions.clear();
            self.model.actions(&belief, &mut actions);
            for action in actions.clone() {
                let moved = GridModel::moved(&belief, &action);
                let col = board.col_of(action.from as usize);
                let sight: Vec<usize> = board
                    .column(col)
                    .take_while(|&c| !has(moved.occupied, c))
                    .filter(|&c| has(unknown_cells, c))
                    .collect();
                if sight.is_empty() {
                    if let Some(s) = self.solved.get(&moved) {
                        let cost = 1.0 + s.cost;
                        if cost < exit.cost - EPSILON {
                            exit = Solved {
                                cost,
                                choice: Choice::Step(action),
                            };
                        }
                        continue;
                    }
                    let next = *index.entry(moved).or_insert_with(|| {
                        layer.push(moved);
                        layer.len() - 1
                    });
                    out.push((next, action));
                    continue;
                }
                let mut cost = 1.0;
                let mut free = moved.free;
                for (j, &cell) in sight.iter().enumerate() {
                    let p = self.first_hidden_at(unknown, hidden, j + 1);
                    if p > 0.0 {
                        let child = GridBelief {
                            free,
                            occupied: moved.occupied | bit(cell),
                        };
                        cost += p * self.solve(child)?;
                    }
                    free |= bit(cell);
                }
                let p_none = self.all_free(unknown, hidden, sight.len());
                if p_none > 0.0 {
                    let child = GridBelief {
                        free,
                        occupied: moved.occupied,
                    };
                    cost += p_none * self.solve(child)?;
                }
                if cost < exit.cost - EPSILON {
                    exit = Solved {
                        cost,
                        choice: Choice::Reveal(action),
                    };
                }
            }
            edges.push(out);
            exits.push(exit);
            if self.solved.len() + layer.len() > self.max_beliefs {
                return Err(OverBudget);
            }
            i += 1;
        }
        // Shortest paths to the exits over the deterministic moves (unit costs).
        let mut into: Vec<Vec<(usize, GridMove)>> = vec![Vec::new(); layer.len()];
        for (from, out) in edges.iter().enumerate() {
            for &(to, action) in out {
                into[to].push((from, action));
            }
        }
        let mut best = exits;
        let mut heap: BinaryHeap<Reverse<(Cost, usize)>> = best
            .iter()
            .enumerate()
            .map(|(i, s)| Reverse((Cost(s.cost), i)))
            .collect();
        while let Some(Reverse((Cost(cost), at))) = heap.pop() {
            if cost > best[at].cost + EPSILON {
                continue;
            }
            for &(from, action) in &into[at] {
                let via = cost + 1.0;
                if via < best[from].cost - EPSILON {
                    best[from] = Solved {
                        cost: via,
                        choice: Choice::Step(action),
                    };
                    heap.push(Reverse((Cost(via), from)));
                }
            }
        }
        for (belief, solved) in layer.into_iter().zip(best) {
            self.solved.insert(belief, solved);
        }
        Ok(self.solved[&root].cost)
    }
}

/// A cost ordered totally, for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost(f64);

impl Eq for Cost {}

impl PartialOrd for Cost {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Cost {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl Policy<GridModel> for GridBeliefPlanner {
    fn decide<R: Rng>(
        &mut self,
        model: &GridModel,
        belief: &GridBelief,
        limits: SearchLimits,
        rng: &mut R,
    ) -> PlanDecision<GridMove> {
        match self.plan(belief) {
            Ok(actions) => {
                let expansions = self.solved.len() as u64;
                PlanDecision::Plan(Plan::predicted(model, belief, actions, expansions))
            }
            Err(NoBeliefPlan::OverBudget) => {
                // Over the belief cap: this step is Algorithm 1's.
                self.fallbacks += 1;
                let mut adaptive = Strategy::Adaptive {
                    initial: 1,
                    cap: None,
                };
                adaptive.decide(model, belief, limits, rng)
            }
            Err(NoBeliefPlan::Explored) => PlanDecision::Explored,
            Err(NoBeliefPlan::NoMovesLeft) => PlanDecision::NoMovesLeft,
            Err(NoBeliefPlan::NoUsefulMoves) => PlanDecision::NoUsefulMoves {
                expansions: self.solved.len() as u64,
            },
        }
    }
}
