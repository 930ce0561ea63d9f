//! The picture of one shelf plan: a top view of the support with known-free, occupied and
//! unknown space, the object boxes, the target's probability (the share of the target
//! samples' weight in each cell, under the prior of unseen objects the plan was made with,
//! those the plan reveals marked) and each planned move as a numbered arrow.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{PictureError, colour_of, register_fonts};
use crate::math::Point2;
use crate::planner::shelf::{ShelfObject, ShelfPlan};
use crate::world::{VoxelState, WorldModel};

/// Writes the top view of `plan` over `world` to `path` as PNG; `truth`, when known (the
/// simulator), is the target's real footprint, drawn dashed.
pub fn plan_picture(
    path: &Path,
    world: &WorldModel,
    extent: (Point2, Point2),
    objects: &[ShelfObject],
    plan: &ShelfPlan,
    truth: Option<&crate::perception::Rectangle>,
) -> Result<(), PictureError> {
    register_fonts();
    let fail = |e: String| PictureError::Draw {
        path: path.to_path_buf(),
        message: e,
    };
    let root = BitMapBackend::new(path, (900, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let (lo, hi) = extent;
    let pad = 0.05;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "plan: {} move(s), reveals {:.1}% of hidden target poses",
                plan.moves.len(),
                plan.info_gain * 100.0
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(34)
        .y_label_area_size(48)
        .build_cartesian_2d((lo.x - pad)..(hi.x + pad), (lo.y - pad)..(hi.y + pad))
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m), away from the camera")
        .disable_mesh()
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    // Columns: occupied if any voxel near the support is, else free if any is, else unknown.
    let res = world.resolution();
    let dims = world.dims();
    let o = world.origin();
    let z_top = ((0.12 - o.z) / res).ceil().clamp(1.0, dims[2] as f32) as u32;
    let z0 = ((res - o.z) / res).floor().clamp(0.0, dims[2] as f32) as u32;
    let mut cells = Vec::new();
    for y in 0..dims[1] {
        for x in 0..dims[0] {
            let (cx, cy) = (o.x + x as f32 * res, o.y + y as f32 * res);
            if cx < lo.x - pad || cx > hi.x + pad || cy < lo.y - pad || cy > hi.y + pad {
                continue;
            }
            let states: Vec<VoxelState> = (z0..z_top).map(|z| world.state([x, y, z])).collect();
            let colour = if states.contains(&VoxelState::Occupied) {
                RGBColor(90, 90, 90)
            } else if states.contains(&VoxelState::Free) {
                RGBColor(215, 240, 215)
            } else {
                RGBColor(200, 200, 210)
            };
            cells.push(Rectangle::new([(cx, cy), (cx + res, cy + res)], colour.filled()));
        }
    }
    chart.draw_series(cells).map_err(|e| fail(e.to_string()))?;
    // The target's probability: the share of the samples' weight in each cell, white to
    // dark red.
    let density = TargetDensity::of(&plan.samples, &plan.sample_weights, lo);
    chart
        .draw_series(density.cells().map(|(x, y, share)| {
            let t = share / density.max_share.max(f64::MIN_POSITIVE);
            let shade = |full: f64, none: f64| (none + (full - none) * t.sqrt()).round() as u8;
            Rectangle::new(
                [(x, y), (x + PROBABILITY_CELL, y + PROBABILITY_CELL)],
                RGBColor(shade(150.0, 255.0), shade(10.0, 235.0), shade(20.0, 225.0)).filled(),
            )
        }))
        .map_err(|e| fail(e.to_string()))?;
    chart
        .draw_series(
            plan.samples
                .iter()
                .filter(|(_, revealed)| *revealed)
                .map(|(c, _)| Circle::new((c.x, c.y), 2, RGBColor(20, 150, 40).filled())),
        )
        .map_err(|e| fail(e.to_string()))?;
    chart
        .draw_series(std::iter::once(Text::new(
            format!(
                "shading: target probability per {:.0} cm cell, darkest {:.1}%, with {:.1} unseen objects per m of hidden floor; green: this plan reveals",
                PROBABILITY_CELL * 100.0,
                density.max_share * 100.0,
                plan.hidden_density_per_m
            ),
            (lo.x - pad + 0.01, hi.y + pad - 0.01),
            ("sans-serif", 14).into_font().color(&BLACK),
        )))
        .map_err(|e| fail(e.to_string()))?;
    for (i, obj) in objects.iter().enumerate() {
        let colour = colour_of(i);
        let mut corners: Vec<(f32, f32)> = obj.footprint.corners().iter().map(|p| (p.x, p.y)).collect();
        corners.push(corners[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(corners, colour.stroke_width(3))))
            .map_err(|e| fail(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{}", obj.id),
                (obj.footprint.center.x, obj.footprint.center.y),
                ("sans-serif", 18).into_font().color(&BLACK),
            )))
            .map_err(|e| fail(e.to_string()))?;
    }
    if let Some(t) = truth {
        let red = RGBColor(220, 30, 30);
        let c = t.corners();
        // Dashed: every side in four pieces, every other one drawn.
        let dashes = (0..4).flat_map(|k| {
            let (a, b) = (c[k], c[(k + 1) % 4]);
            (0..4).step_by(2).map(move |i| {
                let (s, e) = (
                    a + (b - a) * (i as f32 / 4.0),
                    a + (b - a) * ((i + 1) as f32 / 4.0),
                );
                PathElement::new(vec![(s.x, s.y), (e.x, e.y)], red.stroke_width(3))
            })
        });
        chart.draw_series(dashes).map_err(|e| fail(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Text::new(
                "target (truth)",
                (t.center.x + 0.03, t.center.y),
                ("sans-serif", 15).into_font().color(&red),
            )))
            .map_err(|e| fail(e.to_string()))?;
    }
    for (n, m) in plan.moves.iter().enumerate() {
        let colour = RGBColor(30, 60, 200);
        let (a, b) = (m.from.center, m.to.center);
        let mut corners: Vec<(f32, f32)> = m.to.corners().iter().map(|p| (p.x, p.y)).collect();
        corners.push(corners[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(corners, colour.stroke_width(2))))
            .map_err(|e| fail(e.to_string()))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(a.x, a.y), (b.x, b.y)],
                colour.stroke_width(3),
            )))
            .map_err(|e| fail(e.to_string()))?;
        let d = b - a;
        let len = d.norm().max(1e-6);
        let (u, v) = (d / len, nalgebra::Vector2::new(-d.y, d.x) / len);
        let head = |s: f32| b - u * 0.02 + v * s;
        let (h1, h2) = (head(0.012), head(-0.012));
        chart
            .draw_series(std::iter::once(Polygon::new(
                vec![(b.x, b.y), (h1.x, h1.y), (h2.x, h2.y)],
                colour.filled(),
            )))
            .map_err(|e| fail(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!(
                    "{} {}",
                    n + 1,
                    if matches!(m.kind, crate::planner::shelf::MoveKind::Push) {
                        "push"
                    } else {
                        "pick"
                    }
                ),
                ((a.x + b.x) / 2.0, (a.y + b.y) / 2.0 + 0.015),
                ("sans-serif", 16).into_font().color(&colour),
            )))
            .map_err(|e| fail(e.to_string()))?;
    }
    root.present().map_err(|e| fail(e.to_string()))
}

/// The side of a cell of the target's probability, metres.
pub const PROBABILITY_CELL: f32 = 0.02;

/// The share of the target samples' weight in each [`PROBABILITY_CELL`] of the support: the
/// target's posterior.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetDensity {
    origin: Point2,
    weights: std::collections::BTreeMap<(i32, i32), f64>,
    total: f64,
    /// The largest share of one cell.
    pub max_share: f64,
}

impl TargetDensity {
    /// The density of `samples` (centre, revealed by the plan) weighted by `weights` (one
    /// per sample; a sample without one weighs 1), cells counted from `origin`.
    pub fn of(samples: &[(Point2, bool)], weights: &[f64], origin: Point2) -> Self {
        let mut cells = std::collections::BTreeMap::new();
        let mut total = 0.0;
        for (k, (c, _)) in samples.iter().enumerate() {
            let key = (
                ((c.x - origin.x) / PROBABILITY_CELL).floor() as i32,
                ((c.y - origin.y) / PROBABILITY_CELL).floor() as i32,
            );
            let w = weights.get(k).copied().unwrap_or(1.0);
            *cells.entry(key).or_insert(0.0) += w;
            total += w;
        }
        let max = cells.values().copied().fold(0.0, f64::max);
        Self {
            origin,
            weights: cells,
            total,
            max_share: if total > 0.0 { max / total } else { 0.0 },
        }
    }

    /// Every cell holding a sample: its lower corner and its share of the samples.
    pub fn cells(&self) -> impl Iterator<Item = (f32, f32, f64)> + '_ {
        self.weights.iter().map(|(&(i, j), &w)| {
            (
                self.origin.x + i as f32 * PROBABILITY_CELL,
                self.origin.y + j as f32 * PROBABILITY_CELL,
                if self.total > 0.0 { w / self.total } else { 0.0 },
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three samples in one cell and one far from them, none revealed.
    fn four_samples() -> Vec<(Point2, bool)> {
        [(0.005, 0.491), (0.011, 0.495), (0.015, 0.499), (0.2, 0.7)]
            .iter()
            .map(|&(x, y)| (Point2::new(x, y), false))
            .collect()
    }

    #[test]
    fn issue_16_the_target_probability_sums_to_one_and_follows_the_samples() {
        let origin = Point2::new(-0.4, 0.35);
        let samples = four_samples();
        let d = TargetDensity::of(&samples, &[], origin);
        let cells: Vec<_> = d.cells().collect();
        assert_eq!(cells.len(), 2, "{cells:?}");
        let sum: f64 = cells.iter().map(|c| c.2).sum();
        assert!((sum - 1.0).abs() < 1e-12);
        assert!((d.max_share - 0.75).abs() < 1e-12);
        let dense = cells.iter().find(|c| (c.2 - 0.75).abs() < 1e-12).unwrap();
        assert!(
            dense.0 <= 0.005 && 0.005 < dense.0 + PROBABILITY_CELL,
            "{dense:?}"
        );
        assert!(
            dense.1 <= 0.491 && 0.499 < dense.1 + PROBABILITY_CELL,
            "{dense:?}"
        );
        assert_eq!(TargetDensity::of(&[], &[], origin).max_share, 0.0);
    }

    #[test]
    fn issue_16_the_target_probability_follows_the_prior_of_unseen_objects() {
        let origin = Point2::new(-0.4, 0.35);
        let samples = four_samples();
        // The lone sample in its cell weighing 3 (the three others 1 each) takes half.
        let d = TargetDensity::of(&samples, &[1.0, 1.0, 1.0, 3.0], origin);
        assert!((d.max_share - 0.5).abs() < 1e-12, "{d:?}");
        let far = d
            .cells()
            .find(|c| c.0 <= 0.2 && 0.2 < c.0 + PROBABILITY_CELL)
            .unwrap();
        assert!((far.2 - 0.5).abs() < 1e-12, "{far:?}");
    }
}
