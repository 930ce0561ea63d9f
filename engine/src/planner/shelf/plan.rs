//! One planning iteration on the shelf: is the target in view, is anything left hidden,
//! and if not, the adaptive-horizon plan, decoded into moves with arms and waypoints.

use std::time::{Duration, Instant};

use super::model::{ShelfModel, ShelfMove};
use super::moves::{Arm, MoveKind};
use super::scene::{ShelfObject, ShelfParams, ShelfScene};
use crate::math::{Point3, Vector2, Vector3};
use crate::perception::Rectangle;
use crate::planner::{ExplorationModel, PlanDecision, SearchLimits, Strategy, plan};
use crate::world::UprightBox;

/// The fewest points of the target's colour that make a cluster the target when its mean
/// colour is another's.
pub const TARGET_PART_POINTS: u32 = 100;

/// The least share of a cluster's points of the target's colour that make it the target
/// when its mean colour is another's.
pub const TARGET_PART_SHARE: f32 = 0.25;

/// What the target looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetSpec {
    /// Footprint x, y and height, metres.
    pub size: Vector3,
    /// Colour, if known.
    pub colour: Option<[u8; 3]>,
    /// A cluster matches when each sorted dimension is within this of the target's, metres.
    pub size_tolerance: f32,
    /// ... or its mean colour is within this distance (RGB, 0-441).
    pub colour_tolerance: f32,
}

impl TargetSpec {
    /// A target of `size`, no colour, matched within 1.5 cm and colour distance 60.
    pub fn of_size(size: Vector3) -> Self {
        Self {
            size,
            colour: None,
            size_tolerance: 0.015,
            colour_tolerance: 60.0,
        }
    }

    /// Whether `o` is the target: its colour when one is given (its mean colour, or a part
    /// of it: at least [`TARGET_PART_POINTS`] points and [`TARGET_PART_SHARE`] of them of
    /// the target's colour, where the target touches an object of another colour and they
    /// make one cluster), else its size (only its width and height when its depth was
    /// guessed from a front view).
    pub fn matches(&self, o: &ShelfObject) -> bool {
        if let (Some(want), Some(got)) = (self.colour, o.colour) {
            let d: f32 = (0..3)
                .map(|k| (f32::from(want[k]) - f32::from(got[k])).powi(2))
                .sum::<f32>()
                .sqrt();
            if d <= self.colour_tolerance {
                return true;
            }
            let part = o.colours.near(want, self.colour_tolerance);
            return part >= TARGET_PART_POINTS && part as f32 >= TARGET_PART_SHARE * o.colours.total() as f32;
        }
        let tall = (o.height - self.size.z).abs() <= self.size_tolerance;
        if o.depth_guessed {
            // Only the front was seen: its width must match one of the target's sides.
            let w = o.seen_width();
            return tall
                && ((w - self.size.x).abs() <= self.size_tolerance
                    || (w - self.size.y).abs() <= self.size_tolerance);
        }
        let mut a = [o.footprint.size.x, o.footprint.size.y];
        let mut b = [self.size.x, self.size.y];
        a.sort_by(f32::total_cmp);
        b.sort_by(f32::total_cmp);
        tall && (a[0] - b[0]).abs() <= self.size_tolerance && (a[1] - b[1]).abs() <= self.size_tolerance
    }
}

/// How the iteration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShelfStatus {
    /// A cluster in the observation matches the target.
    TargetVisible {
        /// Its perception id.
        object: u32,
    },
    /// No hidden target pose is left.
    Explored,
    /// Moves follow.
    Planned,
    /// Nothing can be moved.
    NoMovesLeft,
    /// Moves exist but none up to the horizon cap reveals anything.
    NoInformativePlan,
}

/// One move of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedMove {
    /// The object's perception id.
    pub object: u32,
    /// Pick-and-place or push.
    pub kind: MoveKind,
    /// Its box where it stands before the move.
    pub shape: UprightBox,
    /// Footprint before.
    pub from: Rectangle,
    /// Footprint after.
    pub to: Rectangle,
    /// The arm.
    pub arm: Arm,
    /// Gripper waypoints, support frame.
    pub waypoints: Vec<Point3>,
    /// Share of the hidden samples this step reveals.
    pub gain: f64,
}

/// The result of one iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct ShelfPlan {
    /// How it ended.
    pub status: ShelfStatus,
    /// The moves (empty unless planned).
    pub moves: Vec<PlannedMove>,
    /// Share of the hidden samples the whole plan reveals.
    pub info_gain: f64,
    /// The horizon that produced the plan (0 when none was searched).
    pub horizon_used: usize,
    /// Target samples drawn.
    pub samples_total: usize,
    /// Of which hidden in the observation.
    pub samples_hidden: u64,
    /// Candidate moves over all objects.
    pub moves_considered: usize,
    /// Every target sample's footprint centre, and whether the plan reveals it (for
    /// pictures).
    pub samples: Vec<(crate::math::Point2, bool)>,
    /// Each of `samples`' prior weight ([`ShelfModel::weights`]; empty when none was drawn):
    /// the target's probability is the weights' share.
    pub sample_weights: Vec<f64>,
    /// The prior of unseen objects the plan was made with, per metre of a line of sight
    /// across hidden floor ([`ShelfParams::hidden_density_per_m`]).
    pub hidden_density_per_m: f64,
    /// Time to sample and precompute.
    pub sample_time: Duration,
    /// Time to search.
    pub plan_time: Duration,
}

const APPROACH: f32 = 0.1;
const LIFT: f32 = 0.05;

fn waypoints(kind: MoveKind, object: &ShelfObject, from: &Rectangle, to: &Rectangle) -> Vec<Point3> {
    let mid = object.height / 2.0;
    let front = |r: &Rectangle| {
        let c = r.corners();
        let near = c.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
        Point3::new(r.center.x, near, mid)
    };
    match kind {
        MoveKind::PickAndPlace => {
            let (grasp, place) = (front(from), front(to));
            let up = Vector3::z() * LIFT;
            let back = Vector3::y() * APPROACH;
            vec![grasp - back, grasp, grasp + up, place + up, place, place - back]
        }
        MoveKind::Push => {
            let d = to.center - from.center;
            let dir = if d.norm() > 1e-6 {
                d.normalize()
            } else {
                Vector2::y()
            };
            let reach = (from.size.x * from.axes().0.dot(&dir).abs()
                + from.size.y * from.axes().1.dot(&dir).abs())
                / 2.0;
            let start = from.center - dir * (reach + 0.02);
            let end = start + d;
            let retreat = end - dir * 0.05;
            vec![
                Point3::new(start.x, start.y, mid),
                Point3::new(end.x, end.y, mid),
                Point3::new(retreat.x, retreat.y, mid),
            ]
        }
    }
}

/// One planning iteration: the target check, sampling, and the search of `strategy`.
pub fn plan_shelf(
    scene: &ShelfScene,
    params: &ShelfParams,
    target: &TargetSpec,
    strategy: Strategy,
    limits: SearchLimits,
) -> ShelfPlan {
    let empty = |status, samples_total, samples_hidden, moves_considered, sample_time| ShelfPlan {
        status,
        moves: Vec::new(),
        info_gain: 0.0,
        horizon_used: 0,
        samples_total,
        samples_hidden,
        moves_considered,
        samples: Vec::new(),
        sample_weights: Vec::new(),
        hidden_density_per_m: params.hidden_density_per_m,
        sample_time,
        plan_time: Duration::ZERO,
    };
    if let Some(o) = scene.objects.iter().find(|o| target.matches(o)) {
        return empty(
            ShelfStatus::TargetVisible { object: o.id },
            0,
            0,
            0,
            Duration::ZERO,
        );
    }
    let started = Instant::now();
    let model = ShelfModel::new(scene, params);
    let sample_time = started.elapsed();
    let (total, hidden, considered) = (
        model.samples().len(),
        model.hidden_samples(),
        model.moves_considered(),
    );
    if hidden == 0 {
        return empty(ShelfStatus::Explored, total, hidden, considered, sample_time);
    }
    let started = Instant::now();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(params.seed);
    let decision = plan(&model, model.root(), strategy, limits, &mut rng);
    let plan_time = started.elapsed();
    let mut result = empty(ShelfStatus::Planned, total, hidden, considered, sample_time);
    result.plan_time = plan_time;
    result.sample_weights = model.weights().to_vec();
    match decision {
        PlanDecision::Explored => result.status = ShelfStatus::Explored,
        PlanDecision::NoMovesLeft => result.status = ShelfStatus::NoMovesLeft,
        PlanDecision::NoUsefulMoves { .. } | PlanDecision::NoInformativeSequence { .. } => {
            result.status = ShelfStatus::NoInformativePlan;
        }
        PlanDecision::Plan(p) => {
            result.horizon_used = p.horizon;
            result.info_gain = p.gain() as f64 / hidden as f64;
            let mut belief = model.root().clone();
            let mut previous = 0;
            for (step, action) in p.actions.iter().enumerate() {
                result.moves.push(decode(
                    &model,
                    &belief,
                    action,
                    (p.prefix_gains[step] - previous) as f64 / hidden as f64,
                ));
                previous = p.prefix_gains[step];
                belief = model.predict(&belief, action);
            }
            let root = model.root();
            result.samples = (0..model.samples().len())
                .map(|s| {
                    (
                        model.samples().footprints[s].center,
                        belief.revealed.contains(s) && !root.revealed.contains(s),
                    )
                })
                .collect();
            return result;
        }
    }
    result.samples = model
        .samples()
        .footprints
        .iter()
        .map(|f| (f.center, false))
        .collect();
    result
}

fn decode(
    model: &ShelfModel,
    belief: &super::model::ShelfBelief,
    action: &ShelfMove,
    gain: f64,
) -> PlannedMove {
    let j = action.object as usize;
    let object = &model.objects()[j];
    let placement = &model.placements_of(j)[action.placement as usize];
    let from = model.footprint(belief, j);
    PlannedMove {
        object: object.id,
        kind: placement.kind,
        shape: object.upright(&from),
        from,
        to: placement.footprint,
        arm: placement.arm,
        waypoints: waypoints(placement.kind, object, &from, &placement.footprint),
        gain,
    }
}
