//! The observe–plan–act loop of Algorithm 1 against an environment that executes actions
//! and reports what the camera then sees (a simulator or a study harness).
//!
//! After every executed action the loop observes; when the observation differs from the
//! prediction (a hidden object appeared, an action failed) the rest of the plan is dropped
//! and the next iteration plans again from H0.

use std::time::{Duration, Instant};

use rand::Rng;

use super::horizon::{PlanDecision, Strategy, plan};
use super::model::ExplorationModel;
use super::search::SearchLimits;

/// Whatever chooses the next actions from a belief: one of the [`Strategy`]s of the search,
/// or a planner with memory of its own (the grid's belief planner keeps its solved beliefs
/// across the iterations of one exploration).
pub trait Policy<M: ExplorationModel> {
    /// One planning step from `belief`.
    fn decide<R: Rng>(
        &mut self,
        model: &M,
        belief: &M::Belief,
        limits: SearchLimits,
        rng: &mut R,
    ) -> PlanDecision<M::Action>;
}

impl<M: ExplorationModel> Policy<M> for Strategy {
    fn decide<R: Rng>(
        &mut self,
        model: &M,
        belief: &M::Belief,
        limits: SearchLimits,
        rng: &mut R,
    ) -> PlanDecision<M::Action> {
        plan(model, belief, *self, limits, rng)
    }
}

/// Something that executes actions and observes: it owns the true state of the world and
/// the belief built from what was seen.
pub trait Environment<M: ExplorationModel> {
    /// The belief after the latest observation.
    fn belief(&self) -> &M::Belief;

    /// Executes `action` in the true world, then observes. Returns `false` when the action
    /// could not be carried out (the belief is updated from the observation either way).
    fn execute(&mut self, action: &M::Action) -> bool;
}

/// Why an exploration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ExplorationEnd {
    /// Nothing is unknown any more.
    Explored,
    /// No valid action was left, or none that any sequence of any length could turn into
    /// information (proven by a search that exhausted every reachable belief).
    NoMovesLeft,
    /// Actions were possible but none revealed anything up to the horizon cap.
    NoInformativeSequence,
    /// The action budget ran out first (random planning, mostly).
    ActionCap,
    /// The oracle proved that no sequence of moves makes everything known.
    Unsolvable,
}

impl ExplorationEnd {
    /// The name used in reports.
    pub fn name(&self) -> &'static str {
        match self {
            ExplorationEnd::Explored => "explored",
            ExplorationEnd::NoMovesLeft => "no_moves_left",
            ExplorationEnd::NoInformativeSequence => "no_informative_sequence",
            ExplorationEnd::ActionCap => "action_cap",
            ExplorationEnd::Unsolvable => "unsolvable",
        }
    }
}

/// Settings of one exploration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExploreConfig {
    /// How each iteration plans.
    pub strategy: Strategy,
    /// Bounds on each search.
    pub limits: SearchLimits,
    /// Actions executed before giving up (default 200).
    pub max_actions: usize,
}

impl ExploreConfig {
    /// `strategy` with the default limits and an action cap of 200.
    pub fn new(strategy: Strategy) -> Self {
        Self {
            strategy,
            limits: SearchLimits::default(),
            max_actions: 200,
        }
    }
}

/// What one exploration did.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplorationReport {
    /// Actions executed (failed ones included).
    pub actions: usize,
    /// Actions that the environment could not carry out.
    pub failed_actions: usize,
    /// Units still unknown at the end.
    pub unknown: u64,
    /// Why it stopped.
    pub end: ExplorationEnd,
    /// The horizon of every plan executed, in order.
    pub horizons: Vec<usize>,
    /// Plans dropped early because an observation contradicted the prediction.
    pub replans: usize,
    /// Time spent planning over the whole exploration.
    pub plan_time: Duration,
}

/// Runs Algorithm 1 (or a baseline) in `env` until it stops.
pub fn explore<M, E>(model: &M, env: &mut E, config: &ExploreConfig, rng: &mut impl Rng) -> ExplorationReport
where
    M: ExplorationModel,
    E: Environment<M>,
{
    let mut strategy = config.strategy;
    explore_with(model, env, &mut strategy, config.limits, config.max_actions, rng)
}

/// Runs any [`Policy`] in `env` until it stops: the same loop as [`explore`].
pub fn explore_with<M, E, P, R>(
    model: &M,
    env: &mut E,
    policy: &mut P,
    limits: SearchLimits,
    max_actions: usize,
    rng: &mut R,
) -> ExplorationReport
where
    M: ExplorationModel,
    E: Environment<M>,
    P: Policy<M>,
    R: Rng,
{
    let mut report = ExplorationReport {
        actions: 0,
        failed_actions: 0,
        unknown: 0,
        end: ExplorationEnd::Explored,
        horizons: Vec::new(),
        replans: 0,
        plan_time: Duration::ZERO,
    };
    report.end = 'outer: loop {
        if model.unknown(env.belief()) == 0 {
            break ExplorationEnd::Explored;
        }
        if report.actions >= max_actions {
            break ExplorationEnd::ActionCap;
        }
        let started = Instant::now();
        let decision = policy.decide(model, env.belief(), limits, rng);
        report.plan_time += started.elapsed();
        let plan = match decision {
            PlanDecision::Explored => break ExplorationEnd::Explored,
            PlanDecision::NoMovesLeft | PlanDecision::NoUsefulMoves { .. } => {
                break ExplorationEnd::NoMovesLeft;
            }
            PlanDecision::NoInformativeSequence { .. } => {
                break ExplorationEnd::NoInformativeSequence;
            }
            PlanDecision::Plan(plan) => plan,
        };
        report.horizons.push(plan.horizon);
        for (step, action) in plan.actions.iter().enumerate() {
            if report.actions >= max_actions {
                break 'outer ExplorationEnd::ActionCap;
            }
            let predicted = model.predict(env.belief(), action);
            let done = env.execute(action);
            report.actions += 1;
            if !done {
                report.failed_actions += 1;
            }
            if !done || *env.belief() != predicted {
                if step + 1 < plan.actions.len() {
                    report.replans += 1;
                }
                break;
            }
        }
    };
    report.unknown = model.unknown(env.belief());
    report
}
