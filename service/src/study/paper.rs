//! The paper's Section IV setups (Figs. 2-5), run on our planner and drawn as figures.

use std::collections::BTreeSet;

use rummage_schemas::study::GridSummaryLine;

use super::grid::{GridPlanner, GridStudy, Placements};
use super::plot::{Figure, Panel, Series};
use crate::planner::grid::{Board, GridError};
use crate::planner::{ExploreConfig, Strategy};

/// One figure and the study lines behind it.
#[derive(Debug, Clone)]
pub struct PaperFigure {
    /// The chart(s).
    pub figure: Figure,
    /// Every summary line the figure was drawn from.
    pub lines: Vec<GridSummaryLine>,
}

fn study(
    rows: usize,
    cols: usize,
    objects: Vec<usize>,
    per_count: usize,
    strategy: Strategy,
    base: &ExploreConfig,
    seed: u64,
) -> Result<GridStudy, GridError> {
    Ok(GridStudy {
        board: Board::new(rows, cols)?,
        planner: GridPlanner::Search,
        explore: ExploreConfig { strategy, ..*base },
        placements: Placements::Random { objects, per_count },
        seed,
    })
}

fn summarise(study: &GridStudy, progress: &mut dyn FnMut()) -> Result<Vec<GridSummaryLine>, GridError> {
    Ok(study
        .run(progress)?
        .iter()
        .map(|count| count.to_line(study))
        .collect())
}

fn series(name: &str, lines: &[GridSummaryLine], y: impl Fn(&GridSummaryLine) -> f64) -> Series {
    Series {
        name: name.to_string(),
        points: lines.iter().map(|l| (l.objects as f64, y(l))).collect(),
    }
}

fn adaptive(initial: usize) -> Strategy {
    Strategy::Adaptive { initial, cap: None }
}

/// The setups, each with the explorations it runs (for progress).
pub fn total_runs() -> usize {
    4 * 5 + 2 * 11 * 50 + 2 * 15 * 20
}

/// Fig. 2: 3x4, 5 objects, 5 placements; actions and planning time against H0 = 1..4.
pub fn fig2(base: &ExploreConfig, seed: u64, progress: &mut dyn FnMut()) -> Result<PaperFigure, GridError> {
    let mut lines = Vec::new();
    for h0 in 1..=4 {
        let s = study(3, 4, vec![5], 5, adaptive(h0), base, seed)?;
        lines.extend(summarise(&s, progress)?);
    }
    let by_h0 = |y: fn(&GridSummaryLine) -> f64| -> Vec<(f64, f64)> {
        lines.iter().map(|l| (l.horizon as f64, y(l))).collect()
    };
    let figure = Figure {
        stem: "fig2_initial_horizon".into(),
        panels: vec![
            Panel {
                title: "3x4, 5 objects: actions vs H0".into(),
                x_label: "initial horizon H0".into(),
                y_label: "mean actions to explore".into(),
                series: vec![Series {
                    name: "adaptive".into(),
                    points: by_h0(|l| l.mean_actions),
                }],
            },
            Panel {
                title: "3x4, 5 objects: planning time vs H0".into(),
                x_label: "initial horizon H0".into(),
                y_label: "mean planning time per exploration (ms)".into(),
                series: vec![Series {
                    name: "adaptive".into(),
                    points: by_h0(|l| l.mean_plan_ms),
                }],
            },
        ],
    };
    Ok(PaperFigure { figure, lines })
}

/// Fig. 3: 3x4, H0 = 2, 50 placements; random / adaptive action ratio against objects.
pub fn fig3(base: &ExploreConfig, seed: u64, progress: &mut dyn FnMut()) -> Result<PaperFigure, GridError> {
    let objects: Vec<usize> = (1..=11).collect();
    let adaptive_lines = summarise(
        &study(3, 4, objects.clone(), 50, adaptive(2), base, seed)?,
        progress,
    )?;
    let random_lines = summarise(
        &study(3, 4, objects, 50, Strategy::Random { horizon: 2 }, base, seed)?,
        progress,
    )?;
    let ratio: Vec<(f64, f64)> = adaptive_lines
        .iter()
        .zip(&random_lines)
        .filter(|(a, _)| a.mean_actions > 0.0)
        .map(|(a, r)| (a.objects as f64, r.mean_actions / a.mean_actions))
        .collect();
    let figure = Figure {
        stem: "fig3_random_ratio".into(),
        panels: vec![
            Panel {
                title: "3x4, H = 2: random / adaptive actions".into(),
                x_label: "objects".into(),
                y_label: "action ratio".into(),
                series: vec![Series {
                    name: "random / adaptive".into(),
                    points: ratio,
                }],
            },
            Panel {
                title: "3x4, H = 2: mean actions".into(),
                x_label: "objects".into(),
                y_label: "mean actions".into(),
                series: vec![
                    series("adaptive", &adaptive_lines, |l| l.mean_actions),
                    series("random", &random_lines, |l| l.mean_actions),
                ],
            },
        ],
    };
    let lines = adaptive_lines.into_iter().chain(random_lines).collect();
    Ok(PaperFigure { figure, lines })
}

/// Figs. 4 and 5: 4x4, 20 placements; adaptive (H0 = 1) against fixed H = 1 (actions and
/// unexplored cells), and how often each horizon produced the adaptive plan.
pub fn fig4_fig5(
    base: &ExploreConfig,
    seed: u64,
    progress: &mut dyn FnMut(),
) -> Result<[PaperFigure; 2], GridError> {
    let objects: Vec<usize> = (1..=15).collect();
    let adaptive_lines = summarise(
        &study(4, 4, objects.clone(), 20, adaptive(1), base, seed)?,
        progress,
    )?;
    let fixed_lines = summarise(
        &study(4, 4, objects, 20, Strategy::Fixed { horizon: 1 }, base, seed)?,
        progress,
    )?;
    let fig4 = Figure {
        stem: "fig4_adaptive_vs_fixed".into(),
        panels: vec![
            Panel {
                title: "4x4: actions".into(),
                x_label: "objects".into(),
                y_label: "mean actions".into(),
                series: vec![
                    series("adaptive", &adaptive_lines, |l| l.mean_actions),
                    series("fixed H = 1", &fixed_lines, |l| l.mean_actions),
                ],
            },
            Panel {
                title: "4x4: unexplored cells".into(),
                x_label: "objects".into(),
                y_label: "mean unexplored cells".into(),
                series: vec![
                    series("adaptive", &adaptive_lines, |l| l.mean_unknown),
                    series("fixed H = 1", &fixed_lines, |l| l.mean_unknown),
                ],
            },
        ],
    };
    let horizons: BTreeSet<usize> = adaptive_lines
        .iter()
        .flat_map(|l| l.horizon_use.keys().filter_map(|k| k.parse().ok()))
        .collect();
    let fig5 = Figure {
        stem: "fig5_horizon_use".into(),
        panels: vec![Panel {
            title: "4x4, H0 = 1: plans per horizon".into(),
            x_label: "objects".into(),
            y_label: "mean plans per exploration".into(),
            series: horizons
                .iter()
                .map(|h| {
                    series(&format!("H = {h}"), &adaptive_lines, |l| {
                        l.horizon_use.get(&h.to_string()).copied().unwrap_or(0) as f64
                            / l.placements.max(1) as f64
                    })
                })
                .collect(),
        }],
    };
    let fig4_lines = adaptive_lines.iter().cloned().chain(fixed_lines).collect();
    Ok([
        PaperFigure {
            figure: fig4,
            lines: fig4_lines,
        },
        PaperFigure {
            figure: fig5,
            lines: adaptive_lines,
        },
    ])
}
