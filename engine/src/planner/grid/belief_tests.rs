//! The oracle checked against brute force, and the belief planner's expectations checked
//! against what it does on every placement the prior allows.

use rand::seq::index::sample;
use rustc_hash::FxHashMap;

use super::*;
use crate::planner::{
    Environment, ExplorationEnd, ExplorationModel, ExploreConfig, PlanDecision, SearchLimits, Strategy,
    explore, explore_with, plan,
};
use crate::seed::stream;

fn board(rows: usize, cols: usize) -> Board {
    Board::new(rows, cols).unwrap()
}

/// Every placement of `n` objects on `b`, as cell lists.
fn placements(b: Board, n: usize) -> Vec<Vec<usize>> {
    (0u64..1 << b.cells())
        .filter(|m| m.count_ones() as usize == n)
        .map(|m| cells_of(m).collect())
        .collect()
}

/// The fewest moves that make every cell known, by trying every sequence of each length
/// in turn (no memory, no pruning): `None` when none of length `max_depth` or less does.
fn brute_force(world: &GridWorld, max_depth: usize) -> Option<usize> {
    fn done_within(world: &GridWorld, depth: usize) -> bool {
        let model = *world.model();
        if model.unknown(world.belief()) == 0 {
            return true;
        }
        if depth == 0 {
            return false;
        }
        let mut actions = Vec::new();
        model.actions(world.belief(), &mut actions);
        actions.into_iter().any(|a| {
            let mut next = world.clone();
            next.execute(&a) && done_within(&next, depth - 1)
        })
    }
    (0..=max_depth).find(|&d| done_within(world, d))
}

#[test]
fn the_oracle_matches_brute_force_on_small_grids() {
    let mut checked = 0;
    for (rows, cols, n) in [(2, 2, 1), (2, 3, 2), (3, 2, 2), (2, 3, 3), (3, 3, 3), (3, 3, 4)] {
        let b = board(rows, cols);
        let mut rng = stream(7, &[rows as u64, cols as u64, n as u64]);
        for _ in 0..12 {
            let cells = sample(&mut rng, b.cells(), n).into_vec();
            let world = GridWorld::new(b, &cells).unwrap();
            let outcome = oracle_plan(&world, 1_000_000);
            let brute = brute_force(&world, 6);
            match &outcome {
                OracleOutcome::Solved(moves) => {
                    assert_eq!(Some(moves.len()), brute, "{rows}x{cols} {cells:?}");
                    // The moves do what they claim.
                    let mut replay = world.clone();
                    for m in moves {
                        assert!(replay.execute(m));
                    }
                    assert_eq!(replay.model().unknown(replay.belief()), 0);
                }
                OracleOutcome::Unsolvable { .. } => {
                    assert_eq!(brute, None, "{rows}x{cols} {cells:?}: brute force solved it")
                }
                OracleOutcome::Budget { .. } => panic!("budget on a small grid"),
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 72);
}

#[test]
fn a_board_with_no_way_to_see_everything_is_unsolvable() {
    // 3x1: one column, an object in front; nowhere to put it where the camera sees.
    let world = GridWorld::new(board(3, 1), &[0]).unwrap();
    assert!(matches!(
        oracle_plan(&world, 1000),
        OracleOutcome::Unsolvable { unknown: 2, .. }
    ));
}

/// Explores `world` with `planner` (default limits, 200 actions at most).
fn explore_belief(
    world: &mut GridWorld,
    planner: &mut GridBeliefPlanner,
) -> crate::planner::ExplorationReport {
    let model = *world.model();
    explore_with(
        &model,
        world,
        planner,
        SearchLimits::default(),
        200,
        &mut stream(0, &[]),
    )
}

/// Runs the belief planner on `cells` and returns (actions, cells left unknown).
fn run_belief(b: Board, cells: &[usize]) -> (usize, u64, GridBeliefPlanner) {
    let mut world = GridWorld::new(b, cells).unwrap();
    let mut planner = GridBeliefPlanner::new(*world.model(), cells.len());
    let report = explore_belief(&mut world, &mut planner);
    assert_eq!(planner.fallbacks(), 0);
    (report.actions, report.unknown, planner)
}

#[test]
fn the_belief_planners_expectation_is_what_it_does_on_average_over_the_prior() {
    // The prior is uniform over placements, and the policy deterministic: so the expected
    // cost of an initial belief must be the mean cost over every placement that looks
    // like it. This checks the outcome probabilities and the solve together.
    for (rows, cols, n) in [(2, 3, 2), (3, 3, 3), (3, 3, 5), (3, 4, 4)] {
        let b = board(rows, cols);
        let mut groups: FxHashMap<GridBelief, Vec<f64>> = FxHashMap::default();
        for cells in placements(b, n) {
            let (actions, unknown, _) = run_belief(b, &cells);
            let first = *GridWorld::new(b, &cells).unwrap().belief();
            groups
                .entry(first)
                .or_default()
                .push(actions as f64 + unknown as f64 * UNKNOWN_CELL_COST);
        }
        let mut planner = GridBeliefPlanner::new(GridModel::new(b), n);
        for (first, costs) in groups {
            let mean = costs.iter().sum::<f64>() / costs.len() as f64;
            let expected = planner.expected_cost(&first).unwrap();
            assert!(
                (mean - expected).abs() < 1e-6,
                "{rows}x{cols}, {n} objects, {first:?}: expected {expected}, measured {mean}"
            );
        }
    }
}

#[test]
fn the_belief_planner_never_beats_the_oracle_and_explores_what_it_explores() {
    let b = board(3, 4);
    for n in [3, 6, 8] {
        let mut rng = stream(11, &[n as u64]);
        for _ in 0..20 {
            let cells = sample(&mut rng, 12, n).into_vec();
            let (actions, unknown, _) = run_belief(b, &cells);
            let world = GridWorld::new(b, &cells).unwrap();
            match oracle_plan(&world, 10_000_000) {
                OracleOutcome::Solved(moves) => {
                    assert_eq!(unknown, 0, "{cells:?}: the oracle explores it, belief must");
                    assert!(actions >= moves.len(), "{cells:?}: below the lower bound");
                }
                OracleOutcome::Unsolvable { unknown: best, .. } => {
                    assert_eq!(unknown, best, "{cells:?}: belief sees all that can be seen");
                }
                OracleOutcome::Budget { .. } => panic!("budget on 3x4"),
            }
        }
    }
}

#[test]
fn a_planner_over_its_belief_cap_falls_back_to_algorithm_1() {
    let b = board(3, 4);
    let mut world = GridWorld::new(b, &[2, 4, 5, 7, 8, 10]).unwrap();
    let mut planner = GridBeliefPlanner::with_max_beliefs(*world.model(), 6, 4);
    let report = explore_belief(&mut world, &mut planner);
    assert!(planner.fallbacks() > 0);
    assert!(planner.beliefs() <= 4);
    assert_eq!(report.end, ExplorationEnd::Explored, "Algorithm 1 explores it");
}

#[test]
fn issue_16_belief_does_not_block_its_own_later_view() {
    // 3x4, objects at 4, 5 and 7 (row 1 of columns 0, 1 and 3), nothing hidden: cells 8, 9
    // and 11 behind them are unknown, column 2 is free. Each of the three columns must be
    // vacated once, so three moves suffice if no move parks an object in front of a
    // column that still has to be looked into.
    let b = board(3, 4);
    let cells = [4, 5, 7];
    let world = GridWorld::new(b, &cells).unwrap();
    let model = *world.model();
    let adaptive = Strategy::Adaptive {
        initial: 2,
        cap: None,
    };
    // The paper's planner: its first move puts the object of column 0 at cell 1, in front
    // of the object at 5, which then has to be uncovered again before column 1 is seen.
    let PlanDecision::Plan(first) = plan(
        &model,
        world.belief(),
        adaptive,
        SearchLimits::default(),
        &mut stream(0, &[]),
    ) else {
        panic!("adaptive plans");
    };
    assert_eq!(first.actions[0], GridMove { from: 4, to: 1 });
    let mut paper_world = world.clone();
    let paper = explore(
        &model,
        &mut paper_world,
        &ExploreConfig::new(adaptive),
        &mut stream(0, &[]),
    );
    assert_eq!((paper.actions, paper.unknown), (4, 0));

    // The belief planner parks it in the free column 2, behind nothing it needs.
    let mut planner = GridBeliefPlanner::new(model, 3);
    let ours = planner.plan(world.belief()).unwrap();
    assert_eq!(b.col_of(usize::from(ours[0].to)), 2, "{ours:?}");
    let (actions, unknown, _) = run_belief(b, &cells);
    assert_eq!((actions, unknown), (3, 0));
    assert!(matches!(oracle_plan(&world, 100_000), OracleOutcome::Solved(m) if m.len() == 3));
}
