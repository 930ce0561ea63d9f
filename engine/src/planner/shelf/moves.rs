//! Moves (paper V-A d): for each object, k_v candidate destinations fixed once per plan
//! (pick-and-place anywhere known free for graspable objects; straight pushes sideways or
//! away from the camera into neighbouring free space for the others), each with the arm that
//! serves it and the samples it would hide there.

use super::free_columns::FreeColumns;
use super::geometry::{footprints_overlap, halton, inside, swept};
use super::mask::{MAX_OBJECTS, ObjectMask};
use super::sample_set::SampleSet;
use super::scene::{ShelfParams, ShelfScene};
use crate::math::{Point2, Vector2};
use crate::perception::{Rectangle, footprint_yaw};

/// How an object is moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MoveKind {
    /// Grasped from the front, lifted, placed.
    PickAndPlace,
    /// Slid along the support.
    Push,
}

/// Which arm carries a move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arm {
    /// The left arm (destination in the left half of the workspace).
    Left,
    /// The right arm.
    Right,
}

/// One candidate destination of one object.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The footprint there.
    pub footprint: Rectangle,
    /// Pick-and-place or push.
    pub kind: MoveKind,
    /// The arm that does it.
    pub arm: Arm,
    /// For pushes: the area swept on the way.
    pub sweep: Option<Rectangle>,
    /// Bit k set: the move slides through or into where object k stands in the
    /// observation, so it is valid only once k has moved away earlier in the plan.
    pub requires: ObjectMask,
    /// Samples the object would hide standing there, worked out the first time a plan
    /// moves the object there: objects that never become movable cost nothing.
    pub hides: std::sync::OnceLock<SampleSet>,
}

/// `yaw` turned by a quarter, kept in (-π/2, π/2] like every footprint's.
fn quarter_turn(yaw: f32) -> f32 {
    footprint_yaw(yaw + std::f32::consts::FRAC_PI_2)
}

fn arm_for(scene: &ShelfScene, params: &ShelfParams, at: &Point2) -> Option<Arm> {
    let (lo, hi) = scene.extent;
    let arm = if at.x < (lo.x + hi.x) / 2.0 {
        Arm::Left
    } else {
        Arm::Right
    };
    match &params.arms {
        None => Some(arm),
        Some(reach) => {
            let r = reach[if arm == Arm::Left { 0 } else { 1 }];
            (at.x >= r.min.x && at.x <= r.max.x && at.y >= r.min.y && at.y <= r.max.y).then_some(arm)
        }
    }
}

/// The candidate destinations of object `index`, each free of known-non-free space, inside
/// the workspace, clear of every other object where it stands now, reachable by its arm.
pub fn placements(
    scene: &ShelfScene,
    params: &ShelfParams,
    columns: &FreeColumns,
    index: usize,
) -> Vec<Placement> {
    let object = &scene.objects[index];
    let (lo, hi) = scene.extent;
    let mut out = Vec::new();
    let mut push = |footprint: Rectangle, kind: MoveKind, sweep: Option<Rectangle>, requires: ObjectMask| {
        if let Some(arm) = arm_for(scene, params, &footprint.center) {
            out.push(Placement {
                footprint,
                kind,
                arm,
                sweep,
                requires,
                hides: std::sync::OnceLock::new(),
            });
        }
    };
    if object.graspable {
        // k_v destinations on known-free floor (each as the object stands or turned a
        // quarter, whichever fits first); and up to k_v / 5 more where one other
        // object stands now, valid once it has moved away earlier in the plan (its
        // footprint, grown by a voxel and a half, then counts as free: `requires`).
        let attempts = params.placement_samples as u64 * 40;
        let extra = (params.placement_samples / 5).max(1);
        let margin = 1.5 * scene.world.resolution();
        let (mut found, mut conditional) = (0, Vec::new());
        for i in 1..=attempts {
            if found == params.placement_samples && conditional.len() >= extra {
                break;
            }
            let k = i + params.seed.wrapping_mul(7919) % 1000 + 1000 * index as u64;
            let at = Rectangle {
                center: Point2::new(
                    lo.x + (hi.x - lo.x) * halton(k, 2),
                    lo.y + (hi.y - lo.y) * halton(k, 3),
                ),
                ..object.footprint
            };
            // As it stands; where it does not fit so, turned a quarter (an object whose
            // depth was guessed keeps its yaw: its guessed side would face the camera).
            let turned = (!object.depth_guessed
                && (object.footprint.size.x - object.footprint.size.y).abs() > 0.01)
                .then(|| Rectangle {
                    yaw: quarter_turn(at.yaw),
                    ..at
                });
            for footprint in std::iter::once(at).chain(turned) {
                if !inside(&footprint, &lo, &hi) || scene.failed.iter().any(|f| f.blocks_place(&footprint)) {
                    continue;
                }
                let mut overlapping = scene.objects.iter().enumerate().filter(|&(j, o)| {
                    j != index && footprints_overlap(&footprint, &o.footprint, params.placement_gap)
                });
                match (overlapping.next(), overlapping.next()) {
                    (None, _)
                        if found < params.placement_samples && columns.all_free_under(&footprint, None) =>
                    {
                        found += 1;
                        push(footprint, MoveKind::PickAndPlace, None, ObjectMask::EMPTY);
                        break;
                    }
                    (Some((j, other)), None) if j < MAX_OBJECTS && conditional.len() < extra => {
                        let vacated = Rectangle {
                            size: other.footprint.size + Vector2::repeat(2.0 * margin),
                            ..other.footprint
                        };
                        if columns.all_free_under(&footprint, Some(&vacated)) {
                            conditional.push((footprint, ObjectMask::of(j)));
                            break;
                        }
                    }
                    _ => {}
                }
            }
        }
        for (footprint, requires) in conditional {
            push(footprint, MoveKind::PickAndPlace, None, requires);
        }
    } else {
        // Pushes along the footprint's axes, sideways (both ways) and away from the camera,
        // and along the support's (below). The slide (footprints every 2 cm) must meet no known occupied voxel; the
        // destination must be clear of every object and mostly seen free (no pushing blind
        // into hidden space). A slide may run into where one other object stands if that
        // object is moved away first: its footprint then counts as free (`requires`).
        let (u, v) = object.footprint.axes();
        let away = if v.y.abs() > u.y.abs() {
            v * v.y.signum()
        } else {
            u * u.y.signum()
        };
        let side = Vector2::new(away.y, -away.x);
        let touching: Vec<usize> = (0..scene.objects.len())
            .filter(|&j| {
                j != index
                    && footprints_overlap(&object.footprint, &scene.objects[j].footprint, params.clearance)
            })
            .collect();
        // The objects `f` meets (beyond those it touches where it starts), as a mask.
        let met = |f: &Rectangle, gap: f32, skip_touching: bool| {
            scene
                .objects
                .iter()
                .enumerate()
                .take(MAX_OBJECTS)
                .filter(|&(j, o)| {
                    j != index
                        && !(skip_touching && touching.contains(&j))
                        && footprints_overlap(f, &o.footprint, gap)
                })
                .map(|(j, _)| j)
                .collect::<ObjectMask>()
        };
        // Columns under `f` apart from the object's own footprint and those of `vacated`:
        // how many, how many seen free, and whether any holds a known occupied voxel.
        // Footprints are grown by a voxel and a half: the voxels of an object's own surface
        // stick out of its fitted box by noise and discretisation, and must not block it.
        let margin = 1.5 * scene.world.resolution();
        let grown = |r: &Rectangle| Rectangle {
            size: r.size + Vector2::repeat(2.0 * margin),
            ..*r
        };
        let survey = |f: &Rectangle, vacated: ObjectMask| {
            let mut except = vec![grown(&object.footprint)];
            except.extend(
                (0..scene.objects.len().min(MAX_OBJECTS))
                    .filter(|&j| vacated.contains(j))
                    .map(|j| grown(&scene.objects[j].footprint)),
            );
            columns.survey_except(f, &except)
        };
        // A push keeps within the support's extent, grown to where the object's fitted
        // footprint already sticks out of it (a cylinder fitted at 45° pokes its corner over
        // the front edge, and could otherwise only be pushed back).
        let (plo, phi) = object
            .footprint
            .corners()
            .iter()
            .fold((lo, hi), |(a, b), c| (a.inf(c), b.sup(c)));
        // And along the support's axes where they differ from those by more than 20°
        // (a turned box or a cylinder slides along x as well as along its own axes).
        let mut directions = vec![side, -side, away];
        for d in [Vector2::x(), -Vector2::x(), Vector2::y()] {
            if directions.iter().all(|e| e.dot(&d) < 20f32.to_radians().cos()) {
                directions.push(d);
            }
        }
        for dir in directions {
            if scene
                .failed
                .iter()
                .any(|f| f.blocks_push(&object.footprint, &dir))
            {
                continue;
            }
            let mut travelled = 0.0f32;
            let mut requires = ObjectMask::EMPTY;
            'steps: for &step in &params.push_steps {
                while travelled + 0.02 < step {
                    travelled += 0.02;
                    let f = Rectangle {
                        center: object.footprint.center + dir * travelled,
                        ..object.footprint
                    };
                    requires |= met(&f, params.clearance, true);
                    if !inside(&f, &plo, &phi) || requires.len() > 1 || survey(&f, requires).2 {
                        break 'steps;
                    }
                }
                travelled = step;
                let footprint = Rectangle {
                    center: object.footprint.center + dir * step,
                    ..object.footprint
                };
                let requires = requires | met(&footprint, params.clearance, false);
                let (cells, free, occupied) = survey(&footprint, requires);
                if requires.len() > 1 || !inside(&footprint, &plo, &phi) || occupied || free * 2 < cells {
                    break;
                }
                let sweep = swept(&object.footprint, &footprint.center);
                push(footprint, MoveKind::Push, Some(sweep), requires);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::quarter_turn;
    use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};

    /// A quarter turn keeps yaws in (-π/2, π/2], the footprints' convention.
    #[test]
    fn a_quarter_turn_stays_in_the_footprint_range() {
        for (yaw, turned) in [
            (0.0, FRAC_PI_2),
            (FRAC_PI_4, -FRAC_PI_4),
            (-FRAC_PI_4, FRAC_PI_4),
            (FRAC_PI_2, 0.0),
            (-FRAC_PI_2 + 0.01, 0.01),
        ] {
            assert!(
                (quarter_turn(yaw) - turned).abs() < 1e-6,
                "{yaw} -> {}",
                quarter_turn(yaw)
            );
        }
    }
}
