//! Deep chains on the shelf: when no search within the horizon reveals anything, reason
//! over which objects hide which samples and which objects stand in another's way, and
//! build the chain that clears one group of samples, object by object.
//!
//! For a group of samples hidden by the same objects, the objects to move are those
//! objects and, transitively, whatever keeps one of them from moving (an object that hid
//! part of it, an object in its approach). They are moved one at a time, each as soon as it
//! can move, each to the destination that keeps every other pending object's approach clear
//! and hides the fewest samples of the group. The chain stops at the first move predicted
//! to reveal anything: the robot looks then, and the next plan starts from what it sees.
//! Groups are tried by the mass they hold per object to move. The chain is a heuristic,
//! not a proof: it is used only after the search has found nothing.

use super::geometry::{approach_corridor, footprints_overlap};
use super::mask::{MAX_OBJECTS, ObjectMask};
use super::model::{Place, ShelfBelief, ShelfModel, ShelfMove, unmoved};
use super::moves::{MoveKind, Placement};
use super::sample_set::SampleSet;
use crate::planner::model::ExplorationModel;

/// Groups of samples a chain is tried for, richest first.
const GROUPS_TRIED: usize = 8;

impl ShelfModel {
    /// What must move before every object of `needed` has moved: `needed` itself and,
    /// transitively, what keeps each from moving in `b`.
    fn closure(&self, b: &ShelfBelief, needed: ObjectMask) -> ObjectMask {
        let mut wanted = needed;
        let mut done = ObjectMask::EMPTY;
        while let Some(j) = (wanted & !done).first() {
            done |= ObjectMask::of(j);
            if self.movable(b, j) {
                if !self.placements[j].iter().any(|p| self.valid(b, j, p)) {
                    // Free to move but with nowhere to go: what stands on or across the
                    // way to its destinations must go first.
                    for p in &self.placements[j] {
                        wanted |= self.blockers(b, j, p);
                    }
                }
                continue;
            }
            wanted |= self.holding_back(b, j);
        }
        wanted & unmoved(b)
    }

    /// The objects that make `p` invalid for `j` in `b` (the rules of `valid`, by object).
    fn blockers(&self, b: &ShelfBelief, j: usize, p: &Placement) -> ObjectMask {
        let n = self.objects.len().min(MAX_OBJECTS);
        let gap = match p.kind {
            MoveKind::PickAndPlace => self.placement_gap,
            MoveKind::Push => self.clearance,
        };
        let mut mask = p.requires & unmoved(b);
        for k in (0..n).filter(|&k| k != j) {
            let there = self.footprint(b, k);
            let on_it = footprints_overlap(&p.footprint, &there, gap);
            let across = match p.kind {
                MoveKind::PickAndPlace => false,
                MoveKind::Push => {
                    b.at[k] != Place::Seen
                        && p.sweep
                            .as_ref()
                            .is_some_and(|s| footprints_overlap(s, &there, self.clearance))
                }
            };
            if on_it || across {
                mask |= ObjectMask::of(k);
            }
        }
        if p.kind == MoveKind::PickAndPlace {
            for k in self.in_approach(b, j, &p.footprint) {
                mask |= ObjectMask::of(k);
            }
        }
        mask
    }

    /// A chain of at most `max_moves` moves that reveals something, if one is found.
    pub fn chain(&self, root: &ShelfBelief, max_moves: usize) -> Option<Vec<ShelfMove>> {
        let unmoved_now = unmoved(root);
        let mut groups: Vec<(f64, ObjectMask, &[u32])> = self
            .groups
            .iter()
            .filter_map(|(mask, members)| {
                let hidden = members
                    .iter()
                    .filter(|&&s| !root.revealed.contains(s as usize))
                    .count();
                let needed = self.closure(root, *mask & unmoved_now);
                (hidden > 0 && !needed.is_empty())
                    .then(|| (hidden as f64 / needed.len() as f64, needed, members.as_slice()))
            })
            .collect();
        groups.sort_by(|a, b| b.0.total_cmp(&a.0));
        groups
            .into_iter()
            .take(GROUPS_TRIED)
            .find_map(|(_, needed, members)| self.chain_for(root, needed, members, max_moves))
    }

    fn chain_for(
        &self,
        root: &ShelfBelief,
        mut pending: ObjectMask,
        members: &[u32],
        max_moves: usize,
    ) -> Option<Vec<ShelfMove>> {
        let mut b = root.clone();
        let mut chain = Vec::new();
        let hides_members =
            |hides: &SampleSet| members.iter().filter(|&&s| hides.contains(s as usize)).count();
        while chain.len() < max_moves {
            let movable: Vec<usize> = (0..self.objects.len().min(MAX_OBJECTS))
                .filter(|&j| pending.contains(j) && self.movable(&b, j))
                .collect();
            let mut step = None;
            for &j in &movable {
                let mut best: Option<(usize, u16)> = None;
                for (p, placement) in self.placements[j].iter().enumerate() {
                    if b.at[j] == Place::Candidate(p as u16) || !self.valid(&b, j, placement) {
                        continue;
                    }
                    // Never into the approach of an object still to move.
                    let blocks = (0..self.objects.len().min(MAX_OBJECTS)).any(|k| {
                        k != j
                            && pending.contains(k)
                            && approach_corridor(&self.footprint(&b, k), self.extent.0.y).is_some_and(|c| {
                                footprints_overlap(&c, &placement.footprint, self.clearance / 2.0)
                            })
                    });
                    if blocks {
                        continue;
                    }
                    let cost = hides_members(self.hides(j, p));
                    if best.is_none_or(|(c, _)| cost < c) {
                        best = Some((cost, p as u16));
                    }
                }
                if let Some((_, p)) = best {
                    step = Some(ShelfMove {
                        object: j as u16,
                        placement: p,
                    });
                    break;
                }
            }
            let action = step?;
            b = self.predict(&b, &action);
            pending = pending & !ObjectMask::of(action.object as usize);
            chain.push(action);
            if self.gain(root, &b) > 0 {
                return Some(chain);
            }
            if pending.is_empty() {
                // Everything named has moved and nothing shows yet: what stops it now?
                let again = members
                    .iter()
                    .map(|&s| self.samples.occluders[s as usize])
                    .fold(ObjectMask::EMPTY, |m, o| m | o);
                pending = self.closure(&b, again & unmoved(&b));
                if pending.is_empty() {
                    return None;
                }
            }
        }
        None
    }
}
