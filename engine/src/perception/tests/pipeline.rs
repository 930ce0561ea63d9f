//! Known-answer tests of every perception step on rendered scenes (issue 3).

use crate::math::{Point3, Vector3};
use crate::perception::{
    PerceptionConfig, PerceptionError, SupportFrame, Workspace, decode, min_area_rectangle, perceive,
    perceive_tracked,
};
use crate::testing::scene::{Solid, block, board, camera, render};

fn config_with_pose(pose: &crate::math::Isometry3) -> PerceptionConfig {
    PerceptionConfig {
        world_from_camera: Some(*pose),
        ..PerceptionConfig::default()
    }
}

#[test]
fn support_planes_at_several_tilts_with_noise() {
    for (pitch, roll) in [(10.0, 0.0), (25.0, 8.0), (40.0, -12.0)] {
        let pose = camera(Point3::new(0.0, -0.5, 0.45), pitch, roll);
        // The block 0.8 m ahead of the camera stays in view at every pitch.
        let scene = [board(1.2, 1.2), block(0.0, 0.3, 0.06, 0.06, 0.12, [255, 0, 0])];
        let cloud = render(&scene, &pose, 640, 480, true, 7);
        let p = perceive(&cloud, &PerceptionConfig::default()).unwrap();
        // The true support normal (world +z) in the camera frame.
        let want = pose.inverse_transform_vector(&Vector3::z());
        let angle = p.support.normal.angle(&want).to_degrees();
        assert!(angle < 1.0, "pitch {pitch}: normal off by {angle:.2}°");
        assert!(
            (p.support.offset - 0.45).abs() < 0.005,
            "height {}",
            p.support.offset
        );
        assert_eq!(p.objects.len(), 1, "pitch {pitch}: {:?}", p.objects);
        let o = &p.objects[0];
        // Support frame: origin under the camera, y along the view: the block sits 0.8 m
        // ahead (0.3 - (-0.5)), on the camera's line.
        assert!(
            (o.center.y - 0.8).abs() < 0.02 && o.center.x.abs() < 0.02,
            "{:?}",
            o.center
        );
        assert!((o.size.z - 0.12).abs() < 0.015, "height {}", o.size.z);
        assert!(o.graspable);
    }
}

/// A shelf board 0.8 x 0.4 m with a back wall 0.8 x 0.5 m and side walls, two blocks on it.
pub(super) fn shelf_with_walls() -> [Solid; 6] {
    [
        board(0.8, 0.4),
        Solid {
            min: Point3::new(-0.4, 0.4, 0.0),
            max: Point3::new(0.4, 0.42, 0.5),
            rgb: [90, 90, 200],
        },
        Solid {
            min: Point3::new(-0.42, 0.0, 0.0),
            max: Point3::new(-0.4, 0.42, 0.5),
            rgb: [90, 200, 90],
        },
        Solid {
            min: Point3::new(0.4, 0.0, 0.0),
            max: Point3::new(0.42, 0.42, 0.5),
            rgb: [90, 200, 90],
        },
        block(-0.1, 0.15, 0.07, 0.07, 0.15, [255, 0, 0]),
        block(0.15, 0.25, 0.06, 0.06, 0.1, [0, 255, 0]),
    ]
}

#[test]
fn a_wall_larger_than_the_support_is_not_taken_for_it() {
    // The camera stands close and low, so the back wall fills more of the image than the
    // board.
    let scene = shelf_with_walls();
    let pose = camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0);
    let cloud = render(&scene, &pose, 640, 480, true, 3);
    let decoded = decode(&cloud, 1_000_000).unwrap();
    let wall_pixels = decoded.points.iter().filter(|p| p.z.is_finite()).count();
    let p = perceive(&cloud, &config_with_pose(&pose)).unwrap();
    assert!(
        p.support_inliers * 2 < wall_pixels,
        "the walls dominate the image"
    );
    let up = pose.inverse_transform_vector(&Vector3::z());
    assert!(
        p.support.normal.angle(&up).to_degrees() < 1.0,
        "support is the board"
    );
    assert!(!p.walls.is_empty(), "the back wall is found");
    assert_eq!(p.objects.len(), 2, "{:#?}", p.objects);
    let frame = SupportFrame::new(&p.support);
    let camera_in_support = frame.camera_in_support();
    assert!((camera_in_support.z - 0.2).abs() < 0.005);
    // Left to right: the red block, then the green one (support y = world y + 0.35).
    assert!((p.objects[0].center.x + 0.1).abs() < 0.02 && (p.objects[0].center.y - 0.5).abs() < 0.03);
    assert!((p.objects[1].center.x - 0.15).abs() < 0.02);
}

#[test]
fn a_box_behind_a_box_is_occluded_and_only_its_front_is_seen() {
    // A tall box in front hides most of a wider one behind it; the camera is low, so the
    // back box shows a front face only (depth extension), and is not movable.
    let scene = [
        board(1.0, 0.8),
        block(-0.07, 0.2, 0.08, 0.08, 0.2, [255, 0, 0]),
        block(0.03, 0.45, 0.22, 0.12, 0.12, [0, 0, 255]),
    ];
    let pose = camera(Point3::new(0.0, -0.5, 0.12), 2.0, 0.0);
    let cloud = render(&scene, &pose, 640, 480, false, 1);
    let p = perceive(&cloud, &config_with_pose(&pose)).unwrap();
    assert_eq!(p.objects.len(), 2, "{:#?}", p.objects);
    let (front, back) = if p.objects[0].center.y < p.objects[1].center.y {
        (&p.objects[0], &p.objects[1])
    } else {
        (&p.objects[1], &p.objects[0])
    };
    assert_eq!(back.occluded_by, vec![front.id]);
    assert!(front.occluded_by.is_empty() && front.movable && front.graspable);
    assert!(!back.movable, "partially occluded objects are not movable");
    assert!(
        back.depth_extended,
        "only the front face of the back box is seen: {back:?}"
    );
    assert!(
        back.size.x > 0.12 && back.size.x < 0.22,
        "the seen part of its width {back:?}"
    );
    assert!(!back.graspable, "0.22 m wide, depth unknown: push only");
}

#[test]
fn a_box_resting_on_a_hidden_one_is_extended_to_the_support() {
    // A small box on top of a box that a tall front box hides entirely from the camera.
    let scene = [
        board(1.0, 0.8),
        block(0.0, 0.15, 0.3, 0.05, 0.16, [255, 0, 0]),
        block(0.0, 0.4, 0.12, 0.12, 0.12, [0, 0, 255]),
        Solid {
            min: Point3::new(-0.04, 0.36, 0.12),
            max: Point3::new(0.04, 0.44, 0.22),
            rgb: [0, 255, 0],
        },
    ];
    let pose = camera(Point3::new(0.0, -0.5, 0.2), 5.0, 0.0);
    let cloud = render(&scene, &pose, 640, 480, false, 1);
    let p = perceive(&cloud, &config_with_pose(&pose)).unwrap();
    let top = p
        .objects
        .iter()
        .find(|o| o.colour.is_some_and(|c| c[1] > 200))
        .unwrap_or_else(|| panic!("the green box is seen: {:#?}", p.objects));
    assert!(top.extended_to_support, "{top:?}");
    assert!(
        (top.size.z - 0.22).abs() < 0.015,
        "box reaches down to the support: {top:?}"
    );
    assert!((top.center.z - 0.11).abs() < 0.01);
}

#[test]
fn bad_clouds_are_typed_errors() {
    let pose = camera(Point3::new(0.0, -0.5, 0.45), 30.0, 0.0);
    let scene = [board(1.2, 1.2)];
    let good = render(&scene, &pose, 64, 48, false, 1);
    let config = PerceptionConfig::default();

    let mut short = good.raw();
    short.data = &good.data[..100];
    assert!(matches!(
        perceive(short, &config),
        Err(PerceptionError::MalformedCloud(_))
    ));

    let mut no_z = good.raw();
    no_z.fields.retain(|f| f.name != "z");
    assert!(matches!(
        perceive(no_z, &config),
        Err(PerceptionError::BadField { field: "z", .. })
    ));

    let mut bad_offset = good.raw();
    bad_offset.fields[2].offset = 100;
    assert!(matches!(
        perceive(bad_offset, &config),
        Err(PerceptionError::MalformedCloud(_))
    ));

    let empty = render(&[], &pose, 64, 48, false, 1);
    assert!(matches!(
        perceive(&empty, &config),
        Err(PerceptionError::NoValidPoints { total: 3072 })
    ));

    let capped = PerceptionConfig {
        max_points: 100,
        ..PerceptionConfig::default()
    };
    assert!(matches!(
        perceive(&good, &capped),
        Err(PerceptionError::TooManyPoints {
            points: 3072,
            cap: 100
        })
    ));

    let far = PerceptionConfig {
        workspace: Workspace::Auto { max_range: 0.1 },
        ..PerceptionConfig::default()
    };
    assert!(matches!(
        perceive(&good, &far),
        Err(PerceptionError::EmptyWorkspace { .. })
    ));

    // A wall only: nothing faces up.
    let wall = [Solid {
        min: Point3::new(-1.0, 0.5, -1.0),
        max: Point3::new(1.0, 0.52, 1.0),
        rgb: [1, 1, 1],
    }];
    let horizontal = camera(Point3::new(0.0, -0.5, 0.0), 0.0, 0.0);
    let cloud = render(&wall, &horizontal, 64, 48, false, 1);
    assert!(matches!(
        perceive(&cloud, &config),
        Err(PerceptionError::NoSupportPlane { .. })
    ));
}

#[test]
fn unorganized_clouds_cluster_through_the_voxel_grid() {
    let pose = camera(Point3::new(0.0, -0.5, 0.45), 30.0, 0.0);
    let scene = [
        board(1.2, 1.2),
        block(-0.15, 0.3, 0.06, 0.06, 0.12, [255, 0, 0]),
        block(0.15, 0.3, 0.06, 0.06, 0.12, [0, 255, 0]),
    ];
    let mut cloud = render(&scene, &pose, 640, 480, true, 2);
    // Flatten it: same points, no pixel grid.
    cloud.width *= cloud.height;
    cloud.height = 1;
    let p = perceive(&cloud, &config_with_pose(&pose)).unwrap();
    assert_eq!(p.objects.len(), 2, "{:#?}", p.objects);
    assert!(p.objects[0].center.x < p.objects[1].center.x);
}

#[test]
fn min_area_rectangle_of_a_seen_footprint() {
    let square: Vec<_> = (0..10)
        .flat_map(|i| (0..10).map(move |j| crate::math::Point2::new(i as f32 * 0.01, j as f32 * 0.01)))
        .collect();
    let r = min_area_rectangle(&square).unwrap();
    assert!((r.size.x - 0.09).abs() < 1e-4 && (r.size.y - 0.09).abs() < 1e-4);
}

#[test]
fn issue_19_perception_is_the_same_on_any_number_of_threads() {
    // The crop, the planes' passes and RANSAC's hypothesis scores run in parallel: what
    // perception finds must not depend on how many threads ran them. With the camera's pose
    // (a level support) and without (a general plane), searched and then tracked.
    let scene = shelf_with_walls();
    let pose = camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0);
    let cloud = decode(&render(&scene, &pose, 640, 480, true, 3), 1_000_000).unwrap();
    let run = |threads: usize, config: &PerceptionConfig| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let untimed = |mut p: crate::perception::Perception| {
                p.timings = Default::default();
                p
            };
            let searched = perceive_tracked(&cloud, config, None).unwrap();
            let tracked = perceive_tracked(&cloud, config, Some(&searched.tracks)).unwrap();
            assert!(tracked.tracked, "the same cloud again tracks its planes");
            (untimed(searched), untimed(tracked))
        })
    };
    for config in [config_with_pose(&pose), PerceptionConfig::default()] {
        let one = run(1, &config);
        assert!(
            !one.0.walls.is_empty() && one.0.objects.len() == 2,
            "{:#?}",
            one.0
        );
        for threads in [2, 3, 8] {
            assert!(run(threads, &config) == one, "{threads} threads");
        }
    }
}

#[test]
fn the_walls_take_their_points_out_of_those_above_the_support() {
    use crate::perception::support::{find_support, find_walls};
    let pose = camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0);
    let cloud = decode(&render(&shelf_with_walls(), &pose, 640, 480, true, 3), 1_000_000).unwrap();
    let config = config_with_pose(&pose);
    let points: Vec<Point3> = cloud.points.iter().filter(|p| p.z.is_finite()).copied().collect();
    let all: Vec<u32> = (0..points.len() as u32).collect();
    let up = pose.inverse_transform_vector(&Vector3::z());
    let mut support = find_support(&points, &all, &up, &config, None).unwrap();
    let before: Vec<(u32, Point3)> = support
        .above
        .iter()
        .copied()
        .zip(support.above_in_support.iter().copied())
        .collect();
    let (walls, tracked) = find_walls(&points, &mut support, &config, None);
    assert!(!tracked);
    assert!(walls.len() >= 2, "the back wall and a side: {}", walls.len());
    // What stays above: the points within twice the inlier threshold of no wall, in
    // order, each beside its coordinates.
    let reach = 2.0 * config.plane.threshold;
    let standing: Vec<(u32, Point3)> = before
        .iter()
        .copied()
        .filter(|b| {
            walls
                .iter()
                .all(|w| w.plane.distance(&points[b.0 as usize]).abs() >= reach)
        })
        .collect();
    assert!(!standing.is_empty() && standing.len() < before.len());
    assert_eq!(support.above, standing.iter().map(|s| s.0).collect::<Vec<_>>());
    assert_eq!(
        support.above_in_support,
        standing.iter().map(|s| s.1).collect::<Vec<_>>()
    );
}
