//! The belief planner of worlds whose unknown units are a target's possible poses (the
//! shelf): fewest expected actions until the target is seen, by rollout.
//!
//! The target samples are the posterior of the target: each is equally likely, so the
//! share of them a move reveals is the probability that the target comes into view then.
//! A sequence that reveals shares `f_1 <= f_2 <= ...` of them costs, in expectation,
//! `1 + (1 - f_1) + (1 - f_2) + ...` actions until the target is seen (each action is paid
//! only while the target is still hidden). Algorithm 1 maximises what a horizon reveals
//! and then executes the whole sequence; this planner instead scores each candidate first
//! move by that expected cost with the greedy planner continuing after it (a rollout, so
//! it never does worse than its base policy on the prediction), executes that one move, and
//! looks again. Mass the rollout leaves hidden costs [`UNSEEN_COST`] actions more.
//!
//! When no single move reveals anything, the adaptive search grows the horizon as
//! Algorithm 1 does (to the request's cap), so chains of moves are still found.

use rand::Rng;

use super::horizon::{Plan, PlanDecision, Strategy, plan};
use super::model::{ExplorationModel, Gain};
use super::search::SearchLimits;

/// First moves scored by rollout (the others, ranked lower by gain, are not).
pub const ROLLOUT_CANDIDATES: usize = 12;

/// Greedy moves of each rollout.
pub const ROLLOUT_DEPTH: usize = 3;

/// Actions charged for each unit of target probability a rollout leaves hidden.
pub const UNSEEN_COST: f64 = (ROLLOUT_DEPTH + 1) as f64;

/// Moves a deep chain ([`ExplorationModel::chain`]) may hold.
pub const CHAIN_MOVES: usize = 8;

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
    for action in actions.iter() {
        let child = model.predict(belief, action);
        let mass = model.mass(belief, &child);
        if mass > 0.0 && best.as_ref().is_none_or(|b| mass > b.1) {
            best = Some((child, mass));
        }
    }
    best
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
    let mut actions = Vec::new();
    model.actions(root, &mut actions);
    if actions.is_empty() {
        return PlanDecision::NoMovesLeft;
    }
    let ranks = model.rank_actions(root, &actions);
    let mut first: Vec<(M::Action, M::Belief, Gain, u8)> = actions
        .into_iter()
        .zip(ranks.into_iter().chain(std::iter::repeat(0)))
        .map(|(a, rank)| {
            let child = model.predict(root, &a);
            let gain = model.gain(root, &child);
            (a, child, gain, rank)
        })
        .collect();
    if first.iter().all(|c| c.2 == 0) {
        return plan_chain(model, root, initial, cap, limits, rng);
    }
    first.sort_by_key(|c| (std::cmp::Reverse(c.2), std::cmp::Reverse(c.3)));
    first.truncate(ROLLOUT_CANDIDATES);
    // Shares of what any number of moves could reveal.
    let reachable = model.reachable_mass(root).max(1e-9);
    let mut scratch = Vec::new();
    let mut best: Option<(f64, usize)> = None;
    let mut expansions = 0u64;
    for (index, (_, child, _, _)) in first.iter().enumerate() {
        if limits.exhausted(expansions) && best.is_some() {
            break;
        }
        let mut found = model.mass(root, child) / reachable;
        let mut cost = 1.0;
        let mut at = child.clone();
        for _ in 0..ROLLOUT_DEPTH {
            if found >= 1.0 {
                break;
            }
            expansions += 1;
            let Some((next, more)) = greedy_step(model, &at, &mut scratch) else {
                break;
            };
            cost += 1.0 - found;
            found += more / reachable;
            at = next;
        }
        cost += (1.0 - found).max(0.0) * UNSEEN_COST;
        if best.is_none_or(|(c, _)| cost < c - 1e-12) {
            best = Some((cost, index));
        }
    }
    let Some((_, index)) = best else {
        return PlanDecision::NoMovesLeft;
    };
    let (action, _, gain, _) = first.swap_remove(index);
    PlanDecision::Plan(Plan {
        actions: vec![action],
        prefix_gains: vec![gain],
        horizon: 1,
        expansions,
        truncated: false,
    })
}
