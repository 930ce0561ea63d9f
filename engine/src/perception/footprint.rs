//! Footprints on the support: the 2D convex hull and its minimum-area enclosing rectangle
//! (rotating calipers: the best rectangle has a side on a hull edge).

use crate::math::{Point2, Vector2};

/// A rectangle on the support: centre, half-extents along its axes, yaw of its first axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rectangle {
    /// Centre, support-frame x, y.
    pub center: Point2,
    /// Full extent along the first axis (at `yaw`) and the second.
    pub size: Vector2,
    /// Angle of the first axis from support x, radians, in (-π/2, π/2].
    pub yaw: f32,
}

impl Rectangle {
    /// Unit vectors of the two axes.
    pub fn axes(&self) -> (Vector2, Vector2) {
        let (s, c) = self.yaw.sin_cos();
        (Vector2::new(c, s), Vector2::new(-s, c))
    }

    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Point2; 4] {
        let (u, v) = self.axes();
        let (hu, hv) = (u * self.size.x / 2.0, v * self.size.y / 2.0);
        [
            self.center - hu - hv,
            self.center + hu - hv,
            self.center + hu + hv,
            self.center - hu + hv,
        ]
    }

    /// Whether `p` lies in the rectangle or on its edge.
    pub fn contains(&self, p: &Point2) -> bool {
        let (u, v) = self.axes();
        let d = p - self.center;
        d.dot(&u).abs() <= self.size.x / 2.0 && d.dot(&v).abs() <= self.size.y / 2.0
    }

    /// How far `p` lies outside the rectangle (0 inside or on it).
    pub fn distance_to(&self, p: &Point2) -> f32 {
        let (u, v) = self.axes();
        let d = p - self.center;
        let outside = |along: f32, size: f32| (along.abs() - size / 2.0).max(0.0);
        Vector2::new(outside(d.dot(&u), self.size.x), outside(d.dot(&v), self.size.y)).norm()
    }
}

fn cross(o: &Point2, a: &Point2, b: &Point2) -> f32 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull, counter-clockwise, by Andrew's monotone chain.
pub fn convex_hull(points: &[Point2]) -> Vec<Point2> {
    let mut sorted: Vec<Point2> = points
        .iter()
        .copied()
        .filter(|p| p.x.is_finite() && p.y.is_finite())
        .collect();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    sorted.dedup();
    if sorted.len() < 3 {
        return sorted;
    }
    let mut hull: Vec<Point2> = Vec::with_capacity(2 * sorted.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point2>> = if pass == 0 {
            Box::new(sorted.iter())
        } else {
            Box::new(sorted.iter().rev())
        };
        for p in iter {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

/// `yaw` brought into (-π/2, π/2], the range of every [`Rectangle::yaw`] (a rectangle
/// turned by π is the same rectangle).
pub fn footprint_yaw(mut yaw: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    while yaw > FRAC_PI_2 {
        yaw -= PI;
    }
    while yaw <= -FRAC_PI_2 {
        yaw += PI;
    }
    yaw
}

fn normalise_yaw(yaw: f32, mut size: Vector2) -> (f32, Vector2) {
    use std::f32::consts::FRAC_PI_2;
    let mut yaw = footprint_yaw(yaw);
    // Prefer the axis closest to support x as the first one.
    if yaw.abs() > std::f32::consts::FRAC_PI_4 {
        yaw = if yaw > 0.0 {
            yaw - FRAC_PI_2
        } else {
            yaw + FRAC_PI_2
        };
        size = Vector2::new(size.y, size.x);
    }
    (yaw, size)
}

/// The minimum-area rectangle around `points`; `None` for no points.
pub fn min_area_rectangle(points: &[Point2]) -> Option<Rectangle> {
    let hull = convex_hull(points);
    match hull.len() {
        0 => return None,
        1 | 2 => {
            let a = hull[0];
            let b = *hull.last()?;
            let d = b - a;
            let len = d.norm();
            let yaw = if len > 0.0 { d.y.atan2(d.x) } else { 0.0 };
            let (yaw, size) = normalise_yaw(yaw, Vector2::new(len, 0.0));
            return Some(Rectangle {
                center: nalgebra::center(&a, &b),
                size,
                yaw,
            });
        }
        _ => {}
    }
    let mut best: Option<(f32, Rectangle)> = None;
    for i in 0..hull.len() {
        let edge = hull[(i + 1) % hull.len()] - hull[i];
        if edge.norm() < 1e-9 {
            continue;
        }
        let u = edge.normalize();
        let v = Vector2::new(-u.y, u.x);
        let (mut u0, mut u1, mut v0, mut v1) =
            (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
        for p in &hull {
            let (a, b) = (p.coords.dot(&u), p.coords.dot(&v));
            u0 = u0.min(a);
            u1 = u1.max(a);
            v0 = v0.min(b);
            v1 = v1.max(b);
        }
        let area = (u1 - u0) * (v1 - v0);
        if best.as_ref().is_none_or(|(a, _)| area < *a) {
            let center = Point2::from(u * (u0 + u1) / 2.0 + v * (v0 + v1) / 2.0);
            let (yaw, size) = normalise_yaw(u.y.atan2(u.x), Vector2::new(u1 - u0, v1 - v0));
            best = Some((area, Rectangle { center, size, yaw }));
        }
    }
    best.map(|(_, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_points_distance_to_a_rectangle_is_how_far_it_lies_outside() {
        // 0.2 along its first axis (at 90°: support y) and 0.1 along its second (-x).
        let r = Rectangle {
            center: Point2::new(1.0, 2.0),
            size: Vector2::new(0.2, 0.1),
            yaw: std::f32::consts::FRAC_PI_2,
        };
        let near = |p: (f32, f32), d: f32| {
            let got = r.distance_to(&Point2::new(p.0, p.1));
            assert!((got - d).abs() < 1e-5, "{p:?}: {got} for {d}");
        };
        near((1.0, 2.0), 0.0);
        near((1.05, 2.1), 0.0); // on the corner
        near((1.0, 2.3), 0.2);
        near((1.15, 2.0), 0.1);
        near((0.85, 1.9), 0.1);
        near((1.08, 2.14), 0.05); // past the corner (1.05, 2.1) by 0.03 and 0.04
    }

    #[test]
    fn min_area_rectangle_recovers_a_rotated_rectangle() {
        let (yaw, w, d) = (0.4f32, 0.3f32, 0.1f32);
        let (s, c) = yaw.sin_cos();
        let mut points = Vec::new();
        for i in 0..=30 {
            for j in 0..=10 {
                let (a, b) = (i as f32 / 30.0 * w - w / 2.0, j as f32 / 10.0 * d - d / 2.0);
                points.push(Point2::new(0.5 + a * c - b * s, 0.2 + a * s + b * c));
            }
        }
        let r = min_area_rectangle(&points).unwrap();
        assert!((r.yaw - yaw).abs() < 1e-3, "yaw {}", r.yaw);
        assert!(
            (r.size.x - w).abs() < 1e-3 && (r.size.y - d).abs() < 1e-3,
            "{:?}",
            r.size
        );
        assert!((r.center - Point2::new(0.5, 0.2)).norm() < 1e-3);
    }

    #[test]
    fn hull_of_a_square_with_interior_points() {
        let mut pts = vec![
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
        ];
        pts.push(Point2::new(0.5, 0.5));
        pts.push(Point2::new(0.2, 0.7));
        assert_eq!(convex_hull(&pts).len(), 4);
    }
}
