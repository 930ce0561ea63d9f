//! The contract between Algorithm 1 and any world it explores under partial observation.
//!
//! The planner never sees geometry. It sees a *belief* (what is known free, known
//! occupied and still unknown), the actions valid in a belief, and a prediction of the
//! belief after an action made under the paper's planning assumption: unknown space
//! holds nothing new. The grid world (paper III) and the shelf world (paper V) both
//! implement [`ExplorationModel`], so there is exactly one search for both.

use std::fmt::Debug;
use std::hash::Hash;

/// Information gain: a count of unknown units (cells, target samples) made known.
pub type Gain = u64;

/// Identifies the object an action moves, for the no-consecutive-moves rule (paper V-A d).
pub type ObjectKey = u32;

/// A world explored by moving objects, seen through a belief.
///
/// Implementations must make [`ExplorationModel::gain`] a function of the two beliefs only,
/// and a belief must carry everything that decides its future (knowledge retained so far
/// included): the search relies on both to expand no belief twice.
pub trait ExplorationModel {
    /// What is known about the world, as a value the search can hash and compare.
    type Belief: Clone + Eq + Hash + Debug;
    /// One manipulation: which object goes where.
    type Action: Clone + Eq + Debug;

    /// Units still unknown in `belief`. Cost: the implementation's, typically O(units / 64).
    fn unknown(&self, belief: &Self::Belief) -> u64;

    /// Appends to `out` every action valid in `belief`, always in the same order for the
    /// same belief (the order is the last tie-break of the search).
    fn actions(&self, belief: &Self::Belief, out: &mut Vec<Self::Action>);

    /// The object `action` moves, named as in the belief before it.
    fn object(&self, action: &Self::Action) -> ObjectKey;

    /// The same object, named as in the belief after `action`. Models whose objects keep
    /// their identity (the shelf) keep the default; the grid names an object by its cell.
    fn object_after(&self, action: &Self::Action) -> ObjectKey {
        self.object(action)
    }

    /// Memory one belief holds, bytes (the search bounds its transposition table by it).
    /// The default counts the value alone; a belief with heap data should count that too.
    fn belief_bytes(&self, _belief: &Self::Belief) -> usize {
        std::mem::size_of::<Self::Belief>()
    }

    /// The belief after `action`, predicted as if unknown space held nothing new.
    fn predict(&self, belief: &Self::Belief, action: &Self::Action) -> Self::Belief;

    /// The beliefs after each of `actions` from `belief`, in order: what
    /// [`ExplorationModel::predict`] gives each, which a model may compute faster for many
    /// actions at once (the rollout asks for every valid action of a belief).
    fn predict_each(&self, belief: &Self::Belief, actions: &[Self::Action]) -> Vec<Self::Belief> {
        actions.iter().map(|a| self.predict(belief, a)).collect()
    }

    /// Units unknown in `before` that are known in `after` (each counted once).
    fn gain(&self, before: &Self::Belief, after: &Self::Belief) -> Gain {
        self.unknown(before).saturating_sub(self.unknown(after))
    }

    /// An upper bound on the gain that `remaining` more actions can add to `belief`.
    /// The default (everything still unknown) is always valid; a tighter bound prunes more.
    fn gain_bound(&self, belief: &Self::Belief, remaining: usize) -> Gain {
        let _ = remaining;
        self.unknown(belief)
    }

    /// A rank per action of `actions` (valid in `belief`): the search tries children of
    /// equal gain by decreasing rank, so that a sequence that reveals something is found
    /// early and bounds the rest. Ranks only order; they never cut a branch, so the best
    /// sequence is the same whatever they say (but for the last tie-break, the order
    /// found). The default ranks every action alike.
    fn rank_actions(&self, belief: &Self::Belief, actions: &[Self::Action]) -> Vec<u8> {
        let _ = belief;
        vec![0; actions.len()]
    }

    /// Per action of `actions` (valid in `belief`): how much it gets in the way of what
    /// must still move, where it leaves its object (on the shelf, the objects a sequence
    /// that reveals more must move whose approach, or push, it would stand in). The belief planner
    /// weighs, of the moves of equal gain and rank, those that hinder least first; the
    /// adaptive search never asks. The default: no action hinders.
    fn hindrances(&self, belief: &Self::Belief, actions: &[Self::Action]) -> Vec<u8> {
        let _ = belief;
        vec![0; actions.len()]
    }

    /// How open a belief leaves the scene: the number of objects that stay visible and so
    /// movable. Higher wins ties between sequences of equal gain and length.
    fn openness(&self, belief: &Self::Belief) -> u32;

    /// The default horizon cap of the adaptive search: the number of known objects + 1.
    fn default_horizon_cap(&self, belief: &Self::Belief) -> usize;

    /// The probability mass of the units `after` knows and `before` did not: by default
    /// each unit counts one ([`ExplorationModel::gain`]). A model whose units are not
    /// equally likely to pay off (a target sample deep in hidden space may still be behind
    /// an unseen object) weighs them.
    fn mass(&self, before: &Self::Belief, after: &Self::Belief) -> f64 {
        self.gain(before, after) as f64
    }

    /// The mass any number of actions could still reveal from `belief`.
    fn reachable_mass(&self, belief: &Self::Belief) -> f64 {
        self.gain_bound(belief, usize::MAX) as f64
    }

    /// A chain of at most `max_moves` actions that reveals something, built by reasoning
    /// over what hides what and what stands in whose way, for when the search within its
    /// horizon found nothing. The default knows no such reasoning.
    fn chain(&self, belief: &Self::Belief, max_moves: usize) -> Option<Vec<Self::Action>> {
        let _ = (belief, max_moves);
        None
    }
}
