//! The grid study: explore many seeded (or given) placements with one planner and
//! summarise them per object count, as the paper's Section IV does.

use std::collections::BTreeMap;
use std::time::Duration;

use rand::seq::index::sample;
use rummage_schemas::study::{GridRunLine, GridSummaryLine, GridVersusOracle};

use super::stream;
use crate::planner::grid::{Board, GridBeliefPlanner, GridError, GridWorld, OracleOutcome, oracle_plan};
use crate::planner::{
    Environment, ExplorationEnd, ExplorationModel, ExplorationReport, ExploreConfig, Strategy, explore,
    explore_with,
};

/// States the oracle may visit per placement before it gives up (`action_cap`).
pub const ORACLE_MAX_STATES: usize = 20_000_000;

/// Which planner a study runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GridPlanner {
    /// The search with [`ExploreConfig::strategy`] (adaptive, fixed, greedy, random).
    Search,
    /// Exact expectimax over the placements the seen cells allow ([`GridBeliefPlanner`]).
    Belief,
    /// The omniscient lower bound ([`oracle_plan`]): knows the placement.
    Oracle,
}

/// Stream tags, so placements and planner choices never share random numbers.
const PLACEMENT_STREAM: u64 = 0x504C_4143;
const PLANNER_STREAM: u64 = 0x504C_414E;

/// Where the placements come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Placements {
    /// `per_count` uniformly random placements for each object count, drawn from the seed
    /// (the same placements whatever the planner, so planners compare on equal ground).
    Random {
        /// Object counts, in order.
        objects: Vec<usize>,
        /// Placements per count.
        per_count: usize,
    },
    /// Placements given cell by cell; grouped by their object count.
    Given(Vec<Vec<usize>>),
}

/// An object count and its placements (each a list of object cells).
pub type PlacementGroup = (usize, Vec<Vec<usize>>);

/// One study: a grid, a planner, placements, a seed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GridStudy {
    /// Rows and columns.
    pub board: Board,
    /// The planner.
    pub planner: GridPlanner,
    /// The search's strategy (for [`GridPlanner::Search`]), its limits, the action cap.
    pub explore: ExploreConfig,
    /// What to explore.
    pub placements: Placements,
    /// Seed of every random choice.
    pub seed: u64,
}

/// One placement explored.
#[derive(Debug, Clone, PartialEq)]
pub struct GridRun {
    /// Object cells (sorted).
    pub placement: Vec<usize>,
    /// What the exploration did.
    pub report: ExplorationReport,
}

/// Every placement of one object count.
#[derive(Debug, Clone, PartialEq)]
pub struct GridCount {
    /// Objects per placement.
    pub objects: usize,
    /// The explorations, in placement order.
    pub runs: Vec<GridRun>,
}

impl GridStudy {
    /// The placements to explore, grouped by object count, after checking each.
    pub fn placements(&self) -> Result<Vec<PlacementGroup>, GridError> {
        let cells = self.board.cells();
        let groups = match &self.placements {
            Placements::Random { objects, per_count } => objects
                .iter()
                .map(|&n| {
                    if n > cells {
                        return Err(GridError::TooManyObjects { objects: n, cells });
                    }
                    let mut rng = stream(self.seed, &[PLACEMENT_STREAM, n as u64]);
                    let placements = (0..*per_count)
                        .map(|_| {
                            let mut p = sample(&mut rng, cells, n).into_vec();
                            p.sort_unstable();
                            p
                        })
                        .collect();
                    Ok((n, placements))
                })
                .collect::<Result<Vec<_>, _>>()?,
            Placements::Given(list) => {
                let mut by_count: BTreeMap<usize, Vec<Vec<usize>>> = BTreeMap::new();
                for p in list {
                    self.board.placement_mask(p)?;
                    by_count.entry(p.len()).or_default().push(p.clone());
                }
                by_count.into_iter().collect()
            }
        };
        Ok(groups)
    }

    /// Number of explorations the study will run.
    pub fn total_runs(&self) -> Result<usize, GridError> {
        Ok(self.placements()?.iter().map(|(_, p)| p.len()).sum())
    }

    /// Runs the study; `progress` is told after every exploration.
    pub fn run(&self, mut progress: impl FnMut()) -> Result<Vec<GridCount>, GridError> {
        let mut results = Vec::new();
        for (objects, placements) in self.placements()? {
            let mut runs = Vec::with_capacity(placements.len());
            for (index, placement) in placements.into_iter().enumerate() {
                let mut world = GridWorld::new(self.board, &placement)?;
                let model = *world.model();
                let mut rng = stream(self.seed, &[PLANNER_STREAM, objects as u64, index as u64]);
                let report = match self.planner {
                    GridPlanner::Search => explore(&model, &mut world, &self.explore, &mut rng),
                    GridPlanner::Belief => {
                        let mut belief = GridBeliefPlanner::new(model, objects);
                        let (limits, cap) = (self.explore.limits, self.explore.max_actions);
                        explore_with(&model, &mut world, &mut belief, limits, cap, &mut rng)
                    }
                    GridPlanner::Oracle => oracle_report(&world),
                };
                runs.push(GridRun { placement, report });
                progress();
            }
            results.push(GridCount { objects, runs });
        }
        Ok(results)
    }
}

/// The oracle's exploration of `world`, as a report: its moves, or the best it can reach.
fn oracle_report(world: &GridWorld) -> ExplorationReport {
    let started = std::time::Instant::now();
    let outcome = oracle_plan(world, ORACLE_MAX_STATES);
    let (actions, unknown, end) = match outcome {
        OracleOutcome::Solved(moves) => (moves.len(), 0, ExplorationEnd::Explored),
        OracleOutcome::Unsolvable { best, unknown } => (best.len(), unknown, ExplorationEnd::Unsolvable),
        OracleOutcome::Budget { .. } => {
            let model = world.model();
            let unknown = ExplorationModel::unknown(model, Environment::belief(world));
            (0, unknown, ExplorationEnd::ActionCap)
        }
    };
    ExplorationReport {
        actions,
        failed_actions: 0,
        unknown,
        end,
        horizons: vec![actions],
        replans: 0,
        plan_time: started.elapsed(),
    }
}

impl GridStudy {
    /// The planner's name in reports.
    pub fn planner_name(&self) -> &'static str {
        match self.planner {
            GridPlanner::Search => self.explore.strategy.name(),
            GridPlanner::Belief => "belief",
            GridPlanner::Oracle => "oracle",
        }
    }

    /// The horizon a line reports: the strategy's, 0 for belief and oracle (no horizon).
    pub fn horizon(&self) -> usize {
        match self.planner {
            GridPlanner::Search => strategy_horizon(&self.explore.strategy),
            GridPlanner::Belief | GridPlanner::Oracle => 0,
        }
    }
}

/// The horizon a study line reports: H0, H, or 1 for greedy.
pub fn strategy_horizon(strategy: &Strategy) -> usize {
    match *strategy {
        Strategy::Adaptive { initial, .. } | Strategy::Belief { initial, .. } => initial,
        Strategy::Fixed { horizon } | Strategy::Random { horizon } => horizon,
    }
}

fn millis(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

impl GridRun {
    /// The run as a `--per-placement` JSON line.
    pub fn to_line(&self) -> GridRunLine {
        GridRunLine {
            placement: self.placement.clone(),
            actions: self.report.actions,
            unknown: self.report.unknown,
            complete: self.report.unknown == 0,
            end: self.report.end.name().to_string(),
            plan_ms: millis(self.report.plan_time),
            horizons: self.report.horizons.clone(),
        }
    }
}

impl GridCount {
    /// The summary line of this object count.
    pub fn to_line(&self, study: &GridStudy) -> GridSummaryLine {
        let n = self.runs.len().max(1) as f64;
        let mean = |f: &dyn Fn(&GridRun) -> f64| self.runs.iter().map(f).sum::<f64>() / n;
        let mut horizon_use = BTreeMap::new();
        for h in self.runs.iter().flat_map(|r| &r.report.horizons) {
            *horizon_use.entry(h.to_string()).or_insert(0) += 1;
        }
        let mut ends: BTreeMap<String, usize> = [
            ExplorationEnd::Explored,
            ExplorationEnd::NoMovesLeft,
            ExplorationEnd::NoInformativeSequence,
            ExplorationEnd::ActionCap,
        ]
        .iter()
        .map(|e| (e.name().to_string(), 0))
        .collect();
        for run in &self.runs {
            *ends.entry(run.report.end.name().to_string()).or_insert(0) += 1;
        }
        GridSummaryLine {
            rows: study.board.rows(),
            cols: study.board.cols(),
            objects: self.objects,
            planner: study.planner_name().to_string(),
            horizon: study.horizon(),
            placements: self.runs.len(),
            mean_actions: mean(&|r| r.report.actions as f64),
            mean_unknown: mean(&|r| r.report.unknown as f64),
            complete_fraction: mean(&|r| f64::from(u8::from(r.report.unknown == 0))),
            mean_plan_ms: mean(&|r| millis(r.report.plan_time)),
            horizon_use,
            ends,
            versus_oracle: None,
        }
    }
}

impl GridCount {
    /// These runs against the oracle's on the same placements (`oracle` ran the same
    /// placements in the same order).
    pub fn versus_oracle(&self, oracle: &GridCount) -> GridVersusOracle {
        let solved: Vec<(&GridRun, &GridRun)> = self
            .runs
            .iter()
            .zip(&oracle.runs)
            .filter(|(_, o)| o.report.end == ExplorationEnd::Explored)
            .collect();
        let ours: usize = solved.iter().map(|(r, _)| r.report.actions).sum();
        let best: usize = solved.iter().map(|(_, o)| o.report.actions).sum();
        GridVersusOracle {
            placements: solved.len(),
            explored: solved.iter().filter(|(r, _)| r.report.unknown == 0).count(),
            actions_ratio: if best == 0 { 1.0 } else { ours as f64 / best as f64 },
        }
    }
}
