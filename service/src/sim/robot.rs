//! The simulated robot: executes a planned move on the true scene. A pick-and-place lands
//! only where the object fits (something hidden there: it fails and stays); a push slides
//! the object along the push until the end pose or the first contact.

use rummage_schemas::plan::MoveKind;
use rummage_schemas::plan::{PlanarPose, PlannedAction};

use super::shelf::SimShelf;
use crate::math::{Isometry3, Point2, Point3};

/// How one action went.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed {
    /// The true object moved (index into the scene), if one was found under the action.
    pub object: Option<usize>,
    /// Whether the object ended where planned.
    pub succeeded: bool,
    /// Where it ended (support frame), when not where planned.
    pub reached: Option<PlanarPose>,
    /// What happened, in words.
    pub message: String,
}

/// Push steps, metres.
const STEP: f32 = 0.005;

/// Executes `action` (poses in the support frame, `world_from_support` maps them to the
/// world).
pub fn execute(shelf: &mut SimShelf, action: &PlannedAction, world_from_support: &Isometry3) -> Executed {
    let to_world = |p: &PlanarPose| {
        let w = world_from_support * Point3::new(p.position[0], p.position[1], 0.0);
        Point2::new(w.x, w.y)
    };
    let (from, to) = (to_world(&action.from), to_world(&action.to));
    let dyaw = action.to.yaw - action.from.yaw;
    // The true object under the planned box: the nearest centre within 10 cm.
    let Some((i, _)) = shelf
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| (i, (o.position - from).norm()))
        .filter(|(_, d)| *d < 0.1)
        .min_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return Executed {
            object: None,
            succeeded: false,
            reached: None,
            message: "no object under the planned grasp".into(),
        };
    };
    let start = shelf.objects[i].position;
    let start_yaw = shelf.objects[i].yaw;
    let delta = to - from;
    if action.kind == MoveKind::PickAndPlace {
        let (goal, goal_yaw) = (start + delta, start_yaw + dyaw);
        let blocker = shelf.blocker(i, goal, goal_yaw, 0.0);
        if blocker.is_none() {
            shelf.objects[i].position = goal;
            shelf.objects[i].yaw = goal_yaw;
            return Executed {
                object: Some(i),
                succeeded: true,
                reached: None,
                message: String::new(),
            };
        }
        return Executed {
            object: Some(i),
            succeeded: false,
            reached: Some(action.from.clone()),
            message: format!(
                "({:.3}, {:.3}) is taken: {}",
                goal.x,
                goal.y,
                blocker.map_or(String::new(), |b| b.to_string())
            ),
        };
    }
    // A push: slide in small steps; stop before the first contact.
    let length = delta.norm();
    let steps = (length / STEP).ceil().max(1.0) as usize;
    let mut done = 0.0f32;
    let mut contact = None;
    for s in 1..=steps {
        let f = s as f32 / steps as f32;
        contact = shelf.blocker(i, start + delta * f, start_yaw + dyaw * f, 0.0);
        if contact.is_some() {
            break;
        }
        done = f;
    }
    shelf.objects[i].position = start + delta * done;
    shelf.objects[i].yaw = start_yaw + dyaw * done;
    if done >= 1.0 {
        return Executed {
            object: Some(i),
            succeeded: true,
            reached: None,
            message: String::new(),
        };
    }
    let reached = from + delta * done;
    let support_from_world = world_from_support.inverse();
    let r = support_from_world * Point3::new(reached.x, reached.y, 0.0);
    Executed {
        object: Some(i),
        succeeded: false,
        reached: Some(PlanarPose {
            position: [r.x, r.y, 0.0],
            yaw: action.from.yaw + dyaw * done,
        }),
        message: format!(
            "the push stopped at contact after {:.0} of {:.0} mm: {}",
            done * length * 1e3,
            length * 1e3,
            contact.map_or(String::new(), |b| b.to_string())
        ),
    }
}
