//! A later cloud of a fixed camera integrated by tiles (issue 19) leaves the world model
//! exactly as integrating it in full does: when an object moved, and when a reported move
//! did not happen.

use crate::math::{Isometry3, Point2, Point3};
use crate::perception::{Intrinsics, XyzRgbCloud};
use crate::testing::scene::{Solid, block, board, camera, render};

use super::{Integrated, ObjectMove, Observation, ObservationLimits, Scene};

const W: u32 = 320;
const H: u32 = 240;

fn pinhole() -> Intrinsics {
    let f = 0.82 * W as f32;
    Intrinsics {
        width: W as usize,
        height: H as usize,
        fx: f,
        fy: f,
        cx: W as f32 / 2.0 - 0.5,
        cy: H as f32 / 2.0 - 0.5,
    }
}

fn pose() -> Isometry3 {
    camera(Point3::new(0.0, -0.5, 0.45), 30.0, 0.0)
}

fn shelf(left_x: f32) -> Vec<Solid> {
    vec![
        board(1.2, 1.2),
        block(left_x, 0.3, 0.06, 0.06, 0.12, [255, 0, 0]),
        block(0.15, 0.3, 0.06, 0.06, 0.12, [0, 255, 0]),
    ]
}

fn observe(scene: &mut Scene, cloud: &XyzRgbCloud, sequence: u64, incremental: bool) {
    observe_from(scene, cloud, &pose(), sequence, incremental);
}

fn observe_from(
    scene: &mut Scene,
    cloud: &XyzRgbCloud,
    world_from_camera: &Isometry3,
    sequence: u64,
    incremental: bool,
) -> Integrated {
    let obs = Observation {
        sequence,
        sequence_rule: Default::default(),
        cloud: cloud.raw(),
        world_from_camera: Some(*world_from_camera),
        intrinsics: Some(pinhole()),
        workspace: None,
    };
    let limits = ObservationLimits {
        incremental,
        ..ObservationLimits::default()
    };
    scene.observe(&obs, &limits).unwrap()
}

/// Only the same camera's next cloud refines the planes of its last one: a cloud from
/// another pose searches them (and its own next cloud then tracks those), and so does every
/// cloud when later clouds are integrated in full.
#[test]
fn issue_19_only_the_same_cameras_next_cloud_tracks_its_planes() {
    let other = camera(Point3::new(0.05, -0.55, 0.5), 35.0, 0.0);
    let (near, far) = (shelf(-0.15), shelf(-0.3));
    let mut scene = Scene::default();
    let tracked =
        |scene: &mut Scene, solids: &[Solid], pose: &Isometry3, sequence: u64, incremental: bool| {
            let cloud = render(solids, pose, W, H, false, sequence);
            observe_from(scene, &cloud, pose, sequence, incremental).planes_tracked
        };
    assert!(
        !tracked(&mut scene, &near, &pose(), 1, true),
        "a first cloud searches"
    );
    assert!(
        tracked(&mut scene, &far, &pose(), 2, true),
        "the same camera, an object moved"
    );
    assert!(!tracked(&mut scene, &far, &other, 3, true), "another pose");
    assert!(
        tracked(&mut scene, &near, &other, 4, true),
        "that camera's next cloud"
    );
    assert!(
        !tracked(&mut scene, &far, &other, 5, false),
        "later clouds in full"
    );
}

/// Voxels whose state differs between the two scenes' models (the same bounds).
fn differing(a: &Scene, b: &Scene) -> usize {
    let (a, b) = (&a.mapped().unwrap().world, &b.mapped().unwrap().world);
    assert_eq!(a.dims(), b.dims());
    let [nx, ny, nz] = a.dims();
    let mut n = 0;
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                n += usize::from(a.state([x, y, z]) != b.state([x, y, z]));
            }
        }
    }
    n
}

#[test]
fn issue_19_an_object_moved_integrates_the_same_by_tiles_as_in_full() {
    let (first, second) = (
        render(&shelf(-0.15), &pose(), W, H, false, 1),
        render(&shelf(-0.3), &pose(), W, H, false, 2),
    );
    let (mut tiles, mut full) = (Scene::default(), Scene::default());
    for (scene, incremental) in [(&mut tiles, true), (&mut full, false)] {
        observe(scene, &first, 1, incremental);
        observe(scene, &second, 2, incremental);
    }
    assert_eq!(differing(&tiles, &full), 0);
    // The same cloud again changes nothing either way.
    observe(&mut tiles, &second, 3, true);
    assert_eq!(differing(&tiles, &full), 0);
    // The object moving back and forth: later clouds reuse where the bricks fell in the
    // image for the clouds before, and still integrate as in full.
    for (sequence, cloud) in [(4, &first), (5, &second), (6, &first)] {
        observe(&mut tiles, cloud, sequence, true);
        observe(&mut full, cloud, sequence, false);
        assert_eq!(differing(&tiles, &full), 0, "cloud {sequence}");
    }
}

/// Reports that the scene's first object was moved 20 cm to the left.
fn report_first_object_moved_aside(scene: &mut Scene) {
    let first = &scene.mapped().unwrap().objects[0];
    let (object, at) = (first.id, first.center.xy());
    let to = Point2::new(at.x - 0.2, at.y);
    scene
        .apply_moves(&[ObjectMove { object, to, yaw: 0.0 }], Vec::new())
        .unwrap();
}

#[test]
fn issue_19_a_reported_move_that_did_not_happen_is_undone_by_tiles_as_in_full() {
    let cloud = render(&shelf(-0.15), &pose(), W, H, false, 1);
    let (mut tiles, mut full) = (Scene::default(), Scene::default());
    for (scene, incremental) in [(&mut tiles, true), (&mut full, false)] {
        observe(scene, &cloud, 1, incremental);
        // The report says the object went 20 cm to the side; the next cloud shows it
        // where it was (the same depth image): its old box must be occupied again.
        report_first_object_moved_aside(scene);
        observe(scene, &cloud, 2, incremental);
    }
    assert_eq!(differing(&tiles, &full), 0);
    // Without the move's tiles the depth alone says nothing changed: the freed box would
    // stay free, and the models would differ.
    let mut forgetful = Scene::default();
    observe(&mut forgetful, &cloud, 1, true);
    report_first_object_moved_aside(&mut forgetful);
    forgetful.moved.clear();
    observe(&mut forgetful, &cloud, 2, true);
    assert!(differing(&forgetful, &full) > 0);
}

/// A later cloud that perception refuses (here no support: the objects alone) leaves the
/// scene as it was, though its integration runs beside its perception: the world model,
/// the moves reported since, and what the next cloud integrates.
#[test]
fn issue_19_a_later_cloud_perception_refuses_changes_nothing() {
    let (first, second) = (
        render(&shelf(-0.15), &pose(), W, H, false, 1),
        render(&shelf(-0.3), &pose(), W, H, false, 3),
    );
    let no_support = render(&shelf(-0.3)[1..], &pose(), W, H, false, 2);
    let mut scene = Scene::default();
    observe(&mut scene, &first, 1, true);
    report_first_object_moved_aside(&mut scene);
    let before = scene.clone();
    let obs = Observation {
        sequence: 2,
        sequence_rule: Default::default(),
        cloud: no_support.raw(),
        world_from_camera: Some(pose()),
        intrinsics: Some(pinhole()),
        workspace: None,
    };
    assert!(matches!(
        scene.observe(&obs, &ObservationLimits::default()),
        Err(super::SceneError::Perception(_))
    ));
    assert_eq!(differing(&scene, &before), 0);
    assert_eq!(scene.observations(), 1);
    assert_eq!(scene.last_sequence(), Some(1));
    assert_eq!(scene.moved, before.moved);
    assert!(!scene.moved.is_empty());
    let mut unrefused = before;
    observe(&mut scene, &second, 3, true);
    observe(&mut unrefused, &second, 3, true);
    assert_eq!(differing(&scene, &unrefused), 0);
}

#[test]
fn issue_16_the_prior_of_unseen_objects_is_learnt_from_an_object_that_came_out_of_hiding() {
    use crate::planner::shelf::{DensityPrior, ShelfParams, TargetSpec};
    use crate::planner::{SearchLimits, Strategy};
    let hidden = block(0.0, 0.45, 0.08, 0.08, 0.1, [0, 0, 255]);
    let before = vec![
        board(1.2, 1.2),
        block(0.0, 0.25, 0.24, 0.1, 0.3, [255, 0, 0]),
        hidden,
    ];
    let after = vec![
        board(1.2, 1.2),
        block(-0.4, 0.25, 0.24, 0.1, 0.3, [255, 0, 0]),
        hidden,
    ];
    let mut scene = Scene::default();
    observe(&mut scene, &render(&before, &pose(), W, H, false, 1), 1, true);
    let job = |scene: &Scene, density| {
        let target = crate::math::Vector3::new(0.04, 0.04, 0.1);
        let settings = super::PlanSettings {
            params: ShelfParams::default(),
            density,
            target: TargetSpec::of_size(target),
            strategy: Strategy::GREEDY,
            limits: SearchLimits::default(),
        };
        scene
            .plan_job(settings)
            .unwrap()
            .settings
            .params
            .hidden_density_per_m
    };
    assert_eq!(
        scene.mapped().unwrap().objects.len(),
        1,
        "the small box is hidden"
    );
    assert_eq!(
        job(&scene, DensityPrior::Learnt),
        0.0,
        "nothing came out of hiding yet"
    );
    observe(&mut scene, &render(&after, &pose(), W, H, false, 2), 2, true);
    let evidence = scene.density_evidence().unwrap();
    assert_eq!(evidence.new_objects(), 1);
    assert!(evidence.revealed_m2() > 0.01, "{evidence:?}");
    let learnt = job(&scene, DensityPrior::Learnt);
    let expected = evidence.per_m2() * (0.5 * (0.24 + 0.1 + 0.08 + 0.08) / 2.0 + 0.04);
    assert!(
        (learnt - expected).abs() < 0.2 * expected,
        "{learnt} vs {expected}"
    );
    assert_eq!(
        job(&scene, DensityPrior::Fixed(3.0)),
        3.0,
        "a fixed prior is kept"
    );
}
