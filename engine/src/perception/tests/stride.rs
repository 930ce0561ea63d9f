//! Issue 19: perception on every other pixel of every other row sees the objects, walls and
//! relations it sees on every pixel, its boxes within a centimetre or so.

use super::parts::{
    GREY_BLUE, above_left, low_front_tall_back, objects_at_stride, shelf_height, two_boxes_3_5_cm_apart,
};
use super::pipeline::shelf_with_walls;
use crate::math::Point3;
use crate::perception::{
    CameraCloud, ObjectBox, Perception, PerceptionConfig, decode, decode_strided, perceive, perceive_decoded,
};
use crate::testing::scene::{Solid, block, board, camera, render};

/// Perception of `scene` seen from `pose` at `stride`.
fn perceived(scene: &[Solid], pose: &crate::math::Isometry3, stride: usize) -> Perception {
    let cloud = render(scene, pose, 640, 480, true, 5);
    let config = PerceptionConfig {
        world_from_camera: Some(*pose),
        pixel_stride: stride,
        ..PerceptionConfig::default()
    };
    perceive(&cloud, &config).expect("perception")
}

/// The same objects, in the same order, with the same relations, their boxes close.
fn assert_alike(full: &[ObjectBox], strided: &[ObjectBox]) {
    assert_eq!(full.len(), strided.len(), "{full:#?}\n{strided:#?}");
    for (a, b) in full.iter().zip(strided) {
        assert!((a.center - b.center).norm() < 0.01, "{a:?}\n{b:?}");
        assert!((a.size - b.size).abs().max() < 0.015, "{a:?}\n{b:?}");
        // Counted at the camera's resolution: each pixel seen stands for four.
        let ratio = b.points as f64 / a.points as f64;
        assert!((0.9..1.1).contains(&ratio), "{ratio}: {a:?}\n{b:?}");
        assert_eq!(b.points as u32, b.colours.total(), "{b:?}");
        assert_eq!(
            (&a.occluded_by, a.graspable, a.movable, a.depth_extended),
            (&b.occluded_by, b.graspable, b.movable, b.depth_extended),
            "{a:?}\n{b:?}"
        );
    }
}

#[test]
fn issue_19_perception_at_pixel_stride_2_sees_what_it_sees_on_every_pixel() {
    // A shelf with its back and side walls and two blocks; then a box hidden behind a box.
    let shelf = perceived(
        &shelf_with_walls(),
        &camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0),
        1,
    );
    let behind = [
        board(1.0, 0.8),
        block(-0.07, 0.2, 0.08, 0.08, 0.2, [255, 0, 0]),
        block(0.03, 0.45, 0.22, 0.12, 0.12, [0, 0, 255]),
    ];
    let low = camera(Point3::new(0.0, -0.5, 0.12), 2.0, 0.0);
    let hidden = perceived(&behind, &low, 1);
    assert!(!shelf.walls.is_empty() && shelf.objects.len() == 2);
    assert_eq!(
        hidden
            .objects
            .iter()
            .filter(|o| !o.occluded_by.is_empty())
            .count(),
        1
    );
    for (full, scene, pose) in [
        (
            &shelf,
            &shelf_with_walls()[..],
            camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0),
        ),
        (&hidden, &behind[..], low),
    ] {
        let strided = perceived(scene, &pose, 2);
        assert_eq!(full.walls.len(), strided.walls.len(), "{:?}", strided.walls);
        assert!(full.support.normal.angle(&strided.support.normal).to_degrees() < 0.5);
        assert!((full.support.offset - strided.support.offset).abs() < 0.003);
        // A quarter of the pixels: the counts follow.
        let quarter = full.workspace_points as f64 / strided.workspace_points as f64;
        assert!((3.8..4.2).contains(&quarter), "{quarter}");
        assert_eq!(full.total_points, strided.total_points, "the cloud's own count");
        assert_alike(&full.objects, &strided.objects);
    }
}

#[test]
fn issue_19_at_pixel_stride_2_close_objects_stay_apart_and_parts_join() {
    let two = two_boxes_3_5_cm_apart();
    for colour in [true, false] {
        assert_eq!(
            objects_at_stride(above_left(), &two, colour, 2).len(),
            2,
            "colour {colour}"
        );
    }
    let l_shape = objects_at_stride(shelf_height(), &low_front_tall_back(GREY_BLUE), true, 2);
    assert_eq!(l_shape.len(), 1, "{l_shape:#?}");
    assert!((l_shape[0].size.z - 0.26).abs() < 0.02, "{:?}", l_shape[0]);
    let target = objects_at_stride(shelf_height(), &low_front_tall_back([220, 30, 30]), true, 2);
    assert_eq!(target.len(), 2, "{target:#?}");
}

#[test]
fn a_strided_cloud_keeps_every_stride_th_pixel_of_every_stride_th_row() {
    let (width, height) = (5, 3);
    let points: Vec<Point3> = (0..width * height)
        .map(|i| {
            if i == 12 {
                Point3::new(f32::NAN, f32::NAN, f32::NAN)
            } else {
                Point3::new(i as f32, 0.0, 1.0)
            }
        })
        .collect();
    let cloud = CameraCloud {
        width,
        height,
        colours: Some((0..width * height).map(|i| [i as u8, 0, 0]).collect()),
        valid: width * height - 1,
        points,
    };
    let strided = cloud.strided(2);
    assert_eq!((strided.width, strided.height), (3, 2));
    let kept = [0, 2, 4, 10, 12, 14];
    let x: Vec<Option<f32>> = strided
        .points
        .iter()
        .map(|p| p.x.is_finite().then_some(p.x))
        .collect();
    assert_eq!(x, kept.map(|i| (i != 12).then_some(i as f32)));
    let colours: Vec<u8> = strided.colours.as_ref().unwrap().iter().map(|c| c[0]).collect();
    assert_eq!(colours, kept.map(|i| i as u8));
    assert_eq!(strided.valid, 5, "pixel 12 is NaN");
    assert!(matches!(cloud.strided(1), std::borrow::Cow::Borrowed(_)));
    let row = CameraCloud {
        width: 15,
        height: 1,
        ..cloud.clone()
    };
    assert!(
        matches!(row.strided(2), std::borrow::Cow::Borrowed(_)),
        "unorganized: whole"
    );
}

#[test]
fn a_configuration_at_a_stride_counts_pixels_of_that_stride() {
    let full = PerceptionConfig::default();
    assert_eq!(full.at_stride(), full);
    let config = PerceptionConfig {
        pixel_stride: 2,
        ..full.clone()
    }
    .at_stride();
    assert_eq!(
        (
            config.min_cluster_points,
            config.wall_min_points,
            config.plane.min_inliers,
            config.pixel_radius,
            config.pixel_stride
        ),
        (
            full.min_cluster_points / 4,
            full.wall_min_points / 4,
            full.plane.min_inliers / 4,
            1,
            1
        )
    );
    assert_eq!(config.max_cluster_points, full.max_cluster_points / 4);
}

#[test]
fn issue_19_a_strided_decode_keeps_the_pixels_a_strided_cloud_keeps() {
    let pose = camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0);
    // Sizes that do not divide by the strides.
    let raw = render(&shelf_with_walls(), &pose, 101, 77, true, 5);
    let full = decode(&raw, 1_000_000).expect("decoded");
    for stride in [1, 2, 3, 8] {
        let strided = decode_strided(&raw, 1_000_000, stride).expect("decoded");
        let kept = full.strided(stride);
        assert_eq!(
            (strided.width, strided.height, strided.valid, &strided.colours),
            (kept.width, kept.height, kept.valid, &kept.colours),
            "stride {stride}"
        );
        let same = |a: &Point3, b: &Point3| a == b || (a.x.is_nan() && b.x.is_nan());
        assert!(
            strided.points.iter().zip(&kept.points).all(|(a, b)| same(a, b)),
            "stride {stride}"
        );
    }
}

#[test]
fn issue_19_perception_from_bytes_and_from_decoded_points_agree_at_a_stride() {
    // `perceive` decodes only the strided pixels; `perceive_decoded` strides the whole
    // cloud's points: the same perception.
    let pose = camera(Point3::new(0.0, -0.35, 0.2), 12.0, 0.0);
    let raw = render(&shelf_with_walls(), &pose, 640, 480, true, 5);
    let config = PerceptionConfig {
        world_from_camera: Some(pose),
        pixel_stride: 2,
        ..PerceptionConfig::default()
    };
    let untimed = |mut p: Perception| {
        p.timings = Default::default();
        p
    };
    let from_bytes = untimed(perceive(&raw, &config).expect("perceived"));
    let decoded = decode(&raw, 1_000_000).expect("decoded");
    let from_points = untimed(perceive_decoded(&decoded, &config).expect("perceived"));
    assert!(from_bytes == from_points, "{from_bytes:#?}\n{from_points:#?}");
    assert_eq!(from_bytes.total_points, 640 * 480);
}
