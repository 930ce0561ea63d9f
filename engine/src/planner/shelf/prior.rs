//! The belief planner's prior of unseen objects, learnt from what a scene has revealed: how
//! many objects came into view per square metre of hidden floor that came into view.
//!
//! The model is a Poisson process of object footprints on the hidden floor, `rho` per square
//! metre. A target sample `d` metres behind the nearest floor seen free is seen, once what
//! hides it moves, only if no unseen object stands in the corridor between: a strip as wide
//! as an object and the target together, so with probability `exp(-rho * width * d)`. The
//! planner's `hidden_density_per_m` is `rho * width`.
//!
//! `rho` is the mean of its Gamma posterior with shape 0 and rate [`PRIOR_AREA_M2`]: it is 0
//! until an object the first cloud did not show comes into view, and then the objects found
//! over the floor revealed (plus the prior's area). Objects never leave the shelf, so more
//! objects than the first cloud showed were hidden somewhere in what it could not see.

use crate::math::Point2;
use crate::world::{VoxelState, WorldModel};

/// The prior's area, square metres: the floor that must be revealed before the objects
/// found there count for half of the estimate.
pub const PRIOR_AREA_M2: f64 = 0.05;

/// The band above the support that tells hidden floor from seen floor, metres: a column is
/// hidden when no voxel from one voxel above the support to this height is known.
pub const FLOOR_BAND_M: f32 = 0.05;

/// How the belief planner's prior of unseen objects is chosen.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum DensityPrior {
    /// This many unseen objects per metre of a line of sight across hidden floor.
    Fixed(f64),
    /// Learnt from what the scene has revealed ([`DensityEvidence::per_m`]).
    #[default]
    Learnt,
}

/// What a scene's clouds have revealed since its first: hidden floor and objects.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DensityEvidence {
    first_hidden_m2: f64,
    hidden_m2: f64,
    first_objects: usize,
    objects: usize,
}

impl DensityEvidence {
    /// The evidence of a first cloud: `hidden_m2` of hidden floor, `objects` in view.
    pub fn first(hidden_m2: f64, objects: usize) -> Self {
        Self {
            first_hidden_m2: hidden_m2,
            hidden_m2,
            first_objects: objects,
            objects,
        }
    }

    /// A later cloud: `hidden_m2` of floor still hidden, `objects` in view.
    pub fn update(&mut self, hidden_m2: f64, objects: usize) {
        self.hidden_m2 = hidden_m2;
        self.objects = objects;
    }

    /// Hidden floor now, square metres.
    pub fn hidden_m2(&self) -> f64 {
        self.hidden_m2
    }

    /// Hidden floor revealed since the first cloud, square metres.
    pub fn revealed_m2(&self) -> f64 {
        (self.first_hidden_m2 - self.hidden_m2).max(0.0)
    }

    /// Objects in view now that the first cloud did not show.
    pub fn new_objects(&self) -> usize {
        self.objects.saturating_sub(self.first_objects)
    }

    /// Unseen objects per square metre of hidden floor (the posterior mean).
    pub fn per_m2(&self) -> f64 {
        self.new_objects() as f64 / (PRIOR_AREA_M2 + self.revealed_m2())
    }

    /// Unseen objects per metre of a line of sight whose corridor is `corridor_m` wide (an
    /// object's width and the target's together).
    pub fn per_m(&self, corridor_m: f64) -> f64 {
        self.per_m2() * corridor_m.max(0.0)
    }
}

/// The support floor inside `extent` (min and max corner, model frame) that no cloud has
/// seen: columns with no known voxel in [`FLOOR_BAND_M`], square metres. A column stops at
/// its first known voxel, so seen floor costs one look.
pub fn hidden_floor_m2(world: &WorldModel, extent: &(Point2, Point2)) -> f64 {
    let [nx, ny, nz] = world.dims();
    let (o, res) = (world.origin(), world.resolution());
    let cell = |v: f32, origin: f32, n: u32| ((v - origin) / res - 0.5).max(0.0).min(n as f32);
    let (x0, x1) = (
        cell(extent.0.x, o.x, nx).ceil() as u32,
        cell(extent.1.x, o.x, nx).floor() as u32,
    );
    let (y0, y1) = (
        cell(extent.0.y, o.y, ny).ceil() as u32,
        cell(extent.1.y, o.y, ny).floor() as u32,
    );
    let z0 = (((res - o.z) / res).floor().max(0.0) as u32).min(nz);
    let z1 = (((FLOOR_BAND_M - o.z) / res).ceil().max(0.0) as u32).min(nz);
    let mut hidden = 0u64;
    for y in y0..=y1.min(ny.saturating_sub(1)) {
        for x in x0..=x1.min(nx.saturating_sub(1)) {
            hidden += u64::from((z0..z1).all(|z| world.state([x, y, z]) == VoxelState::Unknown));
        }
    }
    hidden as f64 * f64::from(res).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_16_the_density_is_zero_until_an_object_comes_out_of_hiding() {
        let mut evidence = DensityEvidence::first(0.2, 5);
        assert_eq!(evidence.per_m2(), 0.0);
        evidence.update(0.15, 5);
        assert_eq!(evidence.per_m2(), 0.0, "floor revealed, nothing on it");
        evidence.update(0.1, 6);
        let found = evidence.per_m2();
        assert!((found - 1.0 / (PRIOR_AREA_M2 + 0.1)).abs() < 1e-9, "{found}");
        evidence.update(0.0, 6);
        assert!(evidence.per_m2() < found, "more empty floor, a lower density");
        assert!((evidence.per_m(0.1) - evidence.per_m2() * 0.1).abs() < 1e-12);
        evidence.update(0.3, 4);
        assert_eq!(evidence.revealed_m2(), 0.0);
        assert_eq!(evidence.new_objects(), 0, "an object hidden again is no evidence");
    }
}
