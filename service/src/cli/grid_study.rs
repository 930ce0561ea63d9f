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
use crate::study::grid::{GridCount, GridPlanner, GridStudy, Placements};
use crate::study::paper;
use crate::study::plot::{Figure, Panel, Series, write_figure};

fn strategy(args: &GridStudyArgs, planner: PlannerKind) -> (GridPlanner, Strategy) {
    let horizon = usize::from(args.horizon);
    let adaptive = Strategy::Adaptive {
        initial: horizon,
        cap: args.max_horizon.map(usize::from),
    };
    match planner {
        PlannerKind::Adaptive => (GridPlanner::Search, adaptive),
        PlannerKind::Fixed => (GridPlanner::Search, Strategy::Fixed { horizon }),
        PlannerKind::Random => (GridPlanner::Search, Strategy::Random { horizon }),
        PlannerKind::Greedy => (GridPlanner::Search, Strategy::GREEDY),
        PlannerKind::Belief => (GridPlanner::Belief, adaptive),
        PlannerKind::Oracle => (GridPlanner::Oracle, adaptive),
    }
}

fn explore_config(args: &GridStudyArgs, strategy: Strategy) -> ExploreConfig {
    ExploreConfig {
        strategy,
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
    let mut planners = args.planner.clone();
    planners.dedup();
    let studies: Vec<GridStudy> = planners
        .iter()
        .map(|&kind| {
            let (planner, strategy) = strategy(args, kind);
            GridStudy {
                board,
                planner,
                explore: explore_config(args, strategy),
                placements: placements.clone(),
                seed: args.seed,
            }
        })
        .collect();
    let total = studies
        .iter()
        .map(GridStudy::total_runs)
        .sum::<Result<usize, _>>()?;
    let mut progress = Progress::new(total, "exploring");
    let mut results: Vec<(GridStudy, Vec<GridCount>)> = Vec::new();
    for study in studies {
        let counts = study.run(|| progress.tick())?;
        results.push((study, counts));
    }
    progress.finish();

    let oracle = results
        .iter()
        .find(|(s, _)| s.planner == GridPlanner::Oracle)
        .map(|(_, counts)| counts);
    let mut lines: Vec<GridSummaryLine> = Vec::new();
    for (study, counts) in &results {
        for (index, count) in counts.iter().enumerate() {
            let mut line = count.to_line(study);
            if study.planner != GridPlanner::Oracle {
                line.versus_oracle = oracle
                    .as_ref()
                    .and_then(|o| o.get(index))
                    .map(|o| count.versus_oracle(o));
            }
            if args.json {
                if args.per_placement {
                    for run in &count.runs {
                        json_line(out, &run.to_line())?;
                    }
                }
                json_line(out, &line)?;
            }
            lines.push(line);
        }
    }
    if !args.json {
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
    let mut names: Vec<&str> = Vec::new();
    for line in lines {
        if !names.contains(&line.planner.as_str()) {
            names.push(&line.planner);
        }
    }
    let stem = lines.first().map_or_else(
        || "grid_study".to_string(),
        |l| {
            format!(
                "grid_study_{}x{}_{}_h{}",
                l.rows,
                l.cols,
                names.join("_"),
                l.horizon
            )
        },
    );
    let series = |y: fn(&GridSummaryLine) -> f64| -> Vec<Series> {
        names
            .iter()
            .map(|name| Series {
                name: name.to_string(),
                points: lines
                    .iter()
                    .filter(|l| l.planner == *name)
                    .map(|l| (l.objects as f64, y(l)))
                    .collect(),
            })
            .collect()
    };
    let mut panels = vec![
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
    ];
    if lines.iter().any(|l| l.versus_oracle.is_some()) {
        let mut ratio = series(|l| l.versus_oracle.as_ref().map_or(f64::NAN, |v| v.actions_ratio));
        ratio.retain(|s| s.points.iter().all(|p| p.1.is_finite()));
        panels.push(Panel {
            title: "actions / oracle's, placements the oracle explores".into(),
            x_label: "objects".into(),
            y_label: "action ratio".into(),
            series: ratio,
        });
    }
    Figure { stem, panels }
}

fn write_table(out: &mut dyn Write, lines: &[GridSummaryLine]) -> Result<(), CliError> {
    writeln!(
        out,
        "{:>4} {:>8} {:>3} {:>7} {:>9} {:>9} {:>9} {:>11}  {:<24} {:>9}  horizons used",
        "grid",
        "planner",
        "H",
        "objects",
        "actions",
        "unknown",
        "complete",
        "plan ms",
        "ends (expl/stuck/none/cap/unsolv)",
        "vs oracle"
    )?;
    for l in lines {
        let end = |k: &str| l.ends.get(k).copied().unwrap_or(0);
        let ends = format!(
            "{}/{}/{}/{}/{}",
            end("explored"),
            end("no_moves_left"),
            end("no_informative_sequence"),
            end("action_cap"),
            end("unsolvable")
        );
        let versus = l
            .versus_oracle
            .as_ref()
            .map_or_else(|| "-".to_string(), |v| format!("{:.3}x", v.actions_ratio));
        let horizons: Vec<String> = l.horizon_use.iter().map(|(h, n)| format!("H{h}:{n}")).collect();
        writeln!(
            out,
            "{:>4} {:>8} {:>3} {:>7} {:>9.2} {:>9.2} {:>8.0}% {:>11.3}  {:<24} {:>9}  {}",
            format!("{}x{}", l.rows, l.cols),
            l.planner,
            l.horizon,
            l.objects,
            l.mean_actions,
            l.mean_unknown,
            l.complete_fraction * 100.0,
            l.mean_plan_ms,
            ends,
            versus,
            horizons.join(" ")
        )?;
    }
    Ok(())
}

fn paper_figures(args: &GridStudyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let base = explore_config(args, strategy(args, PlannerKind::Adaptive).1);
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
