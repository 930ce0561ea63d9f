//! Known-answer tests of the shelf planner on scenes built in code (issue 5).

use super::*;
use crate::math::{Point2, Vector2, Vector3};
use crate::perception::{Intrinsics, Rectangle};
use crate::planner::{ExplorationModel, SearchLimits, Strategy, best_sequence};

fn object(id: u32, x: f32, y: f32, w: f32, d: f32, h: f32, graspable: bool) -> ShelfObject {
    ShelfObject {
        id,
        footprint: Rectangle {
            center: Point2::new(x, y),
            size: Vector2::new(w, d),
            yaw: 0.0,
        },
        height: h,
        graspable,
        movable: true,
        occluded_by: Vec::new(),
        colour: None,
        colours: Default::default(),
        depth_guessed: false,
    }
}

const EXTENT: (Point2, Point2) = (Point2::new(-0.4, 0.35), Point2::new(0.4, 0.85));

fn params(k_t: usize) -> ShelfParams {
    ShelfParams {
        target_samples: k_t,
        ..ShelfParams::default()
    }
}

fn adaptive() -> Strategy {
    Strategy::Adaptive {
        initial: 1,
        cap: Some(3),
    }
}

/// Calls `f` with the scene a perfect sensor 0.35 m above the support would see.
fn with_scene<R>(objects: Vec<ShelfObject>, f: impl FnOnce(&ShelfScene) -> R) -> R {
    let camera = camera_over_support(0.35, 25.0);
    let world = synthetic_world(&objects, EXTENT, 0.35, &camera, 0.01).unwrap();
    f(&ShelfScene {
        objects,
        extent: EXTENT,
        world: &world,
        model_from_camera: camera,
        intrinsics: Intrinsics::KINECT,
        failed: Vec::new(),
    })
}

/// `back`, starting hidden behind `front`, so that it cannot move until `front` has.
fn hidden_behind(front: ShelfObject, mut back: ShelfObject) -> [ShelfObject; 2] {
    back.movable = false;
    back.occluded_by = vec![front.id];
    [front, back]
}

/// A wide tall box (`back`) that starts hidden behind a short one (`front`), so it cannot
/// move until the short one has: the pair of the chain tests.
fn tall_behind_short(front: u32, back: u32) -> [ShelfObject; 2] {
    hidden_behind(
        object(front, 0.0, 0.5, 0.12, 0.05, 0.12, true),
        object(back, 0.0, 0.56, 0.2, 0.05, 0.25, true),
    )
}

/// The valid moves of `model`'s observation.
fn root_actions(model: &ShelfModel) -> Vec<ShelfMove> {
    let mut actions = Vec::new();
    model.actions(model.root(), &mut actions);
    actions
}

fn plan_of(scene: &ShelfScene, p: &ShelfParams) -> ShelfPlan {
    plan_with(scene, p, adaptive())
}

fn plan_with(scene: &ShelfScene, p: &ShelfParams, strategy: Strategy) -> ShelfPlan {
    plan_shelf(
        scene,
        p,
        &TargetSpec::of_size(p.target_size),
        strategy,
        SearchLimits::default(),
    )
}

fn run(objects: Vec<ShelfObject>, p: &ShelfParams) -> (ShelfPlan, ShelfModel) {
    with_scene(objects, |scene| (plan_of(scene, p), ShelfModel::new(scene, p)))
}

#[test]
fn moving_the_one_object_that_hides_everything_reveals_everything() {
    let (plan, model) = run(vec![object(0, 0.0, 0.55, 0.12, 0.06, 0.2, true)], &params(2000));
    assert!(model.samples().len() > 500, "{} samples", model.samples().len());
    assert!(
        model.samples().occluders.iter().all(|m| *m == ObjectMask::of(0)),
        "object 0 hides every sample"
    );
    assert_eq!(plan.status, ShelfStatus::Planned);
    assert_eq!(plan.moves.len(), 1);
    assert!((plan.info_gain - 1.0).abs() < 1e-9, "gain {}", plan.info_gain);
    assert_eq!(plan.moves[0].kind, MoveKind::PickAndPlace);
}

/// A short box (0) in front of a tall one (1): what the tall one hides, the short one hides
/// too (for the low sample points), and the tall one cannot move before the short one has.
fn two_in_a_line() -> Vec<ShelfObject> {
    let front = object(0, 0.0, 0.5, 0.12, 0.05, 0.12, true);
    let mut back = object(1, 0.0, 0.56, 0.12, 0.05, 0.25, true);
    back.movable = false;
    back.occluded_by = vec![0];
    vec![front, back]
}

#[test]
fn samples_behind_two_objects_in_a_line_need_a_two_step_plan() {
    let p = params(2000);
    let (one, plan) = with_scene(two_in_a_line(), |scene| {
        let model = ShelfModel::new(scene, &p);
        let one = best_sequence(&model, model.root(), 1, SearchLimits::default())
            .best
            .unwrap();
        (one, plan_of(scene, &p))
    });
    assert_eq!(one.gain, 0, "no single move reveals anything");
    assert_eq!(plan.status, ShelfStatus::Planned);
    assert_eq!(plan.horizon_used, 2);
    let moved: Vec<u32> = plan.moves.iter().map(|m| m.object).collect();
    assert_eq!(moved, vec![0, 1], "the front object first, then the one behind");
    assert!(plan.info_gain > 0.5, "gain {}", plan.info_gain);
}

/// Sim-study seed 1080068 (8 objects): a push-only cylinder fitted at 45° stood in front of
/// the box that hid the target, and its pushes along its own axes all ran diagonally into
/// other objects. Pushes now also run along the support's axes: straight sideways here.
#[test]
fn issue_7_a_turned_push_only_object_is_also_pushed_straight_sideways() {
    let mut turned = object(0, 0.0, 0.5, 0.08, 0.08, 0.15, false);
    turned.footprint.yaw = std::f32::consts::FRAC_PI_4;
    let p = params(2000);
    with_scene(vec![turned.clone()], |scene| {
        let model = ShelfModel::new(scene, &p);
        let directions: Vec<Vector2> = model
            .placements_of(0)
            .iter()
            .map(|pl| (pl.footprint.center - turned.footprint.center).normalize())
            .collect();
        for (want, name) in [
            (Vector2::x(), "+x"),
            (-Vector2::x(), "-x"),
            // Its own sideways axis (the other two run into its shadow, unknown floor).
            (Vector2::new(1.0, -1.0).normalize(), "along its own axis"),
        ] {
            assert!(
                directions.iter().any(|d| d.dot(&want) > 0.999),
                "no push {name}: {directions:?}"
            );
        }
    });
    // An object square to the support keeps its own directions, which are the support's
    // (away runs into its shadow here): no others.
    let square = object(0, 0.0, 0.5, 0.08, 0.08, 0.15, false);
    with_scene(vec![square.clone()], |scene| {
        let model = ShelfModel::new(scene, &p);
        let mut directions: Vec<(i32, i32)> = model
            .placements_of(0)
            .iter()
            .map(|pl| {
                let d = (pl.footprint.center - square.footprint.center).normalize();
                (d.x.round() as i32, d.y.round() as i32)
            })
            .collect();
        directions.dedup();
        directions.sort();
        directions.dedup();
        assert_eq!(directions, vec![(-1, 0), (1, 0)]);
    });
}

/// The search's memory is bounded: with no room in its transposition table it remembers
/// nothing and finds the same best sequence; the reachability closure says it cannot tell
/// rather than hold more.
#[test]
fn a_search_without_room_to_remember_finds_the_same_plan() {
    let mut objects = two_in_a_line();
    objects.push(object(2, -0.25, 0.55, 0.06, 0.06, 0.15, true));
    let p = params(2000);
    with_scene(objects, |scene| {
        let model = ShelfModel::new(scene, &p);
        let full = best_sequence(&model, model.root(), 3, SearchLimits::default());
        let none = SearchLimits {
            max_table_bytes: 0,
            ..SearchLimits::default()
        };
        let bare = best_sequence(&model, model.root(), 3, none);
        assert!(full.transpositions > 0, "this scene meets beliefs twice");
        let (a, b) = (full.best.unwrap(), bare.best.unwrap());
        assert_eq!((a.gain, a.actions), (b.gain, b.actions));
        // A belief met again is pruned by the same bound as a new one (the search used to
        // test it with the path one move short: 1150 expansions here instead of 96).
        assert_eq!(bare.expansions, full.expansions);
        assert_eq!(
            crate::planner::informative_reachable(&model, model.root(), none),
            crate::planner::Reach::Unknown
        );
    });
}

/// Sim-study seed 1050043 (5 objects): a push-only cylinder fitted at 45° stood at the
/// front, its fitted corner over the support's front edge, and hid the box that hid the
/// target. Every push that kept the corner out there was refused, so it could only be
/// pushed back, into that box. A push now keeps within the extent grown to where the
/// object already stands, and the sideways pushes are valid moves.
#[test]
fn issue_7_an_object_over_the_front_edge_is_pushed_along_it() {
    let mut front = object(0, 0.0, EXTENT.0.y + 0.03, 0.08, 0.08, 0.15, false);
    front.footprint.yaw = std::f32::consts::FRAC_PI_4;
    let over = front
        .footprint
        .corners()
        .iter()
        .map(|c| c.y)
        .fold(f32::INFINITY, f32::min);
    assert!(over < EXTENT.0.y, "the fitted corner is over the edge ({over})");
    let p = params(2000);
    with_scene(vec![front.clone()], |scene| {
        let model = ShelfModel::new(scene, &p);
        let actions = root_actions(&model);
        let sideways: Vec<f32> = actions
            .iter()
            .map(|a| model.placements_of(0)[a.placement as usize].footprint.center - front.footprint.center)
            .filter(|d| d.y.abs() < 1e-4)
            .map(|d| d.x)
            .collect();
        assert!(sideways.iter().any(|&x| x > 0.04), "no push right: {sideways:?}");
        assert!(sideways.iter().any(|&x| x < -0.04), "no push left: {sideways:?}");
    });
}

#[test]
fn push_only_objects_are_never_picked() {
    let objects = vec![
        object(0, -0.15, 0.55, 0.2, 0.06, 0.2, false),
        object(1, 0.2, 0.6, 0.06, 0.06, 0.15, true),
    ];
    let (plan, model) = run(objects, &params(2000));
    assert!(!model.placements_of(0).is_empty());
    assert!(model.placements_of(0).iter().all(|p| p.kind == MoveKind::Push));
    assert!(
        model
            .placements_of(1)
            .iter()
            .all(|p| p.kind == MoveKind::PickAndPlace)
    );
    for m in plan.moves.iter().filter(|m| m.object == 0) {
        assert_eq!(m.kind, MoveKind::Push);
    }
}

/// A push that stopped short (or a pick-and-place that failed at its destination) is not
/// planned again: the object is known by where it stood (refitted a centimetre off in the
/// next cloud), a push by its direction; the other directions and destinations stay.
#[test]
fn issue_7_a_failed_move_is_not_planned_again() {
    let pushed = object(0, -0.15, 0.55, 0.2, 0.06, 0.2, false);
    let picked = object(1, 0.2, 0.6, 0.06, 0.06, 0.15, true);
    let p = params(2000);
    let direction = |pl: &Placement, from: &Rectangle| (pl.footprint.center - from.center).normalize();
    with_scene(vec![pushed.clone(), picked.clone()], |scene| {
        let before = ShelfModel::new(scene, &p);
        let left = Vector2::new(-1.0, 0.0);
        assert!(
            before
                .placements_of(0)
                .iter()
                .any(|pl| direction(pl, &pushed.footprint).dot(&left) > 0.99),
            "the scene offers a push to the left"
        );
        let destination = before
            .placements_of(1)
            .iter()
            .find(|pl| pl.requires.is_empty())
            .expect("a destination")
            .footprint;
        let refit = |r: &Rectangle, dx: f32| Rectangle {
            center: r.center + Vector2::new(dx, 0.01),
            ..*r
        };
        let mut failed = scene.clone();
        failed.failed = vec![
            FailedMove {
                kind: MoveKind::Push,
                from: refit(&pushed.footprint, -0.01),
                to: refit(&pushed.footprint, -0.21),
            },
            FailedMove {
                kind: MoveKind::PickAndPlace,
                from: picked.footprint,
                to: destination,
            },
        ];
        let after = ShelfModel::new(&failed, &p);
        let pushes: Vec<Vector2> = after
            .placements_of(0)
            .iter()
            .map(|pl| direction(pl, &pushed.footprint))
            .collect();
        assert!(!pushes.is_empty(), "the other directions stay");
        assert!(
            pushes.iter().all(|d| d.dot(&left) < 0.7),
            "no push to the left: {pushes:?}"
        );
        assert!(!after.placements_of(1).is_empty());
        assert!(
            after
                .placements_of(1)
                .iter()
                .all(|pl| !footprints_overlap(&pl.footprint, &destination, 0.0)),
            "no destination where the pick-and-place failed"
        );
        // The same push of an object elsewhere (another object) is still planned.
        let mut elsewhere = scene.clone();
        elsewhere.failed = vec![FailedMove {
            kind: MoveKind::Push,
            from: refit(&pushed.footprint, 0.12),
            to: refit(&pushed.footprint, -0.08),
        }];
        let other = ShelfModel::new(&elsewhere, &p);
        assert_eq!(other.placements_of(0), before.placements_of(0));
    });
}

#[test]
fn destinations_are_never_inside_another_object_or_out_of_reach() {
    let objects = vec![
        object(0, -0.2, 0.5, 0.06, 0.06, 0.15, true),
        object(1, 0.0, 0.6, 0.1, 0.08, 0.2, true),
        object(2, 0.2, 0.5, 0.06, 0.06, 0.15, true),
    ];
    let reach = [
        ArmReach {
            min: Point2::new(-0.4, 0.35),
            max: Point2::new(-0.05, 0.7),
        },
        ArmReach {
            min: Point2::new(0.05, 0.35),
            max: Point2::new(0.4, 0.7),
        },
    ];
    let p = ShelfParams {
        arms: Some(reach),
        ..params(2000)
    };
    let (plan, model) = run(objects.clone(), &p);
    for j in 0..objects.len() {
        for placement in model.placements_of(j) {
            let c = placement.footprint.center;
            let r = reach[if placement.arm == Arm::Left { 0 } else { 1 }];
            assert!(
                c.x >= r.min.x && c.x <= r.max.x && c.y >= r.min.y && c.y <= r.max.y,
                "{c:?}"
            );
            // Where another object stands now only if that one must move first.
            for (k, other) in objects.iter().enumerate() {
                if k != j && !placement.requires.contains(k) {
                    assert!(!footprints_overlap(&placement.footprint, &other.footprint, 0.0));
                }
            }
        }
    }
    // And along a plan, a destination never lands on an object moved before it.
    // and never on where an object still stands.
    let mut placed: Vec<Rectangle> = Vec::new();
    let mut moved: Vec<u32> = Vec::new();
    for m in &plan.moves {
        assert!(placed.iter().all(|r| !footprints_overlap(r, &m.to, 0.0)));
        for other in objects
            .iter()
            .filter(|o| o.id != m.object && !moved.contains(&o.id))
        {
            assert!(
                !footprints_overlap(&other.footprint, &m.to, 0.0),
                "onto {}",
                other.id
            );
        }
        placed.push(m.to);
        moved.push(m.object);
    }
}

#[test]
fn a_visible_target_ends_the_search() {
    let objects = vec![
        object(0, 0.0, 0.55, 0.04, 0.04, 0.1, true),
        object(1, 0.2, 0.55, 0.1, 0.1, 0.2, true),
    ];
    let (plan, _) = run(objects, &params(500));
    assert_eq!(plan.status, ShelfStatus::TargetVisible { object: 0 });
}

#[test]
fn a_target_seen_only_from_the_front_still_matches() {
    let target = TargetSpec::of_size(Vector3::new(0.04, 0.04, 0.1));
    // Perception extends a front view to the default depth of 8 cm.
    let mut front = object(0, 0.0, 0.55, 0.045, 0.08, 0.1, true);
    assert!(!target.matches(&front), "an 8 cm deep box is not the target");
    front.depth_guessed = true;
    assert!(target.matches(&front), "but its depth was only guessed");
    let mut wide = object(1, 0.0, 0.55, 0.12, 0.08, 0.1, true);
    wide.depth_guessed = true;
    assert!(!target.matches(&wide));
}

/// Sim-study seed 1,040,039 (4 objects, one hidden): the red target stood just behind a
/// short orange box and perception made one cluster of both; its mean colour matched
/// neither, so the target was in view (1,281 pixels) and never recognised.
#[test]
fn issue_16_a_target_that_shares_a_cluster_with_another_colour_is_recognised() {
    use crate::perception::ColourHistogram;
    let (red, orange) = ([200u8, 30, 30], [240u8, 140, 20]);
    let target = TargetSpec {
        colour: Some(red),
        ..TargetSpec::of_size(Vector3::new(0.04, 0.04, 0.1))
    };
    let cluster = |reds: usize, oranges: usize| {
        let mut o = object(0, 0.0, 0.55, 0.08, 0.08, 0.1, true);
        o.colour = Some([225, 95, 24]);
        o.colours =
            ColourHistogram::of(std::iter::repeat_n(red, reds).chain(std::iter::repeat_n(orange, oranges)));
        o
    };
    assert!(
        target.matches(&cluster(400, 800)),
        "a third of it is the target's colour"
    );
    assert!(
        !target.matches(&cluster(50, 1150)),
        "a few red points are not the target"
    );
    assert!(
        !target.matches(&cluster(60, 100)),
        "nor are 60 points, whatever their share"
    );
    let mut plain = cluster(0, 0);
    plain.colour = Some(red);
    assert!(target.matches(&plain), "the mean colour alone still matches");
}

#[test]
fn nothing_hidden_is_explored() {
    let (plan, _) = run(vec![object(0, 0.0, 0.84, 0.1, 0.02, 0.02, true)], &params(500));
    assert_eq!(plan.status, ShelfStatus::Explored, "{plan:?}");
}

#[test]
fn predictions_reveal_only_what_every_occluder_uncovers() {
    let (_, model) = run(
        vec![
            object(0, -0.1, 0.55, 0.1, 0.06, 0.2, true),
            object(1, 0.12, 0.55, 0.1, 0.06, 0.2, true),
        ],
        &params(1000),
    );
    let actions = root_actions(&model);
    assert!(!actions.is_empty());
    for a in actions.iter().take(20) {
        let after = model.predict(model.root(), a);
        assert!(model.gain(model.root(), &after) <= model.gain_bound(model.root(), 1));
        assert!(model.gain(model.root(), &after) <= model.unknown(model.root()));
    }
    let _ = Vector3::zeros();
}

#[test]
fn issue_7_a_boxed_in_push_only_object_is_pushed_where_a_neighbour_was_moved_from() {
    // A wide push-only box hides the back; a graspable box stands beside each side of it,
    // so no push is possible until one of them is gone; the best two-step sequence moves a
    // neighbour away, then pushes the wide box into the space it left.
    let wide = object(0, 0.0, 0.5, 0.16, 0.06, 0.25, false);
    let left = object(1, -0.13, 0.5, 0.05, 0.05, 0.12, true);
    let right = object(2, 0.13, 0.5, 0.05, 0.05, 0.12, true);
    let p = params(3000);
    with_scene(vec![wide, left, right], |scene| {
        let model = ShelfModel::new(scene, &p);
        let pushes = model.placements_of(0);
        assert!(!pushes.is_empty());
        assert!(
            pushes
                .iter()
                .all(|m| m.kind == MoveKind::Push && !m.requires.is_empty()),
            "every push of the wide box needs a neighbour gone"
        );
        let mut first = Vec::new();
        model.actions(model.root(), &mut first);
        assert!(
            first.iter().all(|a| a.object != 0),
            "no push before a neighbour has moved"
        );
        let two = best_sequence(&model, model.root(), 2, SearchLimits::default())
            .best
            .unwrap();
        let moved: Vec<u16> = two.actions.iter().map(|a| a.object).collect();
        assert_eq!(moved.len(), 2, "{moved:?}");
        assert_eq!(moved[1], 0, "the wide box is pushed second: {moved:?}");
        let needed = model.placements_of(0)[two.actions[1].placement as usize].requires;
        assert!(
            needed.contains(usize::from(moved[0])),
            "into the space the first move left"
        );
        assert!(two.gain > two.prefix_gains[0], "the push reveals more");
    });
}

#[test]
fn issue_7_a_neighbour_1_5_cm_beside_the_gripper_path_does_not_block_it() {
    // Object 0's path from the front runs along x in [-0.03, 0.03]; object 1 stands in
    // front and to the right of it, 1.5 cm from that path: with the perceived boxes'
    // half-voxel padding that is a 2.5 cm gap on the shelf, room for the gripper.
    let target = object(0, 0.0, 0.6, 0.06, 0.06, 0.2, true);
    let neighbour = object(1, 0.07, 0.52, 0.05, 0.05, 0.12, true);
    let blocking = object(2, 0.0, 0.45, 0.05, 0.05, 0.12, true);
    let p = params(500);
    with_scene(vec![target.clone(), neighbour.clone()], |scene| {
        let model = ShelfModel::new(scene, &p);
        assert!(
            model.movable(model.root(), 0),
            "the neighbour beside the path blocks it"
        );
    });
    with_scene(vec![target, neighbour, blocking], |scene| {
        let model = ShelfModel::new(scene, &p);
        assert!(
            !model.movable(model.root(), 0),
            "a box right in the path must block it"
        );
    });
}

#[test]
fn issue_7_an_object_may_be_placed_where_another_stood_once_that_one_has_moved() {
    let a = object(0, -0.1, 0.5, 0.06, 0.06, 0.2, true);
    let b = object(1, 0.15, 0.5, 0.06, 0.06, 0.2, true);
    let p = params(500);
    with_scene(vec![a, b], |scene| {
        let model = ShelfModel::new(scene, &p);
        let into_b: Vec<usize> = model
            .placements_of(0)
            .iter()
            .enumerate()
            .filter(|(_, m)| m.requires == ObjectMask::of(1))
            .map(|(i, _)| i)
            .collect();
        assert!(!into_b.is_empty(), "some destinations of 0 lie where 1 stands");
        for &i in &into_b {
            let m = &model.placements_of(0)[i];
            assert!(footprints_overlap(
                &m.footprint,
                &model.objects()[1].footprint,
                0.025
            ));
        }
        let valid = |b: &ShelfBelief| {
            let mut moves = Vec::new();
            model.actions(b, &mut moves);
            moves
                .iter()
                .filter(|m| m.object == 0 && into_b.contains(&(m.placement as usize)))
                .count()
        };
        assert_eq!(valid(model.root()), 0, "not while 1 stands there");
        // Move 1 to one of its own destinations away from 0's candidates.
        let away = (0..model.placements_of(1).len())
            .find(|&q| {
                model.placements_of(1)[q].requires.is_empty()
                    && into_b.iter().all(|&i| {
                        !footprints_overlap(
                            &model.placements_of(1)[q].footprint,
                            &model.placements_of(0)[i].footprint,
                            0.03,
                        )
                    })
            })
            .expect("a destination of 1 clear of them");
        let moved = model.predict(
            model.root(),
            &ShelfMove {
                object: 1,
                placement: away as u16,
            },
        );
        assert!(valid(&moved) > 0, "valid once 1 has moved");
    });
}

#[test]
fn issue_7_the_search_moves_what_is_in_the_way_first() {
    // The target space is behind a wide tall box (1), itself behind a short one (0) and
    // reachable from the front only once a small box (2) left of its path has moved too:
    // three moves. Four low boxes at the back hide nothing and come first in the scene's
    // order; a search allowed 30 expansions still finds the three moves, because it tries
    // the objects in the way first.
    let mut objects: Vec<ShelfObject> = [(-0.34, 0.81), (-0.24, 0.81), (0.24, 0.81), (0.34, 0.81)]
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| object(i as u32, x, y, 0.04, 0.04, 0.02, true))
        .collect();
    let [front, back] = tall_behind_short(4, 5);
    let beside = object(6, 0.09, 0.45, 0.04, 0.04, 0.05, true);
    objects.extend([front, back, beside]);
    let p = params(2000);
    with_scene(objects, |scene| {
        let model = ShelfModel::new(scene, &p);
        let root = model.root();
        assert!(!model.movable(root, 5), "the back box starts hidden and blocked");
        let two = best_sequence(&model, root, 2, SearchLimits::default())
            .best
            .unwrap();
        assert_eq!(two.gain, 0, "two moves reveal nothing");
        let limits = SearchLimits {
            max_expansions: 30,
            deadline: None,
            ..SearchLimits::default()
        };
        let outcome = best_sequence(&model, root, 3, limits);
        let best = outcome.best.unwrap();
        assert!(
            best.gain > 0,
            "found nothing in {} expansions",
            outcome.expansions
        );
        let moved: Vec<u16> = best.actions.iter().map(|a| a.object).collect();
        assert_eq!(moved.last(), Some(&5), "{moved:?}: the back box last");
        assert!(moved.contains(&4) && moved.contains(&6), "{moved:?}");
    });
}

fn belief() -> Strategy {
    Strategy::Belief {
        initial: 1,
        cap: Some(3),
    }
}

#[test]
fn issue_16_belief_moves_the_one_object_that_hides_everything_and_looks() {
    let p = params(2000);
    let plan = with_scene(vec![object(0, 0.0, 0.55, 0.12, 0.06, 0.2, true)], |scene| {
        plan_with(scene, &p, belief())
    });
    assert_eq!(plan.status, ShelfStatus::Planned);
    assert_eq!(plan.moves.len(), 1);
    assert!((plan.info_gain - 1.0).abs() < 1e-9, "gain {}", plan.info_gain);
}

#[test]
fn issue_16_belief_grows_the_horizon_when_no_single_move_reveals_anything() {
    let p = params(2000);
    let plan = with_scene(two_in_a_line(), |scene| plan_with(scene, &p, belief()));
    assert_eq!(plan.status, ShelfStatus::Planned);
    let moved: Vec<u32> = plan.moves.iter().map(|m| m.object).collect();
    assert_eq!(moved, vec![0, 1], "the front object first, then the one behind");
}

#[test]
fn issue_16_a_known_target_is_the_only_sample_and_the_plan_uncovers_it() {
    // Two boxes side by side; the target stands behind the right one. Told where it is,
    // the planner has one sample, and moves the right box.
    let left = object(0, -0.1, 0.55, 0.12, 0.06, 0.2, true);
    let right = object(1, 0.1, 0.55, 0.12, 0.06, 0.2, true);
    let truth = Rectangle {
        center: Point2::new(0.1, 0.68),
        size: Vector2::new(0.04, 0.04),
        yaw: 0.0,
    };
    let p = ShelfParams {
        known_target: Some(truth),
        ..params(2000)
    };
    let (plan, model) = run(vec![left, right], &p);
    assert_eq!(model.samples().len(), 1);
    assert_eq!(model.samples().occluders[0], ObjectMask::of(1));
    assert_eq!(plan.status, ShelfStatus::Planned);
    let moved: Vec<u32> = plan.moves.iter().map(|m| m.object).collect();
    assert_eq!(moved, vec![1]);
    assert!((plan.info_gain - 1.0).abs() < 1e-9);
}

#[test]
fn issue_16_a_scene_that_needs_a_four_move_chain_is_solved() {
    // The target space is behind a wide tall box (5), itself hidden behind a short one (4);
    // a small box (6) stands in 5's approach, and another (7) in front of 6. Nothing within
    // three moves reveals anything: 7, 6, 4 and then 5 must move, in that order of need.
    let [front, back] = tall_behind_short(4, 5);
    let beside = object(6, 0.09, 0.45, 0.04, 0.04, 0.05, true);
    let before = object(7, 0.09, 0.39, 0.04, 0.03, 0.04, true);
    let objects = vec![front, back, beside, before];
    let p = params(2000);
    with_scene(objects, |scene| {
        let model = ShelfModel::new(scene, &p);
        let three = best_sequence(&model, model.root(), 3, SearchLimits::default())
            .best
            .unwrap();
        assert_eq!(three.gain, 0, "three moves reveal nothing");
        let paper = plan_of(scene, &p);
        assert_eq!(
            paper.status,
            ShelfStatus::NoInformativePlan,
            "Algorithm 1 capped at 3"
        );
        let plan = plan_with(scene, &p, belief());
        assert_eq!(plan.status, ShelfStatus::Planned);
        let moved: Vec<u32> = plan.moves.iter().map(|m| m.object).collect();
        assert!(moved.len() >= 4, "{moved:?}");
        assert_eq!(moved.last(), Some(&5), "{moved:?}: the back box last");
        assert!(plan.info_gain > 0.0);
    });
}

#[test]
fn issue_16_a_hidden_object_prior_weighs_deep_samples_less() {
    let one = vec![object(0, 0.0, 0.55, 0.12, 0.06, 0.2, true)];
    let flat = params(2000);
    let dense = ShelfParams {
        hidden_density_per_m: 10.0,
        ..params(2000)
    };
    let (uniform, weighted) = with_scene(one, |scene| {
        let mass = |p: &ShelfParams| {
            let model = ShelfModel::new(scene, p);
            let actions = root_actions(&model);
            let child = model.predict(model.root(), &actions[0]);
            (
                model.gain(model.root(), &child) as f64,
                model.mass(model.root(), &child),
                model.reachable_mass(model.root()),
            )
        };
        (mass(&flat), mass(&dense))
    });
    assert_eq!(uniform.0, uniform.1, "no prior: every sample counts one");
    assert!(weighted.1 < 0.9 * weighted.0, "{weighted:?}");
    assert!(weighted.1 <= weighted.2 + 1e-9);
}

#[test]
fn issue_16_belief_first_clears_the_way_to_the_largest_shadow() {
    // A wide tall box (1) hides most of the shelf, but it starts hidden behind a short box
    // (0) whose own move reveals nothing. A small box (2) at the side hides a little. The
    // paper's planner opens the small shadow first, as every move that reveals anything at
    // once is one of 2's; belief weighs 0's moves too (clearing the way costs one action,
    // and then most of the target's probability comes into view) and moves 0 first.
    let [front, back] = tall_behind_short(0, 1);
    let side = object(2, 0.3, 0.6, 0.08, 0.04, 0.14, true);
    let p = params(2000);
    with_scene(vec![front, back, side], |scene| {
        let model = ShelfModel::new(scene, &p);
        let root = model.root();
        let actions = root_actions(&model);
        let revealing: Vec<u16> = actions
            .iter()
            .filter(|a| model.gain(root, &model.predict(root, a)) > 0)
            .map(|a| a.object)
            .collect();
        assert!(!revealing.is_empty(), "something reveals at once");
        assert!(revealing.iter().all(|&j| j == 2), "only 2's moves reveal at once");
        let behind_back = model.samples().occluders.iter().filter(|m| m.contains(1)).count();
        let behind_side = model.samples().occluders.iter().filter(|m| m.contains(2)).count();
        assert!(behind_back > 2 * behind_side, "{behind_back} vs {behind_side}");
        let paper: Vec<u32> = plan_of(scene, &p).moves.iter().map(|m| m.object).collect();
        assert_eq!(paper.first(), Some(&2), "Algorithm 1: {paper:?}");
        let plan = plan_with(scene, &p, belief());
        assert_eq!(plan.status, ShelfStatus::Planned);
        let moved: Vec<u32> = plan.moves.iter().map(|m| m.object).collect();
        assert_eq!(moved, vec![0], "belief clears the way first");
    });
}

#[test]
fn issue_16_belief_does_not_put_what_it_clears_away_in_front_of_the_next_object() {
    // A wide tall box (1) hides most of the shelf, behind a short box (0) whose move
    // reveals nothing; much of the free floor lies in front of 1, where 0 put down would
    // stand in 1's way again. A small box (2) at the side hides a little. Of 0's moves,
    // which all reveal nothing, belief weighs first those that leave 1's approach clear
    // (seed 1080081 of the simulated shelf was lost so: each object cleared away was put
    // down in front of the next).
    let [short, wide] = hidden_behind(
        object(0, 0.0, 0.52, 0.12, 0.05, 0.12, true),
        object(1, 0.0, 0.6, 0.36, 0.05, 0.25, true),
    );
    let side = object(2, 0.34, 0.7, 0.08, 0.04, 0.14, true);
    let p = params(2000);
    with_scene(vec![short, wide, side], |scene| {
        let model = ShelfModel::new(scene, &p);
        let root = model.root();
        let actions = root_actions(&model);
        let clears: Vec<bool> = actions
            .iter()
            .filter(|a| a.object == 0)
            .map(|a| model.movable(&model.predict(root, a), 1))
            .collect();
        assert!(clears.iter().any(|&c| c), "some place of 0 leaves 1's way clear");
        let blocking = clears.iter().filter(|&&c| !c).count();
        assert!(
            blocking * 3 > clears.len(),
            "many places of 0 block 1: {blocking} of {}",
            clears.len()
        );
        let hindrances = model.hindrances(root, &actions);
        for (a, h) in actions.iter().zip(&hindrances) {
            if a.object == 0 {
                let clear = model.movable(&model.predict(root, a), 1);
                assert!(clear || *h > 0, "0's move {a:?} blocks 1: hindrance {h}");
            }
        }
        // Of 0's moves, the ones weighed are those that leave 1's way clear.
        let weighed: Vec<ShelfMove> = crate::planner::rollout::first_candidates(&model, root)
            .into_iter()
            .filter(|a| a.object == 0)
            .collect();
        assert!(!weighed.is_empty(), "0's moves are weighed");
        for a in &weighed {
            assert!(
                model.movable(&model.predict(root, a), 1),
                "0's move {a:?}, weighed, blocks 1"
            );
        }
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(p.seed);
        let crate::planner::PlanDecision::Plan(plan) =
            crate::planner::plan(&model, root, belief(), SearchLimits::default(), &mut rng)
        else {
            panic!("belief plans a move");
        };
        let first = &plan.actions[0];
        assert_eq!(first.object, 0, "belief clears the way first: {first:?}");
        assert!(
            model.movable(&model.predict(root, first), 1),
            "and puts 0 where 1 can still be taken: {first:?}"
        );
    });
}

#[test]
fn issue_16_predicting_many_moves_at_once_equals_predicting_each() {
    let [front, back] = tall_behind_short(0, 1);
    let side = object(2, 0.3, 0.6, 0.08, 0.04, 0.14, true);
    let left = object(3, -0.25, 0.6, 0.1, 0.05, 0.2, true);
    let p = params(2000);
    with_scene(vec![front, back, side, left], |scene| {
        let model = ShelfModel::new(scene, &p);
        let mut beliefs = vec![model.root().clone()];
        let mut compared = 0;
        while let Some(b) = beliefs.pop() {
            let mut actions = Vec::new();
            model.actions(&b, &mut actions);
            let each: Vec<_> = actions.iter().map(|a| model.predict(&b, a)).collect();
            assert_eq!(model.predict_each(&b, &actions), each);
            compared += actions.len();
            if b == *model.root() {
                // And one move deeper, by one move of each object.
                let mut seen = std::collections::HashSet::new();
                beliefs.extend(
                    actions
                        .iter()
                        .zip(each)
                        .filter(|(a, _)| seen.insert(a.object))
                        .map(|(_, c)| c),
                );
            }
        }
        assert!(compared > 300, "{compared} moves compared");
    });
}

/// Sim-study seed 1,080,098 (8 objects, one hidden): earlier clouds saw a thin box from the
/// side and marked all of its 8 cm depth occupied; the last cloud refit it from its front
/// alone, 4.5 cm deep. The voxels of its back were then unexplained, so static: they hid
/// every target sample behind it, and no plan could reveal the target.
#[test]
fn issue_16_a_box_refit_shallower_than_it_was_seen_keeps_its_back_voxels() {
    let seen = object(0, 0.0, 0.55, 0.12, 0.1, 0.2, true);
    let camera = camera_over_support(0.35, 25.0);
    let world = synthetic_world(std::slice::from_ref(&seen), EXTENT, 0.35, &camera, 0.01).unwrap();
    let refit = object(0, 0.0, 0.525, 0.12, 0.05, 0.2, true);
    let scene = ShelfScene {
        objects: vec![refit],
        extent: EXTENT,
        world: &world,
        model_from_camera: camera,
        intrinsics: Intrinsics::KINECT,
        failed: Vec::new(),
    };
    let p = params(2000);
    let model = ShelfModel::new(&scene, &p);
    let samples = model.samples();
    let static_hidden = samples.static_hidden.iter().filter(|&&h| h).count();
    assert!(
        static_hidden * 10 < samples.len(),
        "{static_hidden} of {} samples hidden for good",
        samples.len()
    );
    let plan = plan_of(&scene, &p);
    assert!(plan.info_gain > 0.5, "moving the box reveals {}", plan.info_gain);
}

#[test]
fn issue_19_the_samples_are_the_same_on_any_number_of_threads() {
    // The draw tries attempts a block at a time in parallel and classification runs sample
    // by sample in parallel: the samples, what hides each and the plan must not depend on
    // how many threads ran them. Three objects, some samples behind two of them, and more
    // samples wanted than one block of the draw gives.
    let objects = vec![
        object(0, -0.15, 0.5, 0.1, 0.06, 0.2, true),
        object(1, 0.1, 0.55, 0.12, 0.08, 0.15, true),
        object(2, 0.12, 0.7, 0.06, 0.06, 0.25, false),
    ];
    let p = params(6000);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| run(objects.clone(), &p))
    };
    let (plan_1, model_1) = on(1);
    assert!(
        model_1.samples().len() > 3000,
        "{} samples",
        model_1.samples().len()
    );
    assert!(
        model_1.samples().occluders.iter().any(|m| m.len() >= 2),
        "no sample is behind two objects"
    );
    for threads in [2, 3, 8] {
        let (plan, model) = on(threads);
        assert!(
            model.samples() == model_1.samples(),
            "{threads} threads drew or classified other samples"
        );
        assert_eq!(plan.moves, plan_1.moves, "{threads} threads");
        assert_eq!(
            plan.info_gain.to_bits(),
            plan_1.info_gain.to_bits(),
            "{threads} threads"
        );
    }
}
