//! Boxes in the model: stamping objects, executing moves, and the box queries the planner
//! asks. Each costs O(voxels in the box's bounding box).

use super::model::{VoxelKey, WorldModel};
use super::state::{StateCounts, VoxelState};
use crate::math::{Point3, Vector3};

/// A box standing upright in the model frame: centre, full size along its own axes, and
/// rotation about z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UprightBox {
    /// Centre, model frame.
    pub center: Point3,
    /// Extent along its first axis (at `yaw`), its second, and height.
    pub size: Vector3,
    /// Rotation about z, radians.
    pub yaw: f32,
}

impl UprightBox {
    /// Whether `p` lies inside.
    pub fn contains(&self, p: &Point3) -> bool {
        let d = p - self.center;
        let (s, c) = self.yaw.sin_cos();
        let (a, b) = (c * d.x + s * d.y, -s * d.x + c * d.y);
        a.abs() <= self.size.x / 2.0 && b.abs() <= self.size.y / 2.0 && d.z.abs() <= self.size.z / 2.0
    }

    /// Axis-aligned bounds.
    pub fn bounds(&self) -> (Point3, Point3) {
        let (s, c) = self.yaw.sin_cos();
        let hx = (c * self.size.x).abs() / 2.0 + (s * self.size.y).abs() / 2.0;
        let hy = (s * self.size.x).abs() / 2.0 + (c * self.size.y).abs() / 2.0;
        let half = Vector3::new(hx, hy, self.size.z / 2.0);
        (self.center - half, self.center + half)
    }
}

impl WorldModel {
    /// Every voxel whose centre lies in `shape`, in x-fastest order.
    pub fn voxels_in(&self, shape: &UprightBox) -> Vec<VoxelKey> {
        let mut out = Vec::new();
        self.for_each_in(shape, |v| out.push(v));
        out
    }

    fn for_each_in(&self, shape: &UprightBox, mut f: impl FnMut(VoxelKey)) {
        let (lo, hi) = shape.bounds();
        let range = |k: usize| {
            let a = ((lo[k] - self.origin[k]) / self.resolution - 0.5).ceil().max(0.0);
            let b = ((hi[k] - self.origin[k]) / self.resolution - 0.5).floor();
            let b = b.min(self.dims[k] as f32 - 1.0);
            (a as i64, b as i64)
        };
        let (rx, ry, rz) = (range(0), range(1), range(2));
        for z in rz.0..=rz.1 {
            for y in ry.0..=ry.1 {
                for x in rx.0..=rx.1 {
                    let v = [x as u32, y as u32, z as u32];
                    if shape.contains(&self.center(v)) {
                        f(v);
                    }
                }
            }
        }
    }

    /// Voxels per state inside `shape`.
    pub fn counts_in(&self, shape: &UprightBox) -> StateCounts {
        let mut counts = StateCounts::default();
        self.for_each_in(shape, |v| counts.0[self.state(v) as usize] += 1);
        counts
    }

    /// Whether any voxel inside `shape` is known free.
    pub fn any_free_in(&self, shape: &UprightBox) -> bool {
        self.counts_in(shape).free() > 0
    }

    /// Whether every voxel inside `shape` is unknown.
    pub fn all_unknown_in(&self, shape: &UprightBox) -> bool {
        let c = self.counts_in(shape);
        c.free() == 0 && c.occupied() == 0
    }

    /// Sets every voxel inside `shape` to `state`; returns how many changed.
    pub fn fill_box(&mut self, shape: &UprightBox, state: VoxelState) -> u64 {
        let mut changed = 0;
        for v in self.voxels_in(shape) {
            if self.set(v, state) != state {
                changed += 1;
            }
        }
        changed
    }

    /// Stamps an object's box as occupied.
    pub fn stamp_object(&mut self, shape: &UprightBox) -> u64 {
        self.fill_box(shape, VoxelState::Occupied)
    }

    /// An executed move, before the next cloud arrives: the object's old box is free of it
    /// (what lay behind it stays as it was: unknown until seen) and its new box is
    /// occupied. Returns (voxels freed, voxels newly occupied).
    pub fn apply_move(&mut self, from: &UprightBox, to: &UprightBox) -> (u64, u64) {
        let freed = self.fill_box(from, VoxelState::Free);
        let occupied = self.fill_box(to, VoxelState::Occupied);
        (freed, occupied)
    }
}
