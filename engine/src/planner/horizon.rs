//! Algorithm 1's planning step (adaptive horizon) and the baselines it is compared with.
//!
//! Adaptive: plan the best sequence within H0; while its gain is zero, H += 1 and plan
//! again, up to a cap (default [`ExplorationModel::default_horizon_cap`]); past the cap
//! the answer is [`PlanDecision::NoInformativeSequence`]. Fixed never grows H; greedy is
//! fixed with H = 1; random draws a uniformly random valid sequence of length H.

use rand::Rng;

use super::model::{ExplorationModel, Gain};
use super::reach::{Reach, informative_reachable};
use super::rollout::plan_by_rollout;
use super::search::{SearchLimits, best_sequence};

/// How a planning step chooses its actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Algorithm 1: start at `initial`, grow the horizon while the best gain is zero.
    Adaptive {
        /// H0.
        initial: usize,
        /// Largest horizon tried; `None` uses the model's default (known objects + 1).
        cap: Option<usize>,
    },
    /// The best sequence within one horizon, never grown; stops at zero gain.
    Fixed {
        /// H.
        horizon: usize,
    },
    /// The belief planner over a target's possible poses ([`super::rollout`]): the one move
    /// with the fewest expected actions until the target is seen, by rollout; when no move
    /// reveals anything, Algorithm 1's horizon growth from `max(initial, 2)` to `cap`.
    Belief {
        /// H0 of the fallback search.
        initial: usize,
        /// Largest horizon of the fallback search; `None` uses the model's default.
        cap: Option<usize>,
    },
    /// A uniformly random valid sequence of `horizon` actions, whatever it reveals.
    Random {
        /// Length of each random sequence.
        horizon: usize,
    },
}

impl Strategy {
    /// Fixed with H = 1.
    pub const GREEDY: Strategy = Strategy::Fixed { horizon: 1 };

    /// Short name used in reports: `adaptive`, `belief`, `fixed`, `greedy` or `random`.
    pub fn name(&self) -> &'static str {
        match self {
            Strategy::Adaptive { .. } => "adaptive",
            Strategy::Belief { .. } => "belief",
            Strategy::Fixed { horizon: 1 } => "greedy",
            Strategy::Fixed { .. } => "fixed",
            Strategy::Random { .. } => "random",
        }
    }
}

/// A sequence chosen by one planning step.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan<A> {
    /// Actions in execution order (never empty).
    pub actions: Vec<A>,
    /// Predicted gain after each prefix of `actions` (for random plans: what the
    /// prediction says they reveal).
    pub prefix_gains: Vec<Gain>,
    /// The horizon at which this plan was found.
    pub horizon: usize,
    /// Beliefs expanded over every horizon tried.
    pub expansions: u64,
    /// Whether any search hit its expansion limit.
    pub truncated: bool,
}

impl<A: Clone> Plan<A> {
    /// A plan of `actions` from `root`, its prefix gains predicted by `model` (for planners
    /// that choose a sequence without scoring its prefixes on the way).
    pub fn predicted<M: ExplorationModel<Action = A>>(
        model: &M,
        root: &M::Belief,
        actions: Vec<A>,
        expansions: u64,
    ) -> Self {
        let mut at = root.clone();
        let prefix_gains = actions
            .iter()
            .map(|a| {
                at = model.predict(&at, a);
                model.gain(root, &at)
            })
            .collect();
        Self {
            horizon: actions.len(),
            actions,
            prefix_gains,
            expansions,
            truncated: false,
        }
    }
}

impl<A> Plan<A> {
    /// Predicted gain of the whole plan.
    pub fn gain(&self) -> Gain {
        self.prefix_gains.last().copied().unwrap_or(0)
    }
}

/// The outcome of one planning step.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlanDecision<A> {
    /// Nothing is unknown any more.
    Explored,
    /// No action is valid.
    NoMovesLeft,
    /// Actions are valid, but every belief they can reach was visited and none reveals
    /// anything: no horizon would help (the clutter leaves no useful move).
    NoUsefulMoves {
        /// Beliefs expanded over every horizon tried.
        expansions: u64,
    },
    /// Actions exist, but no sequence up to `max_horizon` reveals anything.
    NoInformativeSequence {
        /// The largest horizon searched.
        max_horizon: usize,
        /// Beliefs expanded over every horizon tried.
        expansions: u64,
    },
    /// Execute these actions.
    Plan(Plan<A>),
}

/// Runs one planning step of `strategy` from `belief`. `rng` is used by `Random` only.
pub fn plan<M: ExplorationModel>(
    model: &M,
    belief: &M::Belief,
    strategy: Strategy,
    limits: SearchLimits,
    rng: &mut impl Rng,
) -> PlanDecision<M::Action> {
    if model.unknown(belief) == 0 {
        return PlanDecision::Explored;
    }
    match strategy {
        Strategy::Adaptive { initial, cap } => {
            let initial = initial.max(1);
            let cap = cap
                .unwrap_or_else(|| model.default_horizon_cap(belief))
                .max(initial);
            search_horizons(model, belief, initial, cap, limits)
        }
        Strategy::Fixed { horizon } => {
            let horizon = horizon.max(1);
            search_horizons(model, belief, horizon, horizon, limits)
        }
        Strategy::Random { horizon } => random_sequence(model, belief, horizon.max(1), rng),
        Strategy::Belief { initial, cap } => plan_by_rollout(model, belief, initial, cap, limits, rng),
    }
}

fn search_horizons<M: ExplorationModel>(
    model: &M,
    belief: &M::Belief,
    initial: usize,
    cap: usize,
    limits: SearchLimits,
) -> PlanDecision<M::Action> {
    let mut expansions = 0;
    let mut truncated = false;
    for horizon in initial..=cap {
        let outcome = best_sequence(model, belief, horizon, limits);
        expansions += outcome.expansions;
        truncated |= outcome.truncated;
        let Some(best) = outcome.best else {
            if outcome.truncated {
                // Stopped (deadline or budget) before any sequence was scored.
                return PlanDecision::NoInformativeSequence {
                    max_horizon: horizon,
                    expansions,
                };
            }
            return PlanDecision::NoMovesLeft;
        };
        if best.gain > 0 {
            return PlanDecision::Plan(Plan {
                actions: best.actions,
                prefix_gains: best.prefix_gains,
                horizon,
                expansions,
                truncated,
            });
        }
        if horizon == initial
            && let Reach::Closed { .. } = informative_reachable(model, belief, limits)
        {
            // Nothing reachable reveals anything: growing the horizon cannot help.
            return PlanDecision::NoUsefulMoves { expansions };
        }
    }
    PlanDecision::NoInformativeSequence {
        max_horizon: cap,
        expansions,
    }
}

fn random_sequence<M: ExplorationModel>(
    model: &M,
    belief: &M::Belief,
    horizon: usize,
    rng: &mut impl Rng,
) -> PlanDecision<M::Action> {
    let mut current = belief.clone();
    let mut actions = Vec::with_capacity(horizon);
    let mut prefix_gains = Vec::with_capacity(horizon);
    let mut valid = Vec::new();
    for _ in 0..horizon {
        valid.clear();
        model.actions(&current, &mut valid);
        let last = actions.last().map(|a| model.object_after(a));
        valid.retain(|a| Some(model.object(a)) != last);
        if valid.is_empty() {
            break;
        }
        let action = valid.swap_remove(rng.random_range(0..valid.len()));
        current = model.predict(&current, &action);
        prefix_gains.push(model.gain(belief, &current));
        actions.push(action);
    }
    if actions.is_empty() {
        return PlanDecision::NoMovesLeft;
    }
    PlanDecision::Plan(Plan {
        actions,
        prefix_gains,
        horizon,
        expansions: 0,
        truncated: false,
    })
}
