//! The belief planner of worlds whose unknown units are a target's possible poses (the
//! shelf): fewest expected actions until the target is seen, by rollout.
//!
//! The target samples are the posterior of the target: each is equally likely, so the
//! share of them a move reveals is the probability that the target comes into view then.
//! A sequence that reveals shares `f_1 <= f_2 <= ...` of them costs, in expectation,
//! `1 + (1 - f_1) + (1 - f_2) + ...` actions until the target is seen (each action is paid
//! only while the target is still hidden). Algorithm 1 maximises what a horizon reveals
//! and then executes the whole sequence; this planner instead scores each candidate first
//! move by that expected cost over two levels: every candidate second move after it, each
//! followed by the greedy planner (a rollout, so it never does worse than its base policy
//! on the prediction). It executes that one move and looks again. Mass the rollout leaves
//! hidden costs [`UNSEEN_COST`] actions more.
//!
//! Candidates are the moves that reveal most and, besides them, the best few of every
//! object: a move that reveals nothing itself but clears the way (an object standing in
//! front of the one whose shadow is largest) must be weighed, or the planner keeps
//! choosing among small shadows it can open at once.
//!
//! When no single move reveals anything, the adaptive search grows the horizon as
//! Algorithm 1 does (to the request's cap), so chains of moves are still found.

use std::time::{Duration, Instant};

use rand::Rng;
use rustc_hash::FxHashMap;

use super::horizon::{Plan, PlanDecision, Strategy, plan};

use super::model::{ExplorationModel, Gain, ObjectKey};
use super::search::SearchLimits;

/// First moves scored by rollout (the others, ranked lower by gain, are not).
pub const ROLLOUT_CANDIDATES: usize = 12;

/// Besides those, the moves of each object scored by rollout (the ones that reveal most).
pub const ROLLOUT_PER_OBJECT: usize = 4;

/// The second moves weighed after each first move (besides [`ROLLOUT_PER_OBJECT`] of each
/// object).
pub const REFINED_CANDIDATES: usize = 8;

/// Greedy moves of each rollout.
pub const ROLLOUT_DEPTH: usize = 3;

/// Actions charged for each unit of target probability a rollout leaves hidden.
pub const UNSEEN_COST: f64 = (ROLLOUT_DEPTH + 1) as f64;

/// Moves a deep chain ([`ExplorationModel::chain`]) may hold.
pub const CHAIN_MOVES: usize = 8;

/// The longest a plan searches when the request sets a deadline, whatever that deadline
/// (it stops earlier when the request's comes first): past it, the best found so far.
/// Measured on the simulated shelf, a search that ran on found no more scenes, and the
/// robot waited for it.
pub const SEARCH_BUDGET: Duration = Duration::from_millis(1500);

/// Horizons searched exhaustively before the chain is tried.
const SHORT_HORIZON: usize = 3;

/// When no single move reveals anything: Algorithm 1's horizon growth up to
/// [`SHORT_HORIZON`], then the model's chain, then the search again up to `cap`.
fn plan_chain<M: ExplorationModel>(
    model: &M,
    root: &M::Belief,
    initial: usize,
    cap: Option<usize>,
    limits: SearchLimits,
    rng: &mut impl Rng,
) -> PlanDecision<M::Action> {
    let initial = initial.max(2);
    let cap = cap
        .unwrap_or_else(|| model.default_horizon_cap(root))
        .max(initial);
    let short = Strategy::Adaptive {
        initial,
        cap: Some(cap.min(SHORT_HORIZON).max(initial)),
    };
    let decision = plan(model, root, short, limits, rng);
    if !matches!(decision, PlanDecision::NoInformativeSequence { .. }) {
        return decision;
    }
    if let Some(actions) = model.chain(root, CHAIN_MOVES) {
        return PlanDecision::Plan(Plan::predicted(model, root, actions, 0));
    }
    if cap <= SHORT_HORIZON {
        return decision;
    }
    let deep = Strategy::Adaptive {
        initial: SHORT_HORIZON + 1,
        cap: Some(cap),
    };
    plan(model, root, deep, limits, rng)
}

/// The single move from `belief` that reveals the most mass (ties: the model's order),
/// with its belief and that mass; `None` when no move reveals anything.
fn greedy_step<M: ExplorationModel>(
    model: &M,
    belief: &M::Belief,
    actions: &mut Vec<M::Action>,
) -> Option<(M::Belief, f64)> {
    actions.clear();
    model.actions(belief, actions);
    let mut best: Option<(M::Belief, f64)> = None;
    for child in model.predict_each(belief, actions) {
        let mass = model.mass(belief, &child);
        if mass > 0.0 && best.as_ref().is_none_or(|b| mass > b.1) {
            best = Some((child, mass));
        }
    }
    best
}

/// A move worth a rollout: the move, the belief after it, its gain, its rank and its
/// hindrance.
struct Candidate<M: ExplorationModel> {
    action: M::Action,
    belief: M::Belief,
    gain: Gain,
    rank: u8,
    hindrance: u8,
}

/// The moves from `belief` worth a rollout: the [`ROLLOUT_CANDIDATES`] that reveal most,
/// and besides them the best [`ROLLOUT_PER_OBJECT`] of each object, so that a move that
/// reveals nothing itself but clears the way to what does (an object in front of another)
/// is weighed too. Of moves that reveal alike, those that leave their object in the way of
/// less come first ([`ExplorationModel::hindrances`]): an object moved to clear the way must
/// not be put down in front of the next one. Empty when no move is valid.
fn candidates<M: ExplorationModel>(model: &M, belief: &M::Belief, cap: usize) -> Vec<Candidate<M>> {
    let mut actions = Vec::new();
    model.actions(belief, &mut actions);
    let ranks = model.rank_actions(belief, &actions);
    let hindrances = model.hindrances(belief, &actions);
    let children = model.predict_each(belief, &actions);
    let mut all: Vec<Candidate<M>> = actions
        .into_iter()
        .zip(children)
        .zip(ranks.into_iter().chain(std::iter::repeat(0)))
        .zip(hindrances.into_iter().chain(std::iter::repeat(0)))
        .map(|(((action, child), rank), hindrance)| {
            let gain = model.gain(belief, &child);
            Candidate {
                action,
                belief: child,
                gain,
                rank,
                hindrance,
            }
        })
        .collect();
    all.sort_by_key(|c| (std::cmp::Reverse(c.gain), std::cmp::Reverse(c.rank), c.hindrance));
    let mut kept_of: FxHashMap<ObjectKey, usize> = FxHashMap::default();
    let mut place = 0usize;
    all.retain(|c| {
        let kept = kept_of.entry(model.object(&c.action)).or_default();
        let keep = place < cap || *kept < ROLLOUT_PER_OBJECT;
        place += 1;
        *kept += usize::from(keep);
        keep
    });
    all
}

/// The moves [`plan_by_rollout`] weighs first from `belief`, for tests.
#[cfg(test)]
pub(crate) fn first_candidates<M: ExplorationModel>(model: &M, belief: &M::Belief) -> Vec<M::Action> {
    candidates(model, belief, ROLLOUT_CANDIDATES)
        .into_iter()
        .map(|c| c.action)
        .collect()
}

/// Expected actions from `belief`, where the share `found` of the reachable mass has been
/// revealed, when the greedy planner takes up to `depth` more moves; mass it leaves hidden
/// costs [`UNSEEN_COST`] each. Counts its greedy steps into `expansions`.
fn rollout<M: ExplorationModel>(
    model: &M,
    belief: &M::Belief,
    mut found: f64,
    reachable: f64,
    depth: usize,
    expansions: &mut u64,
) -> f64 {
    let mut scratch = Vec::new();
    let mut cost = 0.0;
    let mut at = belief.clone();
    for _ in 0..depth {
        if found >= 1.0 {
            break;
        }
        *expansions += 1;
        let Some((next, more)) = greedy_step(model, &at, &mut scratch) else {
            break;
        };
        cost += 1.0 - found;
        found += more / reachable;
        at = next;
    }
    cost + (1.0 - found).max(0.0) * UNSEEN_COST
}

/// One planning step of the belief planner (see the module docs); `initial` and `cap` bound
/// the adaptive search used when no single move reveals anything.
pub fn plan_by_rollout<M: ExplorationModel>(
    model: &M,
    root: &M::Belief,
    initial: usize,
    cap: Option<usize>,
    limits: SearchLimits,
    rng: &mut impl Rng,
) -> PlanDecision<M::Action> {
    let unknown = model.unknown(root);
    if unknown == 0 {
        return PlanDecision::Explored;
    }
    let budget = Instant::now() + SEARCH_BUDGET;
    let limits = SearchLimits {
        deadline: limits.deadline.map(|d| d.min(budget)),
        ..limits
    };
    let mut first = candidates(model, root, ROLLOUT_CANDIDATES);
    if first.is_empty() {
        return PlanDecision::NoMovesLeft;
    }
    if first.iter().all(|c| c.gain == 0) {
        return plan_chain(model, root, initial, cap, limits, rng);
    }
    // Shares of what any number of moves could reveal.
    let reachable = model.reachable_mass(root).max(1e-9);
    let mut expansions = 0u64;
    // Each first move scored by a greedy rollout after it.
    // (expected actions, index into `first`, share the move itself reveals)
    let mut scored: Vec<(f64, usize, f64)> = Vec::with_capacity(first.len());
    for (index, c) in first.iter().enumerate() {
        if limits.exhausted(expansions) && !scored.is_empty() {
            break;
        }
        let found = model.mass(root, &c.belief) / reachable;
        let cost = 1.0 + rollout(model, &c.belief, found, reachable, ROLLOUT_DEPTH, &mut expansions);
        scored.push((cost, index, found));
    }
    // Then again, best first (the deadline may cut this short), each second move now
    // chosen among its own candidates rather than greedily.
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for entry in &mut scored {
        if limits.exhausted(expansions) {
            break;
        }
        let (c, found) = (&first[entry.1], entry.2);
        if found >= 1.0 {
            continue;
        }
        for second in candidates(model, &c.belief, REFINED_CANDIDATES) {
            let more = found + model.mass(&c.belief, &second.belief) / reachable;
            let cost = 1.0
                + (1.0 - found)
                + rollout(
                    model,
                    &second.belief,
                    more,
                    reachable,
                    ROLLOUT_DEPTH - 1,
                    &mut expansions,
                );
            if cost < entry.0 - 1e-12 {
                entry.0 = cost;
            }
        }
    }
    let Some(&(_, index, _)) = scored
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
    else {
        return PlanDecision::NoMovesLeft;
    };
    let chosen = first.swap_remove(index);
    PlanDecision::Plan(Plan {
        actions: vec![chosen.action],
        prefix_gains: vec![chosen.gain],
        horizon: 1,
        expansions,
        truncated: false,
    })
}
