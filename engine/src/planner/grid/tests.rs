//! Each rule of the grid world pinned on hand-made boards, and the search checked against
//! brute force.

use rand::Rng;
use rand::seq::index::sample;

use super::*;
use crate::planner::{
    Environment, ExplorationEnd, ExplorationModel, ExploreConfig, PlanDecision, Reach, SearchLimits,
    Strategy, best_sequence, explore, informative_reachable, plan,
};
use crate::seed::stream;

fn board(rows: usize, cols: usize) -> Board {
    Board::new(rows, cols).unwrap()
}

fn mask(cells: &[usize]) -> CellMask {
    cells.iter().fold(0, |m, &c| m | bit(c))
}

fn no_rng() -> crate::seed::StudyRng {
    stream(0, &[])
}

#[test]
fn boards_are_checked() {
    assert!(matches!(Board::new(0, 4), Err(GridError::Empty { .. })));
    assert!(matches!(Board::new(9, 8), Err(GridError::TooLarge { .. })));
    assert!(Board::new(8, 8).is_ok());
    let b = board(3, 4);
    assert!(matches!(
        b.placement_mask(&[12]),
        Err(GridError::CellOutOfRange { index: 12, .. })
    ));
    assert!(matches!(
        b.placement_mask(&[3, 3]),
        Err(GridError::RepeatedCell { index: 3 })
    ));
    let thirteen: Vec<usize> = (0..13).collect();
    assert!(matches!(
        b.placement_mask(&thirteen),
        Err(GridError::TooManyObjects { .. })
    ));
}

/// 3 rows x 4 columns, cells `row * 4 + col`, row 0 nearest the camera.
#[test]
fn the_camera_sees_free_cells_up_to_the_first_object_of_each_column() {
    // col 0: object at row 1 (cell 4) and one hidden behind it (cell 8).
    // col 1: empty. col 2: object at row 0 (cell 2). col 3: object at row 2 (cell 11).
    let world = GridWorld::new(board(3, 4), &[4, 8, 2, 11]).unwrap();
    let b = world.belief();
    assert_eq!(b.free, mask(&[0, 1, 5, 9, 3, 7]));
    assert_eq!(
        b.occupied,
        mask(&[4, 2, 11]),
        "the object behind cell 4 is not seen"
    );
    assert_eq!(b.unknown(&board(3, 4)), mask(&[8, 6, 10]));
    assert_eq!(world.model().visible_objects(b), mask(&[4, 2, 11]));
}

#[test]
fn a_visible_object_moves_to_visible_known_free_cells_not_blocked_by_itself() {
    let b = board(3, 2);
    let model = GridModel::new(b);
    // col 0: object at row 0 (cell 0), cells 2 and 4 known free (seen before).
    // col 1: cell 1 free, object at cell 3, cell 5 unknown.
    let belief = GridBelief {
        free: mask(&[2, 4, 1]),
        occupied: mask(&[0, 3]),
    };
    assert_eq!(model.visible_objects(&belief), mask(&[0, 3]));
    // The object at 0 does not block its own column: 2 and 4 are reachable.
    assert_eq!(model.destinations(&belief, 0), mask(&[1, 2, 4]));
    // Cell 5 is unknown, so the object at 3 may only go to 1; 2 and 4 are behind object 0.
    assert_eq!(model.destinations(&belief, 3), mask(&[1]));
    let mut actions = Vec::new();
    model.actions(&belief, &mut actions);
    assert_eq!(actions.len(), 4);
}

#[test]
fn knowledge_is_retained_when_a_free_cell_is_hidden_again() {
    // 3x1: one column; the object at row 1 hides row 2.
    let mut world = GridWorld::new(board(3, 1), &[1]).unwrap();
    assert_eq!(world.belief().unknown(&board(3, 1)), mask(&[2]));
    // Move it forward to row 0: nothing is revealed (the mover blocks the column again).
    assert!(world.execute(&GridMove { from: 1, to: 0 }));
    assert_eq!(world.belief().occupied, mask(&[0]));
    assert_eq!(
        world.belief().free,
        mask(&[1]),
        "row 1 was seen free, row 2 still unknown"
    );

    // 2x2: seen-free cells stay free after something moves in front of them.
    let mut world = GridWorld::new(board(2, 2), &[1]).unwrap();
    // col 0 fully seen free; col 1: object at row 0 hides cell 3.
    assert!(world.execute(&GridMove { from: 1, to: 0 }));
    // Now col 0 is blocked at row 0, but cell 2 (seen free before) stays known free.
    assert!(has(world.belief().free, 2));
    assert!(has(world.belief().free, 3), "vacating column 1 revealed cell 3");
    assert_eq!(world.belief().unknown(&board(2, 2)), 0);
}

#[test]
fn prediction_assumes_unknown_space_holds_nothing_new() {
    let b = board(3, 1);
    let model = GridModel::new(b);
    let mut world = GridWorld::new(b, &[0, 2]).unwrap(); // object at row 2 hidden
    let belief = *world.belief();
    assert_eq!(belief.unknown(&b), mask(&[1, 2]));
    // No other column: the object can only go... nowhere visible except its own column,
    // which is unknown behind it. So no moves.
    let mut actions = Vec::new();
    model.actions(&belief, &mut actions);
    assert!(actions.is_empty());
    // In a 2-column world, moving the front object predicts the whole column free.
    let b = board(3, 2);
    let model = GridModel::new(b);
    world = GridWorld::new(b, &[0, 4]).unwrap(); // col 0: rows 0 and 2
    let mv = GridMove { from: 0, to: 1 };
    let predicted = model.predict(world.belief(), &mv);
    assert!(
        has(predicted.free, 2) && has(predicted.free, 4),
        "predicted free behind"
    );
    assert!(world.execute(&mv));
    assert_ne!(
        *world.belief(),
        predicted,
        "the hidden object contradicts the prediction"
    );
    assert!(has(world.belief().occupied, 4));
}

#[test]
fn adaptive_grows_the_horizon_only_when_needed_and_fixed_does_not() {
    let b = board(3, 2);
    let model = GridModel::new(b);
    // Same belief as above: no single move reveals cell 5; two moves do
    // (object 0 moves back in its column, then object 3 takes its place in front).
    let belief = GridBelief {
        free: mask(&[2, 4, 1]),
        occupied: mask(&[0, 3]),
    };
    let limits = SearchLimits::default();
    let one = best_sequence(&model, &belief, 1, limits).best.unwrap();
    assert_eq!(one.gain, 0);
    let adaptive = plan(
        &model,
        &belief,
        Strategy::Adaptive {
            initial: 1,
            cap: None,
        },
        limits,
        &mut no_rng(),
    );
    let PlanDecision::Plan(p) = adaptive else {
        panic!("expected a plan, got {adaptive:?}");
    };
    assert_eq!(p.horizon, 2);
    assert_eq!(p.actions.len(), 2);
    assert_eq!(p.actions[1].from, 3, "the second move clears column 1");
    assert_eq!(p.prefix_gains, vec![0, 1], "cell 5 becomes known");
    let fixed = plan(
        &model,
        &belief,
        Strategy::Fixed { horizon: 1 },
        limits,
        &mut no_rng(),
    );
    assert!(matches!(
        fixed,
        PlanDecision::NoInformativeSequence { max_horizon: 1, .. }
    ));
    assert_eq!(
        informative_reachable(
            &model,
            &belief,
            SearchLimits {
                max_expansions: 1000,
                deadline: None,
                ..SearchLimits::default()
            }
        ),
        Reach::Informative { depth: 2 }
    );
}

#[test]
fn ties_prefer_placements_that_keep_other_objects_visible() {
    // 2x3: objects at cells 0 (col 0, row 0) and 2 (col 2, row 0); cell 1 free; row 1:
    // cell 3 unknown (behind 0), cell 4 free, cell 5 unknown (behind 2).
    let b = board(2, 3);
    let model = GridModel::new(b);
    let world = GridWorld::new(b, &[0, 2]).unwrap();
    let belief = *world.belief();
    let best = best_sequence(&model, &belief, 1, SearchLimits::default())
        .best
        .unwrap();
    // Moving either object into cell 1 or 4 gains 1; putting it in cell 1 keeps both
    // objects visible, and so does cell 4. Moving object 0 into cell 1 vs. 4: both leave
    // two visible objects. What must never win is a placement that hides another object:
    let after = model.predict(&belief, &best.actions[0]);
    assert_eq!(model.openness(&after), 2);
    assert_eq!(best.gain, 1);
}

#[test]
fn plans_never_move_the_same_object_twice_in_a_row() {
    let b = board(3, 4);
    for seed in 0..40 {
        let mut rng = stream(seed, &[1]);
        let n = rng.random_range(3..=9);
        let cells = sample(&mut rng, 12, n).into_vec();
        let world = GridWorld::new(b, &cells).unwrap();
        let model = *world.model();
        for h in 1..=3 {
            if let Some(best) = best_sequence(&model, world.belief(), h, SearchLimits::default()).best {
                for pair in best.actions.windows(2) {
                    assert_ne!(pair[0].to, pair[1].from, "seed {seed}: {:?}", best.actions);
                }
            }
        }
    }
}

/// Every sequence of up to `h` actions, without pruning or transpositions.
fn brute_force_best_gain(
    model: &GridModel,
    root: &GridBelief,
    belief: &GridBelief,
    h: usize,
    last: Option<u8>,
) -> u64 {
    let mut best = model.gain(root, belief);
    if h == 0 {
        return best;
    }
    let mut actions = Vec::new();
    model.actions(belief, &mut actions);
    for a in actions.iter().filter(|a| Some(a.from) != last) {
        let child = model.predict(belief, a);
        best = best.max(brute_force_best_gain(model, root, &child, h - 1, Some(a.to)));
    }
    best
}

#[test]
fn search_finds_the_brute_force_optimum_and_expands_no_belief_twice() {
    let b = board(3, 3);
    let mut transpositions = 0;
    for seed in 0..60 {
        let mut rng = stream(seed, &[2]);
        let n = rng.random_range(2..=6);
        let cells = sample(&mut rng, 9, n).into_vec();
        let world = GridWorld::new(b, &cells).unwrap();
        let model = *world.model();
        let root = *world.belief();
        for h in 1..=3 {
            let outcome = best_sequence(&model, &root, h, SearchLimits::default());
            let want = brute_force_best_gain(&model, &root, &root, h, None);
            let got = outcome.best.as_ref().map_or(0, |s| s.gain);
            assert_eq!(got, want, "seed {seed} h {h} cells {cells:?}");
            if let Some(best) = &outcome.best {
                // The reported gain is what the actions really predict.
                let end = best.actions.iter().fold(root, |bel, a| model.predict(&bel, a));
                assert_eq!(model.gain(&root, &end), best.gain);
                // And no shorter sequence reaches the same gain.
                if best.actions.len() > 1 {
                    let shorter = brute_force_best_gain(&model, &root, &root, best.actions.len() - 1, None);
                    assert!(shorter < best.gain, "seed {seed}: a shorter plan ties");
                }
            }
            transpositions += outcome.transpositions;
        }
    }
    assert!(
        transpositions > 0,
        "moves of two objects in either order meet again"
    );
}

#[test]
fn exploration_reproduces_the_papers_fig1_situation() {
    // 3x4, 6 objects, H0 = 2, as in Fig. 1: four objects seen at first, two hidden
    // (cell 8 behind cell 4, cell 10 behind cell 2).
    let b = board(3, 4);
    let cells = [2, 4, 5, 7, 8, 10];
    let mut world = GridWorld::new(b, &cells).unwrap();
    let model = *world.model();
    assert_eq!(
        world.belief().occupied.count_ones(),
        4,
        "two objects start hidden"
    );
    let config = ExploreConfig::new(Strategy::Adaptive {
        initial: 2,
        cap: None,
    });
    let report = explore(&model, &mut world, &config, &mut no_rng());
    assert_eq!(report.end, ExplorationEnd::Explored);
    assert_eq!(report.unknown, 0);
    assert_eq!(world.belief().occupied, world.truth(), "every object found");
    assert!(
        report.actions <= 6,
        "the paper needed 6 actions; we took {}",
        report.actions
    );
    assert!(report.horizons.iter().all(|&h| h >= 2));
}

#[test]
fn a_contradicted_plan_is_dropped_and_replanned() {
    // Search seeded boards for explorations whose plans were cut short by a hidden
    // object; each must still end explored or stuck, never with a stale plan executed.
    let b = board(3, 4);
    let mut replans = 0;
    for seed in 0..200 {
        let mut rng = stream(seed, &[3]);
        let cells = sample(&mut rng, 12, 7).into_vec();
        let mut world = GridWorld::new(b, &cells).unwrap();
        let model = *world.model();
        let config = ExploreConfig::new(Strategy::Adaptive {
            initial: 3,
            cap: None,
        });
        let report = explore(&model, &mut world, &config, &mut no_rng());
        assert_eq!(report.failed_actions, 0, "grid plans are always executable");
        replans += report.replans;
    }
    assert!(replans > 0, "hidden objects appear mid-plan on some boards");
}

#[test]
fn when_nothing_reachable_reveals_anything_the_end_is_no_moves_left() {
    // 8 objects in 3x4: four cells can never be seen whatever is moved (checked by an
    // exhaustive closure over true states, independent of this code).
    let mut world = GridWorld::new(board(3, 4), &[0, 1, 3, 4, 5, 6, 7, 8]).unwrap();
    let model = *world.model();
    let config = ExploreConfig::new(Strategy::Adaptive {
        initial: 2,
        cap: None,
    });
    let report = explore(&model, &mut world, &config, &mut no_rng());
    assert_eq!(report.end, ExplorationEnd::NoMovesLeft);
    assert_eq!(report.unknown, 4);
    assert!(matches!(
        informative_reachable(
            &model,
            world.belief(),
            SearchLimits {
                max_expansions: 100_000,
                deadline: None,
                ..SearchLimits::default()
            }
        ),
        Reach::Closed { .. }
    ));
}

#[test]
fn random_planning_is_seeded_and_capped() {
    let b = board(3, 4);
    let cells = [0, 1, 2, 3, 4, 6, 8];
    let run = |seed| {
        let mut world = GridWorld::new(b, &cells).unwrap();
        let model = *world.model();
        let config = ExploreConfig {
            max_actions: 30,
            ..ExploreConfig::new(Strategy::Random { horizon: 2 })
        };
        explore(&model, &mut world, &config, &mut stream(seed, &[]))
    };
    let (a, b2) = (run(5), run(5));
    assert_eq!(a.actions, b2.actions);
    assert_eq!(a.horizons, b2.horizons);
    assert!(a.actions <= 30);
    assert!(
        a.end != ExplorationEnd::NoInformativeSequence,
        "random never judges gain"
    );
}
