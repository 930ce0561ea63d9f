//! Best action sequence within a horizon: depth-first branch and bound with a
//! transposition table, so that no belief is expanded twice within one plan.
//!
//! Sequences of length 1..=H are compared by one documented, deterministic order
//! ([`Candidate::better_than`]):
//! 1. higher gain;
//! 2. fewer actions (an action saved is worth more than anything else here);
//! 3. higher [`ExplorationModel::openness`] of the final belief (placements that keep other
//!    objects visible, as the paper prefers);
//! 4. the sequence found first in the search's fixed order: at each step the children are
//!    tried by decreasing gain, then by decreasing [`ExplorationModel::rank_actions`], then
//!    in the order of [`ExplorationModel::actions`].

use std::cmp::Ordering;

use std::time::Instant;

use rustc_hash::FxHashMap;

use super::model::{ExplorationModel, Gain, ObjectKey};

/// Bounds on one search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SearchLimits {
    /// Beliefs the search may expand before it stops and returns the best sequence found.
    pub max_expansions: u64,
    /// When the search must stop and return the best sequence found (a plan request's
    /// deadline); `None`: no time limit.
    pub deadline: Option<Instant>,
    /// Bytes of beliefs the transposition table may hold ([`ExplorationModel::belief_bytes`]);
    /// once full, the search goes on without remembering more, so a long deadline costs
    /// time but never unbounded memory (the best sequence stays the best: a belief not
    /// remembered is expanded again).
    pub max_table_bytes: usize,
}

/// The default [`SearchLimits::max_table_bytes`]: 256 MiB.
pub const DEFAULT_TABLE_BYTES: usize = 256 << 20;

impl Default for SearchLimits {
    fn default() -> Self {
        Self {
            max_expansions: 5_000_000,
            deadline: None,
            max_table_bytes: DEFAULT_TABLE_BYTES,
        }
    }
}

impl SearchLimits {
    /// Whether the search must stop after `expansions` (an expansion costs far more than
    /// reading the clock).
    pub fn exhausted(&self, expansions: u64) -> bool {
        expansions >= self.max_expansions || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// The best sequence one search found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BestSequence<A> {
    /// The actions, in execution order (never empty).
    pub actions: Vec<A>,
    /// Gain of the whole sequence against the root belief.
    pub gain: Gain,
    /// Gain of each prefix: `prefix_gains[i]` is the gain after `actions[..=i]`.
    pub prefix_gains: Vec<Gain>,
}

/// What one search over a fixed horizon saw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SearchOutcome<A> {
    /// The best sequence, or `None` when no action is valid in the root belief.
    pub best: Option<BestSequence<A>>,
    /// Beliefs expanded (children generated).
    pub expansions: u64,
    /// Beliefs reached again by a path no shorter, and so skipped (or, when the earlier
    /// visit had left some moves out, expanded with those moves only).
    pub transpositions: u64,
    /// Subtrees cut because their gain bound could not beat the best found.
    pub pruned: u64,
    /// Whether [`SearchLimits::max_expansions`] stopped the search early.
    pub truncated: bool,
}

#[derive(Debug, Clone)]
struct Candidate {
    gain: Gain,
    len: usize,
    openness: u32,
}

impl Candidate {
    /// The search's total order on sequences (see the module docs).
    fn better_than(&self, other: &Candidate) -> bool {
        self.gain
            .cmp(&other.gain)
            .then(other.len.cmp(&self.len))
            .then(self.openness.cmp(&other.openness))
            == Ordering::Greater
    }
}

struct Frame<A> {
    action: A,
    gain: Gain,
}

struct Search<'m, M: ExplorationModel> {
    model: &'m M,
    root: &'m M::Belief,
    horizon: usize,
    limits: SearchLimits,
    /// Shortest path length each belief was reached at, and the object whose moves that
    /// visit did not try (`None` once every move has been tried).
    seen: FxHashMap<M::Belief, (usize, Option<ObjectKey>)>,
    /// Bytes of the beliefs in `seen`.
    seen_bytes: usize,
    path: Vec<Frame<M::Action>>,
    best: Option<(Candidate, Vec<M::Action>, Vec<Gain>)>,
    expansions: u64,
    transpositions: u64,
    pruned: u64,
    truncated: bool,
}

/// Finds the best sequence of 1..=`horizon` actions from `root` (see the module docs for
/// the order), never moving the same object twice in a row.
pub fn best_sequence<M: ExplorationModel>(
    model: &M,
    root: &M::Belief,
    horizon: usize,
    limits: SearchLimits,
) -> SearchOutcome<M::Action> {
    let mut search = Search {
        model,
        root,
        horizon: horizon.max(1),
        limits,
        seen: FxHashMap::default(),
        seen_bytes: 0,
        path: Vec::with_capacity(horizon),
        best: None,
        expansions: 0,
        transpositions: 0,
        pruned: 0,
        truncated: false,
    };
    search.expand(root, None, None);
    SearchOutcome {
        best: search.best.map(|(_, actions, prefix_gains)| BestSequence {
            gain: prefix_gains.last().copied().unwrap_or(0),
            actions,
            prefix_gains,
        }),
        expansions: search.expansions,
        transpositions: search.transpositions,
        pruned: search.pruned,
        truncated: search.truncated,
    }
}

impl<M: ExplorationModel> Search<'_, M> {
    /// Tries the children of `belief`, except moves of `last`; with `only`, just the moves
    /// of that object.
    fn expand(&mut self, belief: &M::Belief, last: Option<ObjectKey>, only: Option<ObjectKey>) {
        if self.limits.exhausted(self.expansions) {
            self.truncated = true;
            return;
        }
        self.expansions += 1;
        let depth = self.path.len();
        let remaining = self.horizon - depth;

        let mut actions = Vec::new();
        self.model.actions(belief, &mut actions);
        actions.retain(|a| {
            let object = Some(self.model.object(a));
            object != last && (only.is_none() || object == only)
        });
        let ranks = self.model.rank_actions(belief, &actions);
        // Children, with their gains, explored best-first so the bound bites early.
        let mut children: Vec<(M::Action, M::Belief, Gain, u8)> = actions
            .into_iter()
            .zip(ranks.into_iter().chain(std::iter::repeat(0)))
            .map(|(a, rank)| {
                let child = self.model.predict(belief, &a);
                let gain = self.model.gain(self.root, &child);
                (a, child, gain, rank)
            })
            .collect();
        // A stable sort keeps the order of `actions()` among equal gains and ranks.
        children.sort_by_key(|c| (std::cmp::Reverse(c.2), std::cmp::Reverse(c.3)));

        for (action, child, gain, _) in children {
            if self.truncated {
                return;
            }
            let object = self.model.object_after(&action);
            let len = depth + 1;
            // A belief reached again by a path no shorter needs only the moves the earlier
            // visit left out (those of the object it had just moved), if any.
            let only = match self.seen.get(&child) {
                Some(&(seen_len, excluded)) if seen_len <= len => match excluded {
                    Some(e) if e != object => {
                        if seen_len == len {
                            self.seen.insert(child.clone(), (len, None));
                        }
                        Some(e)
                    }
                    _ => {
                        self.transpositions += 1;
                        continue;
                    }
                },
                Some(_) => {
                    self.seen.insert(child.clone(), (len, Some(object)));
                    None
                }
                None => {
                    let bytes = self.model.belief_bytes(&child);
                    if self.seen_bytes + bytes <= self.limits.max_table_bytes {
                        self.seen_bytes += bytes;
                        self.seen.insert(child.clone(), (len, Some(object)));
                    }
                    None
                }
            };
            if let Some(only) = only {
                self.transpositions += 1;
                // The bound as below, with the child on the path.
                self.path.push(Frame { action, gain });
                if remaining > 1 {
                    if self.can_improve(&child, gain, remaining - 1) {
                        self.expand(&child, Some(object), Some(only));
                    } else {
                        self.pruned += 1;
                    }
                }
                self.path.pop();
                continue;
            }
            self.path.push(Frame { action, gain });
            self.consider(&child, gain);
            if remaining > 1 {
                if self.can_improve(&child, gain, remaining - 1) {
                    self.expand(&child, Some(object), None);
                } else {
                    self.pruned += 1;
                }
            }
            self.path.pop();
        }
    }

    /// Whether some extension of the current path could beat the best sequence so far.
    fn can_improve(&self, belief: &M::Belief, gain: Gain, remaining: usize) -> bool {
        let Some((best, _, _)) = &self.best else {
            return true;
        };
        let bound = gain.saturating_add(self.model.gain_bound(belief, remaining));
        // Every extension is longer than the current path, so on equal gain it loses
        // to a best sequence that is no longer than the path.
        bound > best.gain || (bound == best.gain && best.len > self.path.len() + 1)
    }

    fn consider(&mut self, belief: &M::Belief, gain: Gain) {
        let candidate = Candidate {
            gain,
            len: self.path.len(),
            openness: self.model.openness(belief),
        };
        let wins = match &self.best {
            None => true,
            Some((best, _, _)) => candidate.better_than(best),
        };
        if wins {
            let actions = self.path.iter().map(|f| f.action.clone()).collect();
            let gains = self.path.iter().map(|f| f.gain).collect();
            self.best = Some((candidate, actions, gains));
        }
    }
}
