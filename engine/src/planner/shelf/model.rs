//! The shelf as an [`ExplorationModel`]: a belief is where each object stands (where it was
//! seen, or one of its candidate destinations) and which target samples have been revealed
//! so far. Predicting a move is a few bitset operations: a sample is revealed when nothing
//! that never moves hides it and no object, where it now stands, does.

use rayon::prelude::*;

use super::free_columns::FreeColumns;
use super::geometry::{approach_corridor, footprints_overlap};
use super::mask::{MAX_OBJECTS, ObjectMask};
use super::moves::{MoveKind, Placement, placements};
use super::sample_set::SampleSet;
use super::samples::{TargetSamples, hidden_by, sample_targets};
use super::scene::{ShelfObject, ShelfParams, ShelfScene};
use crate::math::Point2;
use crate::perception::Rectangle;
use crate::planner::model::{ExplorationModel, Gain, ObjectKey};

/// Where an object stands in a belief.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Place {
    /// Where it was seen.
    Seen,
    /// At its candidate destination of this index ([`ShelfModel::placements_of`]).
    Candidate(u16),
}

/// Where each object stands and the samples revealed so far.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ShelfBelief {
    /// Per object (scene order), where it stands.
    pub at: Vec<Place>,
    /// The samples revealed at some point of the sequence.
    pub revealed: SampleSet,
}

/// Move object `object` to its candidate destination `placement`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ShelfMove {
    /// Index of the object (scene order).
    pub object: u16,
    /// Index into that object's candidate destinations.
    pub placement: u16,
}

/// The planner's view of one shelf observation.
#[derive(Debug, Clone)]
pub struct ShelfModel {
    pub(super) objects: Vec<ShelfObject>,
    pub(super) samples: TargetSamples,
    pub(super) placements: Vec<Vec<Placement>>,
    /// Per object, the samples it hides where it was seen.
    start_hides: Vec<SampleSet>,
    /// Samples nothing static hides.
    revealable: SampleSet,
    /// The revealable samples grouped by the objects that hide them (occluder mask, sample
    /// indices): a scene has a few dozen such groups.
    pub(super) groups: Vec<(ObjectMask, Vec<u32>)>,
    pub(super) extent: (Point2, Point2),
    pub(super) clearance: f32,
    pub(super) placement_gap: f32,
    /// Per sample, the chance that revealing it shows the target if it is there: no
    /// unseen object stands across its depth in the hidden space.
    weights: Vec<f64>,
    model_from_camera: crate::math::Isometry3,
    root: ShelfBelief,
}

/// The objects still where they were seen.
pub(super) fn unmoved(b: &ShelfBelief) -> ObjectMask {
    b.at.iter()
        .enumerate()
        .filter(|(_, p)| **p == Place::Seen)
        .map(|(j, _)| j)
        .collect()
}

/// The samples each of `objects` objects hides where it was seen, and those nothing static
/// hides (the revealable ones).
fn hides_where_seen(samples: &TargetSamples, objects: usize) -> (Vec<SampleSet>, SampleSet) {
    let mut start_hides = vec![SampleSet::empty(samples.len()); objects];
    let mut revealable = SampleSet::empty(samples.len());
    for s in 0..samples.len() {
        for (j, hides) in start_hides.iter_mut().enumerate().take(MAX_OBJECTS) {
            if samples.occluders[s].contains(j) {
                hides.insert(s);
            }
        }
        if !samples.static_hidden[s] {
            revealable.insert(s);
        }
    }
    (start_hides, revealable)
}

/// The revealable samples some object hides, grouped by the objects that hide them, in
/// the order of their masks.
fn occluder_groups(samples: &TargetSamples) -> Vec<(ObjectMask, Vec<u32>)> {
    let mut groups: rustc_hash::FxHashMap<ObjectMask, Vec<u32>> = rustc_hash::FxHashMap::default();
    for s in 0..samples.len() {
        if !samples.static_hidden[s] && !samples.occluders[s].is_empty() {
            groups.entry(samples.occluders[s]).or_default().push(s as u32);
        }
    }
    let mut groups: Vec<(ObjectMask, Vec<u32>)> = groups.into_iter().collect();
    groups.sort_unstable_by_key(|g| g.0);
    groups
}

/// Each sample's prior weight ([`ShelfModel::weights`]) for unseen objects at
/// `hidden_density_per_m`.
fn prior_weights(samples: &TargetSamples, hidden_density_per_m: f64) -> Vec<f64> {
    let per_metre = hidden_density_per_m.max(0.0);
    samples
        .depth
        .iter()
        .map(|&d| (-per_metre * f64::from(d.max(0.0))).exp())
        .collect()
}

impl ShelfModel {
    /// Samples the target poses and the moves of `scene`, and precomputes what hides what.
    pub fn new(scene: &ShelfScene, params: &ShelfParams) -> Self {
        let columns = FreeColumns::new(scene.world, scene.world.resolution(), params.target_size.z);
        // The samples and each object's destinations, in parallel: none depends on another.
        let (samples, placements): (TargetSamples, Vec<Vec<Placement>>) = rayon::join(
            || sample_targets(scene, params, &columns),
            || {
                (0..scene.objects.len())
                    .into_par_iter()
                    .map(|j| placements(scene, params, &columns, j))
                    .collect()
            },
        );
        // What each object hides where it was seen, the groups, and the weights: none
        // needs another, so they are made side by side.
        let ((start_hides, revealable), (groups, weights)) = rayon::join(
            || hides_where_seen(&samples, scene.objects.len()),
            || {
                rayon::join(
                    || occluder_groups(&samples),
                    || prior_weights(&samples, params.hidden_density_per_m),
                )
            },
        );
        let nothing = SampleSet::empty(samples.len());
        let mut model = Self {
            weights,
            groups,
            objects: scene.objects.clone(),
            samples,
            placements,
            start_hides,
            revealable,
            extent: scene.extent,
            clearance: params.clearance,
            placement_gap: params.placement_gap,
            model_from_camera: scene.model_from_camera,
            root: ShelfBelief {
                at: vec![Place::Seen; scene.objects.len()],
                revealed: nothing.clone(),
            },
        };
        // Samples no object hides are seen already (a hole in the depth image, say).
        let blocked = model.blocked(&model.root.at);
        model.root.revealed = nothing.revealing(&model.revealable, &blocked);
        model
    }

    /// The belief of the observation.
    pub fn root(&self) -> &ShelfBelief {
        &self.root
    }

    /// The target samples.
    pub fn samples(&self) -> &TargetSamples {
        &self.samples
    }

    /// Each target sample's prior weight: the probability that no unseen object stands
    /// across the hidden floor on its line of sight (1 for every sample when the prior's
    /// density is 0).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The objects.
    pub fn objects(&self) -> &[ShelfObject] {
        &self.objects
    }

    /// Candidate destinations of object `j`.
    pub fn placements_of(&self, j: usize) -> &[Placement] {
        &self.placements[j]
    }

    /// Candidate moves considered (over every object).
    pub fn moves_considered(&self) -> usize {
        self.placements.iter().map(Vec::len).sum()
    }

    /// Samples hidden in the observation.
    pub fn hidden_samples(&self) -> u64 {
        self.samples.len() as u64 - self.root.revealed.count()
    }

    /// Where object `j` stands in `b`.
    pub fn footprint(&self, b: &ShelfBelief, j: usize) -> Rectangle {
        match b.at[j] {
            Place::Seen => self.objects[j].footprint,
            Place::Candidate(p) => self.placements[j][p as usize].footprint,
        }
    }

    /// The samples object `j` hides at its candidate destination `p`.
    pub fn hides(&self, j: usize, p: usize) -> &SampleSet {
        let placement = &self.placements[j][p];
        placement.hides.get_or_init(|| {
            let shape = self.objects[j].upright(&placement.footprint);
            hidden_by(&self.samples, &shape, &self.model_from_camera)
        })
    }

    /// The samples object `j` hides where it stands in `at`.
    fn hides_at(&self, at: &[Place], j: usize) -> &SampleSet {
        match at[j] {
            Place::Seen => &self.start_hides[j],
            Place::Candidate(p) => self.hides(j, p as usize),
        }
    }

    /// The samples some object hides with the objects at `at`.
    fn blocked(&self, at: &[Place]) -> SampleSet {
        let mut blocked = SampleSet::empty(self.samples.len());
        for j in 0..at.len() {
            blocked.union_with(self.hides_at(at, j));
        }
        blocked
    }

    /// Whether nothing stands in the straight corridor from the front edge of the support
    /// to `target`, `j` aside, keeping `clearance` in all between the corridor and another
    /// box (perceived boxes are already padded by half a voxel on every side; two boxes
    /// 3.5 cm apart on the shelf come out about 2.5 cm apart, and 2 cm kept here deadlocked
    /// an object whose corridor grazed a neighbour it hid).
    fn corridor_clear(&self, b: &ShelfBelief, j: usize, target: &Rectangle) -> bool {
        self.in_approach(b, j, target).next().is_none()
    }

    /// The objects, `j` aside, standing in the corridor [`Self::corridor_clear`] checks.
    pub(super) fn in_approach<'s>(
        &'s self,
        b: &'s ShelfBelief,
        j: usize,
        target: &Rectangle,
    ) -> impl Iterator<Item = usize> + 's {
        let corridor = approach_corridor(target, self.extent.0.y);
        (0..self.objects.len()).filter(move |&k| {
            k != j
                && corridor
                    .as_ref()
                    .is_some_and(|c| footprints_overlap(c, &self.footprint(b, k), self.clearance / 2.0))
        })
    }

    /// Whether object `j` can be moved in `b`: moved already, or seen movable, or every
    /// object that hid part of it has moved; and its front is clear.
    pub fn movable(&self, b: &ShelfBelief, j: usize) -> bool {
        let o = &self.objects[j];
        let unhidden = b.at[j] != Place::Seen
            || o.movable
            || o.occluded_by.iter().all(|id| {
                self.objects
                    .iter()
                    .position(|x| x.id == *id)
                    .is_none_or(|k| b.at[k] != Place::Seen)
            });
        unhidden && self.corridor_clear(b, j, &self.footprint(b, j))
    }

    /// The objects (bit per scene index) a sequence that reveals more must move: those
    /// standing where they were seen that hide a sample not yet revealed, and, for each of
    /// those that cannot move yet, what stops it (an object that hid part of it, an object
    /// in its approach), and so on. Only orders the search ([`ExplorationModel::rank_actions`]).
    fn wanted(&self, b: &ShelfBelief) -> ObjectMask {
        let unmoved = unmoved(b);
        let mut wanted = ObjectMask::EMPTY;
        for &(mask, ref members) in &self.groups {
            if !(mask & unmoved & !wanted).is_empty()
                && members.iter().any(|&s| !b.revealed.contains(s as usize))
            {
                wanted |= mask & unmoved;
            }
        }
        let mut done = ObjectMask::EMPTY;
        while let Some(j) = (wanted & !done).first() {
            done |= ObjectMask::of(j);
            if !self.movable(b, j) {
                wanted |= self.holding_back(b, j);
            }
        }
        wanted
    }

    /// What keeps object `j` from moving in `b`: the unmoved objects that hid part of it,
    /// and the objects in its approach.
    pub(super) fn holding_back(&self, b: &ShelfBelief, j: usize) -> ObjectMask {
        let mut mask = ObjectMask::EMPTY;
        for (k, o) in self.objects.iter().enumerate().take(MAX_OBJECTS) {
            if b.at[k] == Place::Seen && self.objects[j].occluded_by.contains(&o.id) {
                mask |= ObjectMask::of(k);
            }
        }
        for k in self.in_approach(b, j, &self.footprint(b, j)) {
            mask |= ObjectMask::of(k);
        }
        mask
    }

    pub(super) fn valid(&self, b: &ShelfBelief, j: usize, p: &Placement) -> bool {
        // A move through where another object stood needs that object gone first.
        if (0..self.objects.len().min(MAX_OBJECTS)).any(|k| p.requires.contains(k) && b.at[k] == Place::Seen)
        {
            return false;
        }
        let gap = match p.kind {
            MoveKind::PickAndPlace => self.placement_gap,
            MoveKind::Push => self.clearance,
        };
        let others_clear = |r: &Rectangle| {
            (0..self.objects.len())
                .filter(|&k| k != j)
                .all(|k| !footprints_overlap(r, &self.footprint(b, k), gap))
        };
        // Every destination was drawn inside the support's extent (a push's grown to where
        // its object already stood over it), so only the other objects are checked here.
        if !others_clear(&p.footprint) {
            return false;
        }
        match p.kind {
            // The gripper comes from the camera side to the destination.
            MoveKind::PickAndPlace => self.corridor_clear(b, j, &p.footprint),
            // The slide was checked against the objects where they were seen; here against
            // those moved since.
            MoveKind::Push => p.sweep.as_ref().is_none_or(|sweep| {
                (0..self.objects.len())
                    .filter(|&k| k != j && b.at[k] != Place::Seen)
                    .all(|k| !footprints_overlap(sweep, &self.footprint(b, k), self.clearance))
            }),
        }
    }
}

impl ExplorationModel for ShelfModel {
    type Belief = ShelfBelief;
    type Action = ShelfMove;

    fn unknown(&self, b: &ShelfBelief) -> u64 {
        self.samples.len() as u64 - b.revealed.count()
    }

    fn actions(&self, b: &ShelfBelief, out: &mut Vec<ShelfMove>) {
        for j in 0..self.objects.len() {
            if !self.movable(b, j) {
                continue;
            }
            for (p, placement) in self.placements[j].iter().enumerate() {
                if b.at[j] != Place::Candidate(p as u16) && self.valid(b, j, placement) {
                    out.push(ShelfMove {
                        object: j as u16,
                        placement: p as u16,
                    });
                }
            }
        }
    }

    fn object(&self, action: &ShelfMove) -> ObjectKey {
        ObjectKey::from(action.object)
    }

    fn belief_bytes(&self, b: &ShelfBelief) -> usize {
        std::mem::size_of::<ShelfBelief>() + std::mem::size_of_val(b.at.as_slice()) + b.revealed.heap_bytes()
    }

    fn predict(&self, b: &ShelfBelief, action: &ShelfMove) -> ShelfBelief {
        let mut at = b.at.clone();
        at[action.object as usize] = Place::Candidate(action.placement);
        let revealed = b.revealed.revealing(&self.revealable, &self.blocked(&at));
        ShelfBelief { at, revealed }
    }

    fn predict_each(&self, b: &ShelfBelief, actions: &[ShelfMove]) -> Vec<ShelfBelief> {
        // Per object, what all the others hide where they stand in `b`: then each move is
        // one pass over the samples, not one per object.
        let n = b.at.len();
        let mut others: Vec<Option<SampleSet>> = vec![None; n];
        let mut out = Vec::with_capacity(actions.len());
        for action in actions {
            let j = action.object as usize;
            let blocked = others[j].get_or_insert_with(|| {
                let mut blocked = SampleSet::empty(self.samples.len());
                for k in (0..n).filter(|&k| k != j) {
                    blocked.union_with(self.hides_at(&b.at, k));
                }
                blocked
            });
            let moved = self.hides(j, action.placement as usize);
            let revealed = b.revealed.revealing_but(&self.revealable, blocked, moved);
            let mut at = b.at.clone();
            at[j] = Place::Candidate(action.placement);
            out.push(ShelfBelief { at, revealed });
        }
        out
    }

    fn gain_bound(&self, b: &ShelfBelief, remaining: usize) -> Gain {
        // A sample needs every object that hides it moved: those hidden by more objects
        // still standing where they were seen than moves remain cannot be revealed.
        let unmoved = unmoved(b);
        let mut bound = 0;
        for s in 0..self.samples.len() {
            if !b.revealed.contains(s)
                && self.revealable.contains(s)
                && (self.samples.occluders[s] & unmoved).len() <= remaining
            {
                bound += 1;
            }
        }
        bound
    }

    fn rank_actions(&self, b: &ShelfBelief, actions: &[ShelfMove]) -> Vec<u8> {
        let wanted = self.wanted(b);
        actions
            .iter()
            .map(|a| u8::from(wanted.contains(a.object as usize)))
            .collect()
    }

    fn hindrances(&self, b: &ShelfBelief, actions: &[ShelfMove]) -> Vec<u8> {
        let wanted = self.wanted(b);
        // The ways each object still to move is taken: the gripper's approach, and for an
        // object still where it was seen, the slides of its pushes.
        let ways: Vec<(usize, Vec<Rectangle>)> = (0..self.objects.len())
            .filter(|&k| wanted.contains(k))
            .map(|k| {
                let mut ways: Vec<Rectangle> = approach_corridor(&self.footprint(b, k), self.extent.0.y)
                    .into_iter()
                    .collect();
                if b.at[k] == Place::Seen {
                    ways.extend(self.placements[k].iter().filter_map(|p| p.sweep));
                }
                (k, ways)
            })
            .collect();
        actions
            .iter()
            .map(|a| {
                let j = a.object as usize;
                let to = &self.placements[j][a.placement as usize].footprint;
                let hindered = ways
                    .iter()
                    .filter(|(k, ways)| {
                        *k != j
                            && ways
                                .iter()
                                .any(|w| footprints_overlap(w, to, self.clearance / 2.0))
                    })
                    .count();
                u8::try_from(hindered).unwrap_or(u8::MAX)
            })
            .collect()
    }

    fn openness(&self, b: &ShelfBelief) -> u32 {
        (0..self.objects.len()).filter(|&j| self.movable(b, j)).count() as u32
    }

    fn default_horizon_cap(&self, _b: &ShelfBelief) -> usize {
        self.objects.len() + 1
    }

    fn mass(&self, before: &ShelfBelief, after: &ShelfBelief) -> f64 {
        after
            .revealed
            .new_since(&before.revealed)
            .map(|s| self.weights.get(s).copied().unwrap_or(1.0))
            .sum()
    }

    fn reachable_mass(&self, b: &ShelfBelief) -> f64 {
        (0..self.samples.len())
            .filter(|&s| !b.revealed.contains(s) && self.revealable.contains(s))
            .map(|s| self.weights[s])
            .sum()
    }

    fn chain(&self, b: &ShelfBelief, max_moves: usize) -> Option<Vec<ShelfMove>> {
        ShelfModel::chain(self, b, max_moves)
    }
}
