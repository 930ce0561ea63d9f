//! `rummage grid-study`: the paper's grid experiments from the command line.

use std::io::Write;
use std::path::{Path, PathBuf};

use rummage_schemas::study::GridSummaryLine;

use super::args::{GridStudyArgs, PlannerKind};
use super::error::CliError;
use super::progress::Progress;
use super::report::json_line;
use crate::planner::grid::Board;
use crate::planner::{ExploreConfig, SearchLimits, Strategy};
use crate::study::grid::{GridStudy, Placements};
use crate::study::paper;
use crate::study::plot::{Figure, Panel, Series, write_figure};

fn strategy(args: &GridStudyArgs) -> Strategy {
    let horizon = usize::from(args.horizon);
    match args.planner {
        PlannerKind::Adaptive => Strategy::Adaptive {
            initial: horizon,
            cap: args.max_horizon.map(usize::from),
        },
        PlannerKind::Fixed => Strategy::Fixed { horizon },
        PlannerKind::Random => Strategy::Random { horizon },
        PlannerKind::Greedy => Strategy::GREEDY,
    }
}

fn explore_config(args: &GridStudyArgs) -> ExploreConfig {
    ExploreConfig {
        strategy: strategy(args),
        limits: SearchLimits {
            max_expansions: args.max_expansions,
            ..SearchLimits::default()
        },
        max_actions: args.max_actions,
    }
}

fn read_placements(path: &Path) -> Result<Vec<Vec<usize>>, CliError> {
    let bytes = std::fs::read(path).map_err(|source| CliError::PlacementsUnreadable {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_slice(&bytes).map_err(|e| CliError::PlacementsMalformed {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Runs `rummage grid-study`, printing to `out`.
pub fn run(args: &GridStudyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let board = Board::new(args.rows, args.cols)?;
    if args.paper_figures {
        return paper_figures(args, out);
    }
    let placements = match &args.placements_file {
        Some(path) => Placements::Given(read_placements(path)?),
        None => Placements::Random {
            objects: args.objects.0.clone(),
            per_count: args.placements,
        },
    };
    let study = GridStudy {
        board,
        explore: explore_config(args),
        placements,
        seed: args.seed,
    };
    let mut progress = Progress::new(study.total_runs()?, "exploring");
    let counts = study.run(|| progress.tick())?;
    progress.finish();

    let lines: Vec<GridSummaryLine> = counts.iter().map(|c| c.to_line(&study)).collect();
    if args.json {
        for (count, line) in counts.iter().zip(&lines) {
            if args.per_placement {
                for run in &count.runs {
                    json_line(out, &run.to_line())?;
                }
            }
            json_line(out, line)?;
        }
    } else {
        write_table(out, &lines)?;
    }
    if let Some(dir) = &args.plot {
        let figure = study_figure(&lines);
        let paths = write_figure(dir, &figure)?;
        report_paths(out, args.json, &paths)?;
    }
    Ok(())
}

fn report_paths(out: &mut dyn Write, json: bool, paths: &[PathBuf]) -> Result<(), CliError> {
    if !json {
        for path in paths {
            writeln!(out, "wrote {}", path.display())?;
        }
    }
    Ok(())
}

fn study_figure(lines: &[GridSummaryLine]) -> Figure {
    let name = lines.first().map_or("planner", |l| l.planner.as_str());
    let stem = lines.first().map_or_else(
        || "grid_study".to_string(),
        |l| format!("grid_study_{}x{}_{}_h{}", l.rows, l.cols, l.planner, l.horizon),
    );
    let series = |y: fn(&GridSummaryLine) -> f64| {
        vec![Series {
            name: name.to_string(),
            points: lines.iter().map(|l| (l.objects as f64, y(l))).collect(),
        }]
    };
    Figure {
        stem,
        panels: vec![
            Panel {
                title: "actions".into(),
                x_label: "objects".into(),
                y_label: "mean actions".into(),
                series: series(|l| l.mean_actions),
            },
            Panel {
                title: "unexplored cells".into(),
                x_label: "objects".into(),
                y_label: "mean unknown cells".into(),
                series: series(|l| l.mean_unknown),
            },
        ],
    }
}

fn write_table(out: &mut dyn Write, lines: &[GridSummaryLine]) -> Result<(), CliError> {
    writeln!(
        out,
        "{:>4} {:>8} {:>3} {:>7} {:>9} {:>9} {:>9} {:>11}  {:<24} horizons used",
        "grid",
        "planner",
        "H",
        "objects",
        "actions",
        "unknown",
        "complete",
        "plan ms",
        "ends (expl/stuck/none/cap)"
    )?;
    for l in lines {
        let end = |k: &str| l.ends.get(k).copied().unwrap_or(0);
        let ends = format!(
            "{}/{}/{}/{}",
            end("explored"),
            end("no_moves_left"),
            end("no_informative_sequence"),
            end("action_cap")
        );
        let horizons: Vec<String> = l.horizon_use.iter().map(|(h, n)| format!("H{h}:{n}")).collect();
        writeln!(
            out,
            "{:>4} {:>8} {:>3} {:>7} {:>9.2} {:>9.2} {:>8.0}% {:>11.3}  {:<24} {}",
            format!("{}x{}", l.rows, l.cols),
            l.planner,
            l.horizon,
            l.objects,
            l.mean_actions,
            l.mean_unknown,
            l.complete_fraction * 100.0,
            l.mean_plan_ms,
            ends,
            horizons.join(" ")
        )?;
    }
    Ok(())
}

fn paper_figures(args: &GridStudyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let base = explore_config(args);
    let dir = args
        .plot
        .clone()
        .unwrap_or_else(|| PathBuf::from("paper-figures"));
    let mut progress = Progress::new(paper::total_runs(), "paper figures");
    let mut tick = || progress.tick();
    let fig2 = paper::fig2(&base, args.seed, &mut tick)?;
    let fig3 = paper::fig3(&base, args.seed, &mut tick)?;
    let [fig4, fig5] = paper::fig4_fig5(&base, args.seed, &mut tick)?;
    progress.finish();
    for figure in [&fig2, &fig3, &fig4, &fig5] {
        if args.json {
            for line in &figure.lines {
                json_line(out, line)?;
            }
        } else {
            writeln!(out, "{}", figure.figure.stem)?;
            write_table(out, &figure.lines)?;
        }
        let paths = write_figure(&dir, &figure.figure)?;
        report_paths(out, args.json, &paths)?;
    }
    Ok(())
}
