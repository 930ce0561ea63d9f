//! The little geometry the shelf planner needs: rectangles on the support (separating
//! axes), segments against upright boxes (slabs), and a low-discrepancy sequence.

use crate::math::{Point2, Point3, Vector2, Vector3};
use crate::perception::{Rectangle, footprint_yaw};
use crate::world::UprightBox;

/// A footprint with its axes worked out once (the hot loops test thousands of them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb2 {
    /// Centre.
    pub center: Point2,
    /// First axis.
    pub u: Vector2,
    /// Second axis.
    pub v: Vector2,
    /// Half extents along `u` and `v`.
    pub half: Vector2,
}

impl From<&Rectangle> for Obb2 {
    fn from(r: &Rectangle) -> Self {
        let (u, v) = r.axes();
        Self {
            center: r.center,
            u,
            v,
            half: r.size / 2.0,
        }
    }
}

impl Obb2 {
    /// Whether the two overlap, each grown by `margin` (separating axes, after a quick
    /// test of their bounding circles).
    pub fn overlaps(&self, b: &Obb2, margin: f32) -> bool {
        self.overlaps_within(b, margin, self.reach(b, margin))
    }

    /// How far apart two centres may lie for [`Self::overlaps`] to need its axes: the
    /// bounding circles' radii, grown by `margin`.
    pub fn reach(&self, b: &Obb2, margin: f32) -> f32 {
        self.half.norm() + b.half.norm() + 2.0 * margin * std::f32::consts::SQRT_2
    }

    /// [`Self::overlaps`] with its [`Self::reach`] worked out before (the same for every
    /// pair of the same sizes).
    pub fn overlaps_within(&self, b: &Obb2, margin: f32, reach: f32) -> bool {
        let d = b.center - self.center;
        if d.norm_squared() > reach * reach {
            return false;
        }
        for axis in [self.u, self.v, b.u, b.v] {
            let ra = (self.half.x + margin) * self.u.dot(&axis).abs()
                + (self.half.y + margin) * self.v.dot(&axis).abs();
            let rb = (b.half.x + margin) * b.u.dot(&axis).abs() + (b.half.y + margin) * b.v.dot(&axis).abs();
            if d.dot(&axis).abs() > ra + rb {
                return false;
            }
        }
        true
    }

    /// Whether `p` lies inside.
    pub fn contains(&self, p: &Point2) -> bool {
        let d = p - self.center;
        d.dot(&self.u).abs() <= self.half.x && d.dot(&self.v).abs() <= self.half.y
    }

    /// Axis-aligned bounds.
    pub fn bounds(&self) -> (Point2, Point2) {
        let e = Vector2::new(
            self.half.x * self.u.x.abs() + self.half.y * self.v.x.abs(),
            self.half.x * self.u.y.abs() + self.half.y * self.v.y.abs(),
        );
        (self.center - e, self.center + e)
    }
}

/// Whether two footprints overlap, each grown by `margin` on every side (separating axis
/// theorem on their four edge normals).
pub fn footprints_overlap(a: &Rectangle, b: &Rectangle, margin: f32) -> bool {
    Obb2::from(a).overlaps(&Obb2::from(b), margin)
}

/// An upright box prepared for segment tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slab {
    center: Point3,
    cos: f32,
    sin: f32,
    half: Vector3,
}

impl Slab {
    /// `p` in the box's frame, for [`Slab::hit_local`].
    pub fn in_box_frame(&self, p: &Point3) -> Vector3 {
        self.local(p)
    }
}

impl From<&UprightBox> for Slab {
    fn from(b: &UprightBox) -> Self {
        let (sin, cos) = b.yaw.sin_cos();
        Self {
            center: b.center,
            cos,
            sin,
            half: b.size / 2.0,
        }
    }
}

impl Slab {
    fn local(&self, p: &Point3) -> Vector3 {
        let d = p - self.center;
        Vector3::new(
            self.cos * d.x + self.sin * d.y,
            -self.sin * d.x + self.cos * d.y,
            d.z,
        )
    }

    /// Whether the segment `from`..`to` passes through the box.
    pub fn hit(&self, from: &Point3, to: &Point3) -> bool {
        self.hit_local(&self.local(from), to)
    }

    /// [`Slab::hit`] from a start point already in the box's frame ([`Slab::in_box_frame`]).
    pub fn hit_local(&self, a: &Vector3, to: &Point3) -> bool {
        let b = self.local(to);
        let a = *a;
        let dir = b - a;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for k in 0..3 {
            if dir[k].abs() < 1e-12 {
                if a[k].abs() > self.half[k] {
                    return false;
                }
                continue;
            }
            let inv = 1.0 / dir[k];
            let (p, q) = ((-self.half[k] - a[k]) * inv, (self.half[k] - a[k]) * inv);
            t0 = t0.max(p.min(q));
            t1 = t1.min(p.max(q));
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}

/// Whether footprint `r` lies inside the axis-aligned `lo..hi`.
pub fn inside(r: &Rectangle, lo: &Point2, hi: &Point2) -> bool {
    r.corners()
        .iter()
        .all(|c| c.x >= lo.x && c.x <= hi.x && c.y >= lo.y && c.y <= hi.y)
}

/// The straight corridor a front grasp of footprint `r` takes from the support's front
/// edge at `front` (the camera side) to `r`: as wide as `r`'s axis-aligned bounds; `None`
/// when `r` reaches the front edge.
pub fn approach_corridor(r: &Rectangle, front: f32) -> Option<Rectangle> {
    let c = r.corners();
    let (lo, hi) = c.iter().fold((c[0], c[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    (lo.y > front).then(|| Rectangle {
        center: Point2::new((lo.x + hi.x) / 2.0, (front + lo.y) / 2.0),
        size: Vector2::new(hi.x - lo.x, lo.y - front),
        yaw: 0.0,
    })
}

/// The rectangle swept by `r` sliding to `to` (its centre): one rectangle along the slide,
/// as long as the slide plus `r`'s extent along it and as wide as `r`'s extent across it
/// (exact for slides along one of `r`'s axes; a slide at an angle to them, such as a turned
/// box pushed along the support's x, sweeps a hexagon inside it).
pub fn swept(r: &Rectangle, to: &Point2) -> Rectangle {
    let d = to - r.center;
    let length = d.norm();
    if length < 1e-6 {
        return *r;
    }
    let along = d / length;
    let across = Vector2::new(-along.y, along.x);
    let (u, v) = r.axes();
    let extent = |a: &Vector2| r.size.x * u.dot(a).abs() + r.size.y * v.dot(a).abs();
    Rectangle {
        center: nalgebra::center(&r.center, to),
        size: Vector2::new(extent(&along) + length, extent(&across)),
        yaw: footprint_yaw(along.y.atan2(along.x)),
    }
}

/// Whether the segment `from`..`to` passes through `shape` (slab test in its frame).
pub fn segment_hits(shape: &UprightBox, from: &Point3, to: &Point3) -> bool {
    Slab::from(shape).hit(from, to)
}

/// The `index`-th point of the Halton sequence in base `base`, in [0, 1).
pub fn halton(mut index: u64, base: u64) -> f32 {
    let (mut f, mut r) = (1.0f64, 0.0f64);
    while index > 0 {
        f /= base as f64;
        r += f * (index % base) as f64;
        index /= base;
    }
    r as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_overlap_by_separating_axes() {
        let a = Rectangle {
            center: Point2::new(0.0, 0.0),
            size: Vector2::new(0.2, 0.1),
            yaw: 0.0,
        };
        let b = Rectangle {
            center: Point2::new(0.15, 0.0),
            size: Vector2::new(0.1, 0.1),
            yaw: 0.7,
        };
        assert!(footprints_overlap(&a, &b, 0.0));
        let c = Rectangle {
            center: Point2::new(0.3, 0.0),
            ..b
        };
        assert!(!footprints_overlap(&a, &c, 0.0));
        assert!(footprints_overlap(&a, &c, 0.1));
    }

    /// A slide along the rectangle's own axis sweeps exactly the rectangle grown by the
    /// slide; a slide at an angle sweeps a rectangle along the slide that holds every corner
    /// of the start and the end, and no more than the rectangle's extent across it.
    #[test]
    fn a_slide_sweeps_one_rectangle_along_it() {
        let r = Rectangle {
            center: Point2::new(0.1, 0.5),
            size: Vector2::new(0.1, 0.06),
            yaw: 0.3,
        };
        let (u, _) = r.axes();
        let along = swept(&r, &(r.center + u * 0.2));
        assert!((along.size - Vector2::new(0.3, 0.06)).norm() < 1e-5, "{along:?}");
        assert!((along.yaw - 0.3).abs() < 1e-5);

        let turned = Rectangle {
            yaw: std::f32::consts::FRAC_PI_4,
            size: Vector2::new(0.08, 0.08),
            ..r
        };
        for d in [
            Vector2::new(0.2, 0.0),
            Vector2::new(-0.15, 0.0),
            Vector2::new(0.0, 0.1),
        ] {
            let end = Rectangle {
                center: turned.center + d,
                ..turned
            };
            let sweep = swept(&turned, &end.center);
            let o = Obb2::from(&Rectangle {
                size: sweep.size + Vector2::repeat(1e-4),
                ..sweep
            });
            for c in turned.corners().iter().chain(end.corners().iter()) {
                assert!(o.contains(c), "{d:?}: corner {c:?} outside {sweep:?}");
            }
            let across = 0.08 * std::f32::consts::SQRT_2;
            assert!((sweep.size.y - across).abs() < 1e-4, "{d:?}: {sweep:?}");
            assert!(sweep.yaw > -std::f32::consts::FRAC_PI_2 && sweep.yaw <= std::f32::consts::FRAC_PI_2);
        }
    }

    #[test]
    fn segments_against_boxes() {
        let b = UprightBox {
            center: Point3::new(0.0, 0.5, 0.1),
            size: Vector3::new(0.1, 0.1, 0.2),
            yaw: 0.3,
        };
        assert!(segment_hits(
            &b,
            &Point3::new(0.0, 0.0, 0.1),
            &Point3::new(0.0, 1.0, 0.1)
        ));
        assert!(!segment_hits(
            &b,
            &Point3::new(0.3, 0.0, 0.1),
            &Point3::new(0.3, 1.0, 0.1)
        ));
        assert!(!segment_hits(
            &b,
            &Point3::new(0.0, 0.0, 0.1),
            &Point3::new(0.0, 0.3, 0.1)
        ));
    }

    #[test]
    fn halton_fills_the_unit_interval() {
        assert_eq!(halton(1, 2), 0.5);
        assert_eq!(halton(2, 2), 0.25);
        assert!((halton(1, 3) - 1.0 / 3.0).abs() < 1e-6);
    }
}
