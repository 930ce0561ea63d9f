//! The renderer against analytic depth, the robot's moves, and drawn scenes.

use super::*;
use crate::math::{Isometry3, Matrix3, Point2, UnitQuaternion, Vector3};
use crate::wire::raw_cloud;
use rummage_schemas::plan::MoveKind;

/// A camera `height` above (0, 10), the middle of a 20 m board, looking straight down
/// (image x along world x).
fn looking_down(height: f32, noise: bool) -> SimCamera {
    let (x, z) = (Vector3::x(), -Vector3::z());
    let y = z.cross(&x);
    SimCamera {
        width: 80,
        height: 60,
        hfov_deg: 58.0,
        world_from_camera: Isometry3::from_parts(
            Vector3::new(0.0, 10.0, height).into(),
            UnitQuaternion::from_matrix(&Matrix3::from_columns(&[x, y, z])),
        ),
        max_range: 3.5,
        noise,
    }
}

fn open_floor(objects: Vec<SimObject>) -> SimShelf {
    SimShelf {
        size: ShelfSize {
            width: 20.0,
            depth: 20.0,
            height: 0.1,
        },
        objects,
    }
}

fn depths(r: &Rendered) -> Vec<f32> {
    r.cloud
        .data
        .chunks(16)
        .map(|p| f32::from_le_bytes([p[8], p[9], p[10], p[11]]))
        .collect()
}

#[test]
fn a_plane_renders_at_its_analytic_depth() {
    let camera = looking_down(1.0, false);
    let r = camera.render(&open_floor(Vec::new()), 1);
    let z = depths(&r);
    assert_eq!(z.len(), 80 * 60);
    // Looking straight down at z = 0 from 1 m, every pixel's depth (along the axis) is 1.
    assert!(z.iter().all(|&d| (d - 1.0).abs() < 1e-4), "{:?}", &z[..4]);
    assert!(r.labels.iter().all(|&l| l == SAW_SHELF));
}

#[test]
fn a_box_renders_its_top_and_the_plane_around_it() {
    let target = SimObject {
        solid: Solid::Box(Vector3::new(0.2, 0.2, 0.3)),
        position: Point2::new(0.0, 10.0),
        yaw: 0.0,
        colour: [1, 2, 3],
        is_target: true,
    };
    let camera = looking_down(1.0, false);
    let r = camera.render(&open_floor(vec![target]), 1);
    let z = depths(&r);
    let k = camera.intrinsics();
    for v in 0..60 {
        for u in 0..80 {
            let (x, y) = ((u as f32 - k.cx) / k.fx, (v as f32 - k.cy) / k.fy);
            // The top (z = 0.3, 0.7 m away) covers |x|, |y| < 0.1 at that depth.
            let on_top = (x * 0.7).abs() < 0.099 && (y * 0.7).abs() < 0.099;
            let off_box = (x * 0.7).abs() > 0.101 || (y * 0.7).abs() > 0.101;
            let i = v * 80 + u;
            if on_top {
                assert!((z[i] - 0.7).abs() < 1e-4, "pixel {u},{v}: {}", z[i]);
                assert_eq!(r.labels[i], 0);
                assert_eq!(r.rgb[i], [1, 2, 3]);
            } else if off_box && ((x * 1.0).abs() > 0.101 || (y * 1.0).abs() > 0.101) {
                assert!((z[i] - 1.0).abs() < 1e-4, "pixel {u},{v}: {}", z[i]);
            }
        }
    }
    assert!(r.pixels_of(0) > 100);
}

#[test]
fn depth_noise_follows_the_kinect_model() {
    let camera = looking_down(1.0, true);
    let r = camera.render(&open_floor(Vec::new()), 7);
    let z = depths(&r);
    let n = z.len() as f32;
    let mean = z.iter().sum::<f32>() / n;
    let sd = (z.iter().map(|d| (d - mean).powi(2)).sum::<f32>() / n).sqrt();
    let expected = SimCamera::sigma(1.0); // 0.0012 + 0.0019 * 0.36
    assert!(
        (mean - 1.0).abs() < 3.0 * expected / n.sqrt() + 1e-5,
        "mean {mean}"
    );
    assert!((sd / expected - 1.0).abs() < 0.1, "sd {sd} vs {expected}");
    // Same seed, same frame.
    assert_eq!(camera.render(&open_floor(Vec::new()), 7), r);
}

/// `--hidden N`: extra objects drawn behind others where the camera sees none of them; a
/// shelf drawn without them is the same draw.
#[test]
fn issue_7_extra_hidden_objects_start_unseen() {
    let camera = SimCamera {
        width: 320,
        height: 240,
        ..SimCamera::in_front(0.55, 0.35, 25.0)
    };
    let mut compared = 0;
    for seed in 1..4 {
        let spec = SceneSpec {
            objects: 6,
            hidden: 2,
            ..SceneSpec::default()
        };
        let shelf = hidden_scene(&spec, &camera, seed).expect("a layout with two hidden extras");
        assert_eq!(shelf.objects.len(), 9, "target, 6 objects, 2 extras");
        let full = camera.render(&shelf, 0);
        for i in 7..9 {
            assert!(full.pixels_of(i) < 5, "seed {seed}: extra {i} shows");
            let o = &shelf.objects[i];
            assert!(
                shelf.is_free(i, o.position, o.yaw, GAP * 0.99),
                "seed {seed}: extra {i}"
            );
        }
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
        let plain = SceneSpec {
            hidden: 0,
            ..spec.clone()
        }
        .draw(&mut rng);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
        if let (Some(plain), Some(with)) = (plain, spec.draw(&mut rng)) {
            assert_eq!(
                plain.objects[..],
                with.objects[..7],
                "seed {seed}: the same draw before the extras"
            );
            compared += 1;
        }
    }
    assert!(compared > 0, "no first draw fitted both ways");
}

#[test]
fn drawn_scenes_hide_their_target_and_keep_their_gaps() {
    let camera = SimCamera {
        width: 320,
        height: 240,
        ..SimCamera::in_front(0.55, 0.35, 25.0)
    };
    for seed in 0..2 {
        let spec = SceneSpec {
            objects: 5,
            ..SceneSpec::default()
        };
        let shelf = hidden_scene(&spec, &camera, seed).expect("a hidden layout");
        assert_eq!(shelf.objects.len(), 6);
        let target = shelf.target().unwrap();
        let full = camera.render(&shelf, 0);
        assert!(full.pixels_of(target) < 5, "seed {seed}: the target shows");
        for i in 0..shelf.objects.len() {
            let o = &shelf.objects[i];
            assert!(
                shelf.is_free(i, o.position, o.yaw, GAP * 0.99),
                "seed {seed}: object {i}"
            );
        }
    }
}

#[test]
fn a_pick_into_a_hidden_object_fails_and_a_push_stops_at_contact() {
    use rummage_schemas::plan::{BoxPose, PlanarPose, PlannedAction};
    let mut shelf = SimShelf {
        size: ShelfSize::default(),
        objects: vec![
            SimObject {
                solid: Solid::Box(Vector3::new(0.06, 0.06, 0.15)),
                position: Point2::new(0.0, 0.1),
                yaw: 0.0,
                colour: [1, 1, 1],
                is_target: false,
            },
            SimObject {
                solid: Solid::Cylinder {
                    radius: 0.03,
                    height: 0.12,
                },
                position: Point2::new(0.2, 0.1),
                yaw: 0.0,
                colour: [2, 2, 2],
                is_target: true,
            },
        ],
    };
    let action = |kind: MoveKind, to: [f32; 2]| PlannedAction {
        object: 0,
        kind,
        shape: BoxPose {
            center: [0.0, 0.1, 0.075],
            size: [0.06, 0.06, 0.15],
            yaw: 0.0,
        },
        from: PlanarPose {
            position: [0.0, 0.1, 0.0],
            yaw: 0.0,
        },
        to: PlanarPose {
            position: [to[0], to[1], 0.0],
            yaw: 0.0,
        },
        arm: rummage_schemas::plan::Arm::Right,
        waypoints: Vec::new(),
        gain: 0.0,
    };
    let identity = Isometry3::identity();
    let failed = execute(&mut shelf, &action(MoveKind::PickAndPlace, [0.2, 0.1]), &identity);
    assert!(!failed.succeeded);
    assert_eq!(
        shelf.objects[0].position,
        Point2::new(0.0, 0.1),
        "a failed pick leaves it"
    );
    let pushed = execute(&mut shelf, &action(MoveKind::Push, [0.3, 0.1]), &identity);
    assert!(!pushed.succeeded);
    let x = shelf.objects[0].position.x;
    // The box's side (x + 0.03) stops at the cylinder's (0.2 - 0.03), within one step.
    assert!(x > 0.135 && x <= 0.14, "stopped at {x}");
    let reached = pushed.reached.unwrap();
    assert!((reached.position[0] - x).abs() < 1e-5);
    let free = execute(
        &mut shelf,
        &action(MoveKind::PickAndPlace, [-0.2, 0.2]),
        &identity,
    );
    assert_eq!(free.object, None, "nothing stands at the old place any more");
}

/// The studies' camera, in front of a drawn shelf of `objects` objects (and the hidden
/// target) laid out by `seed`, with the spec it was drawn from.
fn drawn_shelf(objects: usize, seed: u64) -> (SimCamera, SceneSpec, SimShelf) {
    let camera = SimCamera::in_front(0.55, 0.35, 25.0);
    let spec = SceneSpec {
        objects,
        ..SceneSpec::default()
    };
    let shelf = hidden_scene(&spec, &camera, seed).expect("the scene draws");
    (camera, spec, shelf)
}

/// The decoded cloud of `rendered` and the perception settings a robot would send with
/// it: the shelf's workspace and the camera pose.
fn cloud_and_config(
    camera: &SimCamera,
    shelf: &SimShelf,
    rendered: &Rendered,
) -> (
    crate::perception::CameraCloud,
    crate::perception::PerceptionConfig,
) {
    use crate::perception::{PerceptionConfig, Workspace, decode};
    let ws = workspace(shelf);
    let config = PerceptionConfig {
        workspace: Workspace::Box {
            min: crate::math::Point3::from(ws.min),
            max: crate::math::Point3::from(ws.max),
        },
        world_from_camera: Some(camera.world_from_camera),
        ..PerceptionConfig::default()
    };
    (
        decode(raw_cloud(&rendered.cloud), 5_000_000).expect("the cloud decodes"),
        config,
    )
}

/// With the camera pose known, a shelf whose board is mostly hidden by eight objects is
/// still found level (before, a plane tilted 36° through the board's strips and the
/// objects' feet won, and every box came out sheared: too deep and too low), and each
/// object's box matches the true one.
#[test]
fn issue_7_a_cluttered_shelf_is_perceived_level_and_true_to_size() {
    use crate::perception::perceive_decoded;
    let (camera, _, shelf) = drawn_shelf(8, 1080067);
    let rendered = camera.render(&shelf, 1080068);
    let (cloud, config) = cloud_and_config(&camera, &shelf, &rendered);
    let perception = perceive_decoded(&cloud, &config).expect("perception");
    let up = camera.world_from_camera.rotation * perception.support.normal;
    assert!(
        up.z > 0.9998,
        "support normal in the world {up:?} (more than 1° off)"
    );
    let world_from_support = camera.world_from_camera * perception.frame.support_from_camera.inverse();
    let mut matched = 0;
    for o in shelf.objects.iter().filter(|o| !o.is_target) {
        let Some(seen) = perception.objects.iter().find(|p| p.colour == Some(o.colour)) else {
            continue; // hidden behind others
        };
        let centre = world_from_support * seen.center;
        let off = (centre.xy() - o.position).norm();
        assert!(off < 0.03, "{:?}: centre {off:.3} m off", o.colour);
        let dh = (seen.size.z - o.solid.height()).abs();
        assert!(
            dh < 0.02,
            "{:?}: height {:.3} vs {:.3}",
            o.colour,
            seen.size.z,
            o.solid.height()
        );
        matched += 1;
    }
    assert!(matched >= 6, "only {matched} objects matched by colour");
}

/// Demo seed 4: a box placed 1 cm behind the target; in the image the target's top edge
/// and that box are a few millimetres apart, within the clustering tolerance, and came out
/// as one mixed-colour box. Their colours now keep them apart.
#[test]
fn issue_7_a_target_1_cm_in_front_of_another_box_is_its_own_cluster() {
    use crate::perception::{PerceptionConfig, perceive_decoded};
    let camera = SimCamera::in_front(0.55, 0.35, 25.0);
    let block = |y: f32, size: [f32; 3], colour: [u8; 3], is_target: bool| SimObject {
        solid: Solid::Box(Vector3::from(size)),
        position: Point2::new(0.0, y),
        yaw: 0.0,
        colour,
        is_target,
    };
    let shelf = SimShelf {
        size: ShelfSize::default(),
        objects: vec![
            block(0.2, [0.04, 0.04, 0.1], [220, 30, 30], true),
            // 1 cm behind the target's back face, taller, wider.
            block(0.2 + 0.02 + 0.01 + 0.03, [0.08, 0.06, 0.2], [90, 200, 200], false),
        ],
    };
    let rendered = camera.render(&shelf, 7);
    assert!(rendered.pixels_of(0) > 500, "the target is in view");
    let (cloud, config) = cloud_and_config(&camera, &shelf, &rendered);
    let objects = perceive_decoded(&cloud, &config).expect("perception").objects;
    let red = objects
        .iter()
        .filter(|o| o.colour.is_some_and(|c| c[0] > 180 && c[1] < 90))
        .count();
    assert_eq!(objects.len(), 2, "{objects:?}");
    assert_eq!(red, 1, "the target is one box of its own colour: {objects:?}");
    let merged = PerceptionConfig {
        colour_break: None,
        ..config
    };
    let without = perceive_decoded(&cloud, &merged).expect("perception").objects;
    assert_eq!(
        without.len(),
        1,
        "without the colour test they merge (this scene checks it)"
    );
}

/// Sim-study seed 1070074 (7 objects): from the second cloud on, perception sees two boxes
/// standing close together as one, and pushing that box to the side stops after 30 mm
/// against the hidden one. The daemon had learnt nothing from the stopped push and planned
/// it again in every later iteration (17 failed pushes); it now remembers it and plans
/// something else.
#[test]
fn issue_7_a_push_that_stopped_short_is_not_planned_again() {
    use rummage_schemas::bus::PlanRequest;
    let seed = 1070074;
    let (camera, spec, shelf) = drawn_shelf(7, seed);
    // The demo's request (`rummage demo --seed 1070074 --objects 7`), with a deadline no
    // debug build reaches.
    let mut request = PlanRequest::for_target(spec.target_size.into());
    request.target.colour = Some(spec.target_colour);
    request.seed = seed;
    request.deadline_ms = 600_000;
    let mut episode = Episode {
        shelf,
        config: EpisodeConfig {
            camera,
            request,
            max_iterations: 3,
            seed,
        },
    };
    let mut executed = Vec::new();
    let end = episode
        .run(&mut InProcessPlanner::like_the_daemon(), |log| {
            executed.push(log.executed.clone())
        })
        .expect("the loop runs");
    assert!(
        executed
            .get(1)
            .is_some_and(|e| e.iter().any(|(kind, ok, _)| *kind == MoveKind::Push && !ok)),
        "the scene still has the push that stops short: {executed:?}"
    );
    assert_eq!(end.failed_actions, 1, "{executed:?}");
}

/// How a run ended is an enum (issue 15: states are enums, not strings), named in the JSON
/// lines as before: found first, then a target in view but not matched, then the last
/// plan's status, a run still planning having run out of iterations.
#[test]
fn issue_15_a_runs_outcome_is_typed_and_named_as_before() {
    use rummage_schemas::plan::PlanStatus;
    use rummage_schemas::study::SimOutcome;
    let end = |found: bool, status: Option<PlanStatus>, target_pixels: usize| EpisodeEnd {
        found,
        status,
        actions: 2,
        iterations: 3,
        explored_fraction: 0.5,
        plan_ms: vec![1.0],
        failed_actions: 0,
        target_pixels,
    };
    let cases = [
        (
            end(true, Some(PlanStatus::TargetVisible), 900),
            SimOutcome::Found,
            "found",
        ),
        (
            end(
                false,
                Some(PlanStatus::Planned),
                super::episode::RECOGNISABLE_PIXELS,
            ),
            SimOutcome::NotRecognised,
            "not_recognised",
        ),
        (
            end(false, Some(PlanStatus::Planned), 10),
            SimOutcome::Iterations,
            "iterations",
        ),
        (end(false, None, 0), SimOutcome::Iterations, "iterations"),
        (
            end(false, Some(PlanStatus::Explored), 0),
            SimOutcome::Explored,
            "explored",
        ),
        (
            end(false, Some(PlanStatus::NoMovesLeft), 0),
            SimOutcome::NoMovesLeft,
            "no_moves_left",
        ),
        (
            end(false, Some(PlanStatus::NoInformativePlan), 0),
            SimOutcome::NoInformativePlan,
            "no_informative_plan",
        ),
    ];
    for (end, outcome, name) in cases {
        assert_eq!(end.outcome(), outcome, "{end:?}");
        assert_eq!(outcome.as_str(), name);
        assert_eq!(
            serde_json::to_string(&outcome).expect("encodes"),
            format!("\"{name}\"")
        );
    }
}

/// A fixed camera's next cloud (one object moved) refines the support and the walls of
/// its last cloud instead of searching them: the planes and the objects come out as the
/// search finds them, within a millimetre. Another camera's cloud given those planes
/// searches, and perceives exactly what it perceives without them.
#[test]
fn issue_19_a_fixed_cameras_next_cloud_refines_its_last_support_and_walls() {
    use crate::perception::{Plane, perceive_decoded, perceive_tracked};
    let (camera, _, shelf) = drawn_shelf(5, 1050031);
    let mut moved = shelf.clone();
    let (i, to) = (0..shelf.objects.len())
        .filter(|&i| !shelf.objects[i].is_target)
        .flat_map(|i| [0.15, -0.15].map(|dx| (i, shelf.objects[i].position + Vector3::x().xy() * dx)))
        .find(|&(i, to)| shelf.is_free(i, to, shelf.objects[i].yaw, 0.01))
        .expect("an object can move 15 cm sideways");
    moved.objects[i].position = to;
    let first = camera.render(&shelf, 1);
    let (cloud, config) = cloud_and_config(&camera, &shelf, &first);
    let last = perceive_decoded(&cloud, &config).expect("perception");
    assert!(!last.tracked);
    assert!(!last.walls.is_empty(), "the shelf's walls are seen");

    let next = camera.render(&moved, 2);
    let (cloud, config) = cloud_and_config(&camera, &moved, &next);
    let tracked = perceive_tracked(&cloud, &config, Some(&last.tracks)).expect("perception");
    let searched = perceive_decoded(&cloud, &config).expect("perception");
    assert!(tracked.tracked, "the support and the walls still hold");
    let close = |a: &Plane, b: &Plane| {
        let angle = a.normal.angle(&b.normal).to_degrees();
        let offset = (a.offset - b.offset).abs();
        assert!(
            angle < 0.2 && offset < 0.001,
            "planes {angle}° and {offset} m apart"
        );
    };
    close(&tracked.support, &searched.support);
    assert_eq!(tracked.walls.len(), searched.walls.len());
    for (a, b) in tracked.walls.iter().zip(&searched.walls) {
        close(a, b);
    }
    assert_eq!(tracked.objects.len(), searched.objects.len());
    for (a, b) in tracked.objects.iter().zip(&searched.objects) {
        assert!((a.center - b.center).norm() < 0.001, "{a:?} against {b:?}");
    }

    // Another camera: the last planes do not hold, and the search runs as without them.
    let other = SimCamera::in_front(0.7, 0.45, 35.0);
    let seen = other.render(&moved, 3);
    let (cloud, config) = cloud_and_config(&other, &moved, &seen);
    let given = perceive_tracked(&cloud, &config, Some(&last.tracks)).expect("perception");
    let without = perceive_decoded(&cloud, &config).expect("perception");
    assert!(!given.tracked);
    assert_eq!(
        (&given.support, &given.walls, &given.objects),
        (&without.support, &without.walls, &without.objects)
    );
}
