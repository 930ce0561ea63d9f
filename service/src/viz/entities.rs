//! The scene's things as Foxglove entities: the objects and the support, each planned move
//! (an arrow, a ghost box where it goes, its number, the arm's waypoints), and the
//! simulator's true objects.

use foxglove::messages::scene_entity_deletion::Type as DeletionType;
use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, KeyValuePair, LinePrimitive, SceneEntity,
    SceneEntityDeletion, SceneUpdate, TextPrimitive, line_primitive,
};
use rummage_engine::perception::ObjectBox;
use rummage_engine::scene::Mapped;
use rummage_schemas::plan::{MoveKind, PlannedAction};

use super::frame::{SimTruth, TruthShape};
use super::geometry::{colour, point3, pose, timestamp, vector3, yaw_pose};
use super::topics::{SceneFrame, frame_id};

/// Objects the gripper can lift.
pub const GRASPABLE: [u8; 3] = [40, 170, 160];
/// Objects it can only push.
pub const PUSH_ONLY: [u8; 3] = [160, 90, 200];
/// The support plane.
const SUPPORT: [u8; 3] = [120, 120, 120];
/// The left arm's moves.
const LEFT_ARM: [u8; 3] = [40, 110, 240];
/// The right arm's moves.
const RIGHT_ARM: [u8; 3] = [230, 60, 50];
/// Text.
const TEXT: [u8; 3] = [255, 255, 255];

fn entity(scene: &str, frame: SceneFrame, stamp_ns: u64, id: String) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: frame_id(scene, frame),
        id,
        ..Default::default()
    }
}

fn meta(pairs: &[(&str, String)]) -> Vec<KeyValuePair> {
    pairs
        .iter()
        .map(|(k, v)| KeyValuePair {
            key: (*k).into(),
            value: v.clone(),
        })
        .collect()
}

fn label(at: [f32; 3], text: String) -> TextPrimitive {
    TextPrimitive {
        pose: Some(yaw_pose(at, 0.0)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(colour(TEXT, 1.0)),
        text,
    }
}

/// Everything on the topic before is replaced.
fn replace_all(stamp_ns: u64, entities: Vec<SceneEntity>) -> SceneUpdate {
    SceneUpdate {
        deletions: vec![SceneEntityDeletion {
            timestamp: Some(timestamp(stamp_ns)),
            r#type: DeletionType::All as i32,
            id: String::new(),
        }],
        entities,
    }
}

/// What an object is called in the view.
pub fn object_label(o: &ObjectBox) -> String {
    format!("{} {}", o.id, if o.graspable { "graspable" } else { "push-only" })
}

fn object_entity(scene: &str, stamp_ns: u64, o: &ObjectBox) -> SceneEntity {
    let rgb = if o.graspable { GRASPABLE } else { PUSH_ONLY };
    let c = o.center;
    SceneEntity {
        metadata: meta(&[
            ("kind", if o.graspable { "graspable" } else { "push_only" }.into()),
            ("points", o.points.to_string()),
            ("movable", o.movable.to_string()),
        ]),
        cubes: vec![CubePrimitive {
            pose: Some(yaw_pose([c.x, c.y, c.z], o.yaw)),
            size: Some(vector3(o.size.x, o.size.y, o.size.z)),
            color: Some(colour(rgb, 0.8)),
        }],
        texts: vec![label([c.x, c.y, c.z + o.size.z / 2.0 + 0.02], object_label(o))],
        ..entity(scene, SceneFrame::Support, stamp_ns, format!("object-{}", o.id))
    }
}

/// The objects as boxes labelled with their id and kind, and the support plane.
pub fn objects(scene: &str, stamp_ns: u64, mapped: &Mapped) -> SceneUpdate {
    let (min, max) = mapped.extent;
    let mut all: Vec<SceneEntity> = mapped
        .objects
        .iter()
        .map(|o| object_entity(scene, stamp_ns, o))
        .collect();
    all.push(SceneEntity {
        cubes: vec![CubePrimitive {
            pose: Some(yaw_pose(
                [(min.x + max.x) / 2.0, (min.y + max.y) / 2.0, -0.0025],
                0.0,
            )),
            size: Some(vector3(max.x - min.x, max.y - min.y, 0.005)),
            color: Some(colour(SUPPORT, 0.5)),
        }],
        ..entity(scene, SceneFrame::Support, stamp_ns, "support".into())
    });
    replace_all(stamp_ns, all)
}

/// Arrow dimensions, metres.
const SHAFT: f64 = 0.008;
const HEAD_LENGTH: f64 = 0.025;
const HEAD: f64 = 0.022;

/// One planned move: the arrow from where the object stands to where it goes (at its
/// mid-height), a ghost box there, its number and kind, and the arm's waypoints.
fn move_entity(scene: &str, stamp_ns: u64, step: usize, a: &PlannedAction) -> SceneEntity {
    let rgb = if a.arm == rummage_schemas::plan::Arm::Left {
        LEFT_ARM
    } else {
        RIGHT_ARM
    };
    let z = a.shape.center[2];
    let (from, to) = (a.from.position, a.to.position);
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let length = f64::from(dx.hypot(dy));
    let kind = match a.kind {
        MoveKind::PickAndPlace => "pick",
        MoveKind::Push => "push",
    };
    SceneEntity {
        metadata: meta(&[
            ("step", step.to_string()),
            ("object", a.object.to_string()),
            ("kind", kind.into()),
            ("arm", a.arm.to_string()),
            ("gain", format!("{:.4}", a.gain)),
        ]),
        arrows: vec![ArrowPrimitive {
            pose: Some(yaw_pose([from[0], from[1], z], dy.atan2(dx))),
            shaft_length: (length - HEAD_LENGTH).max(0.001),
            shaft_diameter: SHAFT,
            head_length: HEAD_LENGTH.min(length.max(0.001)),
            head_diameter: HEAD,
            color: Some(colour(rgb, 1.0)),
        }],
        cubes: vec![CubePrimitive {
            pose: Some(yaw_pose([to[0], to[1], z], a.to.yaw)),
            size: Some(vector3(a.shape.size[0], a.shape.size[1], a.shape.size[2])),
            color: Some(colour(rgb, 0.25)),
        }],
        texts: vec![label(
            [to[0], to[1], z + a.shape.size[2] / 2.0 + 0.03],
            format!("{step}: {kind} {}", a.object),
        )],
        lines: vec![LinePrimitive {
            r#type: line_primitive::Type::LineStrip as i32,
            pose: Some(pose(&rummage_engine::math::Isometry3::identity())),
            thickness: 3.0,
            scale_invariant: true,
            points: a.waypoints.iter().copied().map(point3).collect(),
            color: Some(colour(rgb, 0.9)),
            ..Default::default()
        }],
        ..entity(scene, SceneFrame::Support, stamp_ns, format!("move-{step}"))
    }
}

/// The plan's moves, numbered from 1 in order; an empty plan clears the topic.
pub fn plan(scene: &str, stamp_ns: u64, actions: &[PlannedAction]) -> SceneUpdate {
    replace_all(
        stamp_ns,
        actions
            .iter()
            .enumerate()
            .map(|(i, a)| move_entity(scene, stamp_ns, i + 1, a))
            .collect(),
    )
}

/// Visible true objects are drawn nearly opaque; hidden ones faint.
fn truth_colour(rgb: [u8; 3], hidden: bool) -> Color {
    colour(rgb, if hidden { 0.35 } else { 0.9 })
}

/// The simulator's objects in the scene's world frame: (every object, the target).
pub fn truth(t: &SimTruth) -> (SceneUpdate, SceneUpdate) {
    let mut objects = Vec::new();
    let mut target = Vec::new();
    for (i, o) in t.objects.iter().enumerate() {
        let mut e = SceneEntity {
            metadata: meta(&[
                ("hidden", o.hidden.to_string()),
                ("target", o.is_target.to_string()),
            ]),
            ..entity(&t.scene, SceneFrame::World, t.stamp_ns, format!("sim-{i}"))
        };
        let p = Some(pose(&o.world_from_object));
        let (height, colour) = (
            match o.shape {
                TruthShape::Box(s) => s.z,
                TruthShape::Cylinder { height, .. } => height,
            },
            truth_colour(o.colour, o.hidden),
        );
        match o.shape {
            TruthShape::Box(s) => e.cubes.push(CubePrimitive {
                pose: p,
                size: Some(vector3(s.x, s.y, s.z)),
                color: Some(colour),
            }),
            TruthShape::Cylinder { radius, height } => e.cylinders.push(CylinderPrimitive {
                pose: p,
                size: Some(vector3(2.0 * radius, 2.0 * radius, height)),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(colour),
            }),
        }
        let c = o.world_from_object.translation.vector;
        let words = match (o.is_target, o.hidden) {
            (true, true) => "target (hidden)",
            (true, false) => "target (in view)",
            (false, true) => "hidden",
            (false, false) => "",
        };
        if !words.is_empty() {
            e.texts
                .push(label([c.x, c.y, c.z + height / 2.0 + 0.04], words.into()));
        }
        if o.is_target {
            target.push(SceneEntity {
                id: "target".into(),
                ..e.clone()
            });
        }
        objects.push(e);
    }
    (replace_all(t.stamp_ns, objects), replace_all(t.stamp_ns, target))
}
