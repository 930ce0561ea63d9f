//! Whether any sequence of valid actions, of any length, can reveal anything: a
//! breadth-first closure over the beliefs reachable from the root, each belief's actions
//! tried in the model's rank order.
//!
//! The closure ignores the no-consecutive-moves rule, so it reaches a superset of what the
//! search reaches: when even the superset reveals nothing, no horizon can help, and the
//! planner says so instead of reporting that its horizon cap ran out.

use rustc_hash::FxHashSet;

use super::model::ExplorationModel;
use super::search::SearchLimits;

/// What the closure found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reach {
    /// Some belief `depth` actions away reveals something (a lower bound on the horizon the
    /// search needs).
    Informative {
        /// Actions to the nearest informative belief, ignoring the consecutive-moves rule.
        depth: usize,
    },
    /// Every reachable belief was visited and none reveals anything.
    Closed {
        /// Beliefs visited.
        beliefs: u64,
    },
    /// The budget ran out before either was shown.
    Unknown,
}

/// Explores the beliefs reachable from `root`, nearest first, within `limits` (at most
/// `max_expansions` beliefs, holding at most `max_table_bytes` of them, until the deadline).
pub fn informative_reachable<M: ExplorationModel>(
    model: &M,
    root: &M::Belief,
    limits: SearchLimits,
) -> Reach {
    let mut seen: FxHashSet<M::Belief> = FxHashSet::default();
    seen.insert(root.clone());
    let mut layer = vec![root.clone()];
    let mut actions = Vec::new();
    let mut depth = 0;
    let mut bytes = 0usize;
    while !layer.is_empty() {
        depth += 1;
        let mut next = Vec::new();
        for belief in &layer {
            if limits.deadline.is_some() && limits.exhausted(seen.len() as u64) {
                return Reach::Unknown;
            }
            actions.clear();
            model.actions(belief, &mut actions);
            // The model's ranking first: the nearest informative belief tends to be found
            // within the first parents of its layer rather than after the whole layer.
            let ranks = model.rank_actions(belief, &actions);
            let mut order: Vec<usize> = (0..actions.len()).collect();
            order.sort_by_key(|&i| std::cmp::Reverse(ranks.get(i).copied().unwrap_or(0)));
            for action in order.iter().map(|&i| &actions[i]) {
                let child = model.predict(belief, action);
                if model.gain(root, &child) > 0 {
                    return Reach::Informative { depth };
                }
                if seen.insert(child.clone()) {
                    // Each belief is held twice (the set and the next layer).
                    bytes += 2 * model.belief_bytes(&child);
                    if limits.exhausted(seen.len() as u64) || bytes > limits.max_table_bytes {
                        return Reach::Unknown;
                    }
                    next.push(child);
                }
            }
        }
        layer = next;
    }
    Reach::Closed {
        beliefs: seen.len() as u64,
    }
}
