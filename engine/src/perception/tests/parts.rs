//! Issue 19: a part of one object that perception saw apart, and objects that stand close
//! and must stay apart. Rendered scenes, a camera left of the objects, above them or at a
//! shelf's height.

use crate::math::{Isometry3, Point3};
use crate::perception::{ObjectBox, PerceptionConfig, perceive};
use crate::testing::scene::{Solid, block, board, camera, render};

pub(super) const GREY_BLUE: [u8; 3] = [60, 90, 180];

/// The objects perception finds in `scene` seen from `pose`, with the colour test on or off.
fn objects_from(pose: Isometry3, scene: &[Solid], colour: bool) -> Vec<ObjectBox> {
    objects_at_stride(pose, scene, colour, 1)
}

/// [`objects_from`] on every `stride`-th pixel of every `stride`-th row.
pub(super) fn objects_at_stride(
    pose: Isometry3,
    scene: &[Solid],
    colour: bool,
    stride: usize,
) -> Vec<ObjectBox> {
    let cloud = render(scene, &pose, 640, 480, true, 11);
    let config = PerceptionConfig {
        world_from_camera: Some(pose),
        pixel_stride: stride,
        colour_break: if colour {
            PerceptionConfig::default().colour_break
        } else {
            None
        },
        ..PerceptionConfig::default()
    };
    perceive(&cloud, &config).expect("perception").objects
}

/// The objects perception finds in `scene`, with the colour test on or off.
fn objects(scene: &[Solid], colour: bool) -> Vec<ObjectBox> {
    objects_from(above_left(), scene, colour)
}

/// Left of the objects and above them: a far part's front face is seen beside the near
/// part's, the near part's right side is not.
pub(super) fn above_left() -> Isometry3 {
    camera(Point3::new(-0.12, -0.3, 0.42), 32.0, 0.0)
}

/// A box 3.5 cm behind another and to its right, same colour.
pub(super) fn two_boxes_3_5_cm_apart() -> [Solid; 3] {
    [
        board(1.0, 0.8),
        block(-0.03, 0.33, 0.06, 0.06, 0.18, GREY_BLUE),
        block(0.02, 0.36 + 0.035 + 0.04, 0.04, 0.08, 0.12, GREY_BLUE),
    ]
}

#[test]
fn issue_19_two_boxes_3_5_cm_apart_stay_two() {
    // Seen beside each other across a depth step: two objects.
    let scene = two_boxes_3_5_cm_apart();
    for colour in [true, false] {
        let found = objects(&scene, colour);
        assert_eq!(found.len(), 2, "colour test {colour}: {found:#?}");
    }
}

#[test]
fn issue_19_a_box_with_a_label_of_another_colour_is_one_object() {
    // A label across the whole front face, 6 cm high, in a colour the colour test breaks
    // at (their channels differ by 410 in all, above its 300): the face above it, the label
    // and the face below it are one box.
    let scene = [
        board(1.0, 0.8),
        block(0.0, 0.35, 0.08, 0.06, 0.2, GREY_BLUE),
        Solid {
            min: Point3::new(-0.04, 0.319, 0.06),
            max: Point3::new(0.04, 0.32, 0.12),
            rgb: [230, 40, 40],
        },
    ];
    let found = objects(&scene, true);
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!((found[0].size.z - 0.2).abs() < 0.02, "{:?}", found[0]);
}

#[test]
fn issue_19_a_box_seen_only_above_a_nearer_one_standing_against_it_stays_its_own() {
    // A narrow red box 1 cm behind a wide, short one: seen only above it, it does not reach
    // the support in view and meets it in the image without a depth step, but its footprint
    // lies behind the near box's, not on it (sim scene 1060059 with a hidden object lost its
    // target so, and two boxes so placed were one).
    let scene = [
        board(1.0, 0.8),
        block(0.0, 0.33, 0.14, 0.06, 0.1, GREY_BLUE),
        block(0.0, 0.33 + 0.03 + 0.01 + 0.02, 0.04, 0.04, 0.22, [230, 40, 40]),
    ];
    let found = objects(&scene, true);
    assert_eq!(found.len(), 2, "{found:#?}");
}

/// The objects perception finds in `scene` seen from a camera at the height of the objects'
/// middles (a shelf's camera), left of them, looking slightly down.
fn objects_at_shelf_height(scene: &[Solid]) -> Vec<ObjectBox> {
    objects_from(shelf_height(), scene, true)
}

/// A camera at the height of the objects' middles, left of them, looking slightly down.
pub(super) fn shelf_height() -> Isometry3 {
    camera(Point3::new(-0.12, -0.3, 0.12), 10.0, 0.0)
}

/// A low grey-blue front and a tall back of colour `back` standing against it: the camera at
/// shelf height, below the front's top, sees the back above it, 10 cm further, and not the
/// back's foot.
pub(super) fn low_front_tall_back(back: [u8; 3]) -> [Solid; 3] {
    [
        board(1.0, 0.8),
        block(0.0, 0.31, 0.08, 0.10, 0.16, GREY_BLUE),
        block(0.01, 0.39, 0.06, 0.06, 0.26, back),
    ]
}

#[test]
fn issue_19_an_l_shaped_objects_far_part_seen_across_a_depth_gap_stays_one_object() {
    // One object, its front and back of one colour.
    let found = objects_at_shelf_height(&low_front_tall_back(GREY_BLUE));
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!((found[0].size.z - 0.26).abs() < 0.02, "{:?}", found[0]);
}

#[test]
fn issue_19_a_target_seen_only_above_a_nearer_box_standing_against_it_stays_its_own() {
    // The L of the test above, its tall back a red target standing against the box: the
    // same geometry, another hue.
    let found = objects_at_shelf_height(&low_front_tall_back([220, 30, 30]));
    assert_eq!(found.len(), 2, "{found:#?}");
}

#[test]
fn issue_19_a_box_seen_only_above_a_nearer_one_3_5_cm_in_front_stays_its_own() {
    // A tall box 3.5 cm behind a short one: its foot is hidden, and it is seen above the
    // short one across a depth step, with floor between their footprints.
    let scene = [
        board(1.0, 0.8),
        block(0.0, 0.33, 0.08, 0.06, 0.14, GREY_BLUE),
        block(0.0, 0.33 + 0.03 + 0.035 + 0.03, 0.06, 0.06, 0.24, GREY_BLUE),
    ];
    let found = objects(&scene, true);
    assert_eq!(found.len(), 2, "{found:#?}");
    let back = found
        .iter()
        .max_by(|a, b| a.center.y.total_cmp(&b.center.y))
        .expect("two");
    assert!(back.extended_to_support, "its foot was hidden: {back:?}");
}
