//! What one upright box hides from the camera, prepared once per box so that a sample point
//! costs a few multiply-adds: the box's image silhouette (the convex hull of its projected
//! corners) and its depth range. Only points on the silhouette's edge, or within the box's
//! depth range, take the exact segment test; the answer is the segment test's everywhere.

use super::geometry::Slab;
use crate::math::{Isometry3, Point3, Vector3};
use crate::world::UprightBox;

/// Half-plane tolerance, in normalised image units (about 0.005 pixel at 525 px focal
/// length): a point this close to an edge of the silhouette takes the exact test.
const EDGE: f32 = 1e-5;

/// One box, seen from the camera.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Shadow {
    slab: Slab,
    eye_local: Vector3,
    /// `None` when the box reaches behind the camera (or is degenerate): every point takes
    /// the exact test.
    outline: Option<Outline>,
}

/// The silhouette: its bounds, its edges as inward unit normals with offsets, and the
/// nearest and farthest depth of the box's corners.
#[derive(Debug, Clone, PartialEq)]
struct Outline {
    /// Min u, max u, min v, max v (normalised x/z, y/z), and the nearest corner depth.
    bounds: [f32; 5],
    far: f32,
    /// `a u + b v + c >= 0` inside.
    edges: [[f32; 3]; 8],
    count: usize,
}

impl Shadow {
    /// Prepares `shape` as seen from `model_from_camera`'s origin.
    pub(super) fn new(shape: &UprightBox, model_from_camera: &Isometry3) -> Self {
        let slab = Slab::from(shape);
        let eye = model_from_camera * Point3::origin();
        Self {
            eye_local: slab.in_box_frame(&eye),
            slab,
            outline: Outline::new(shape, &model_from_camera.inverse()),
        }
    }

    /// The silhouette's image bounds (min u, max u, min v, max v) and the nearest corner
    /// depth; `None` when the box may hide anything.
    pub(super) fn bounds(&self) -> Option<&[f32; 5]> {
        self.outline.as_ref().map(|o| &o.bounds)
    }

    /// Whether the segment from the camera to `point` (model frame; `projected`: its
    /// normalised image coordinates and camera depth) passes through the box.
    pub(super) fn hides(&self, point: &Point3, projected: &[f32; 3]) -> bool {
        let Some(o) = &self.outline else {
            return self.slab.hit_local(&self.eye_local, point);
        };
        let [u, v, depth] = *projected;
        let b = &o.bounds;
        if depth <= b[4] || u < b[0] || u > b[1] || v < b[2] || v > b[3] {
            return false;
        }
        let mut on_edge = false;
        for e in &o.edges[..o.count] {
            let s = e[0] * u + e[1] * v + e[2];
            if s < -EDGE {
                return false;
            }
            on_edge |= s <= EDGE;
        }
        // Inside the silhouette and beyond the box's far side: the ray went through it.
        (!on_edge && depth > o.far) || self.slab.hit_local(&self.eye_local, point)
    }
}

impl Outline {
    fn new(shape: &UprightBox, camera_from_model: &Isometry3) -> Option<Self> {
        let (s, c) = shape.yaw.sin_cos();
        let half = shape.size / 2.0;
        let mut corners = [[0.0f32; 2]; 8];
        let (mut near, mut far) = (f32::INFINITY, 0.0f32);
        for (k, corner) in corners.iter_mut().enumerate() {
            let (a, b, z) = (
                if k & 1 == 0 { -half.x } else { half.x },
                if k & 2 == 0 { -half.y } else { half.y },
                if k & 4 == 0 { -half.z } else { half.z },
            );
            let p = shape.center + Vector3::new(c * a - s * b, s * a + c * b, z);
            let q = camera_from_model * p;
            if q.z <= 1e-3 {
                return None;
            }
            *corner = [q.x / q.z, q.y / q.z];
            near = near.min(q.z);
            far = far.max(q.z);
        }
        let hull = convex_hull(&mut corners);
        if hull.len() < 3 {
            return None;
        }
        let mut edges = [[0.0f32; 3]; 8];
        for (i, edge) in edges.iter_mut().enumerate().take(hull.len()) {
            let (p, q) = (hull[i], hull[(i + 1) % hull.len()]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let length = (dx * dx + dy * dy).sqrt();
            if length <= f32::EPSILON {
                return None;
            }
            // Counter-clockwise hull: the inside is to the left of each edge.
            let (a, b) = (-dy / length, dx / length);
            *edge = [a, b, -(a * p[0] + b * p[1])];
        }
        let fold = |k: usize, f: fn(f32, f32) -> f32, start: f32| corners.iter().map(|c| c[k]).fold(start, f);
        Some(Self {
            bounds: [
                fold(0, f32::min, f32::INFINITY),
                fold(0, f32::max, f32::NEG_INFINITY),
                fold(1, f32::min, f32::INFINITY),
                fold(1, f32::max, f32::NEG_INFINITY),
                near,
            ],
            far,
            edges,
            count: hull.len(),
        })
    }
}

/// The convex hull of `points`, counter-clockwise, without collinear points (Andrew's
/// monotone chain); sorts `points`.
fn convex_hull(points: &mut [[f32; 2]; 8]) -> Vec<[f32; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let chain = |ordered: &mut dyn Iterator<Item = [f32; 2]>| {
        let mut chain: Vec<[f32; 2]> = Vec::with_capacity(8);
        for p in ordered {
            while let [.., o, a] = chain[..] {
                if (a[0] - o[0]) * (p[1] - o[1]) - (a[1] - o[1]) * (p[0] - o[0]) > 0.0 {
                    break;
                }
                chain.pop();
            }
            chain.push(p);
        }
        // The last point of each chain starts the other.
        chain.pop();
        chain
    };
    let mut hull = chain(&mut points.iter().copied());
    hull.extend(chain(&mut points.iter().rev().copied()));
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::shelf::camera_over_support;

    /// The silhouette's shortcut never disagrees with the exact segment test.
    #[test]
    fn shadow_agrees_with_the_segment_test() {
        let camera = camera_over_support(0.35, 25.0);
        let camera_from_model = camera.inverse();
        let eye = camera * Point3::origin();
        let shape = UprightBox {
            center: Point3::new(0.02, 0.55, 0.09),
            size: Vector3::new(0.08, 0.05, 0.18),
            yaw: 0.4,
        };
        let shadow = Shadow::new(&shape, &camera);
        let slab = Slab::from(&shape);
        let (mut hidden, mut total) = (0, 0);
        for i in 0..60 {
            for j in 0..40 {
                for k in 0..6 {
                    let p = Point3::new(-0.2 + i as f32 * 0.0071, 0.45 + j as f32 * 0.009, k as f32 * 0.05);
                    let q = camera_from_model * p;
                    let projected = [q.x / q.z, q.y / q.z, q.z];
                    let exact = slab.hit(&eye, &p);
                    assert_eq!(shadow.hides(&p, &projected), exact, "at {p:?}");
                    hidden += usize::from(exact);
                    total += 1;
                }
            }
        }
        // The grid straddles the box's shadow.
        assert!(hidden > total / 20 && hidden < total / 2, "{hidden} of {total}");
    }

    #[test]
    fn hull_of_a_square_with_inner_points() {
        let mut points = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [0.5, 0.0],
            [0.2, 0.3],
            [1.0, 0.5],
        ];
        let hull = convex_hull(&mut points);
        assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    }
}
