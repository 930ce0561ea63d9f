//! Where each brick of a model, and each half-brick octant, falls in the image of one fixed
//! camera: projecting a cube's eight corners is most of what classifying it against a depth
//! image costs, and a fixed camera's cubes fall where they fell for its last cloud. Kept
//! beside the camera's [`super::DepthReference`], so that a later cloud classifies the
//! cubes against its own depths without projecting them again.

use crate::math::{Isometry3, Point3};
use crate::perception::Intrinsics;

/// A cube's depth range and its corners' pixel bounds in the camera (bounds over the corners
/// in front of the near plane only; infinite when none is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Silhouette {
    pub(crate) zmin: f32,
    pub(crate) zmax: f32,
    pub(crate) umin: f32,
    pub(crate) umax: f32,
    pub(crate) vmin: f32,
    pub(crate) vmax: f32,
}

/// The octants of one brick, in [`super::integrate`]'s octant order.
type Octants = [Silhouette; 8];

/// The silhouettes of one model's bricks (and, once a brick was looked at voxel by voxel,
/// of its octants) from one camera. They hold for that camera, pinhole and model frame
/// only: [`Silhouettes::prepare`] forgets them when any differs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Silhouettes {
    view: Option<ViewKey>,
    bricks: Vec<Option<Silhouette>>,
    /// Per brick, its octants, once projected.
    octants: Vec<Option<Octants>>,
}

/// What a silhouette depends on, compared exactly: a silhouette is reused only where
/// projecting again would give the same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ViewKey {
    model_from_camera: Isometry3,
    intrinsics: Intrinsics,
    origin: Point3,
    resolution: f32,
    brick_dims: [u32; 3],
}

impl Silhouettes {
    /// None kept yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes ready for integrating into a model of `origin`, `resolution` and `brick_dims`
    /// from `model_from_camera` with `intrinsics`: what was kept for another view is dropped.
    pub(crate) fn prepare(
        &mut self,
        model_from_camera: &Isometry3,
        intrinsics: &Intrinsics,
        origin: Point3,
        resolution: f32,
        brick_dims: [u32; 3],
    ) {
        let key = ViewKey {
            model_from_camera: *model_from_camera,
            intrinsics: *intrinsics,
            origin,
            resolution,
            brick_dims,
        };
        if self.view != Some(key) {
            let n = brick_dims.iter().map(|&d| d as usize).product::<usize>();
            self.view = Some(key);
            self.bricks = vec![None; n];
            self.octants = vec![None; n];
        }
    }

    /// Brick `slot`'s silhouette, projected by `project` the first time.
    pub(crate) fn brick(&mut self, slot: usize, project: impl FnOnce() -> Silhouette) -> Silhouette {
        match self.bricks.get_mut(slot) {
            Some(kept) => *kept.get_or_insert_with(project),
            None => project(),
        }
    }

    /// The octants of brick `slot`, each projected by `project` (given the octant) the first
    /// time.
    pub(crate) fn octants(&mut self, slot: usize, project: impl Fn(u32) -> Silhouette) -> Octants {
        let all = || std::array::from_fn(|o| project(o as u32));
        match self.octants.get_mut(slot) {
            Some(kept) => *kept.get_or_insert_with(all),
            None => all(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector3;

    fn at(z: f32) -> Silhouette {
        Silhouette {
            zmin: z,
            zmax: z + 0.1,
            umin: 10.0,
            umax: 20.0,
            vmin: 30.0,
            vmax: 40.0,
        }
    }

    #[test]
    fn issue_19_silhouettes_are_kept_for_one_view_only() {
        let k = Intrinsics::KINECT;
        let pose = Isometry3::identity();
        let origin = Point3::new(-0.5, -0.5, 0.0);
        let mut kept = Silhouettes::new();
        kept.prepare(&pose, &k, origin, 0.01, [2, 2, 2]);
        assert_eq!(kept.brick(3, || at(1.0)), at(1.0));
        assert_eq!(kept.brick(3, || at(2.0)), at(1.0), "kept for the same view");
        assert_eq!(kept.octants(3, |o| at(o as f32))[5], at(5.0));
        assert_eq!(kept.octants(3, |_| at(9.0))[5], at(5.0));
        // Past the model's bricks nothing is kept.
        assert_eq!(kept.brick(8, || at(2.0)), at(2.0));
        assert_eq!(kept.brick(8, || at(3.0)), at(3.0));
        // The same view again keeps them; any change of view forgets them.
        kept.prepare(&pose, &k, origin, 0.01, [2, 2, 2]);
        assert_eq!(kept.brick(3, || at(2.0)), at(1.0));
        let moved = Isometry3::translation(0.0, 0.0, 1e-6) * pose;
        let views: [(Isometry3, Intrinsics, Point3, f32, [u32; 3]); 4] = [
            (moved, k, origin, 0.01, [2, 2, 2]),
            (pose, Intrinsics { fx: k.fx + 1.0, ..k }, origin, 0.01, [2, 2, 2]),
            (pose, k, origin + Vector3::x() * 0.01, 0.01, [2, 2, 2]),
            (pose, k, origin, 0.02, [2, 2, 2]),
        ];
        for (i, (pose, k, origin, resolution, dims)) in views.into_iter().enumerate() {
            kept.prepare(&pose, &k, origin, resolution, dims);
            let fresh = at(10.0 + i as f32);
            assert_eq!(kept.brick(3, || fresh), fresh, "view {i}");
            assert_eq!(kept.octants(3, |_| fresh)[0], fresh, "view {i}");
        }
        kept.prepare(&pose, &k, origin, 0.01, [3, 2, 2]);
        assert_eq!(kept.brick(3, || at(7.0)), at(7.0), "other brick dims");
    }
}
