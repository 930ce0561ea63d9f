//! `rummage sim-study`: planners compared on seeded simulated shelves, in process (the
//! same scene code the daemon runs, without Zenoh: the study measures planning).

use std::io::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rummage_schemas::study::{SimEpisodeLine, SimSummaryLine};

use super::demo::{default_camera, loop_request};
use super::error::CliError;
use super::progress::Progress;
use super::sim_args::{SimPlanner, SimStudyArgs};
use crate::planner::Strategy;
use crate::sim::{Episode, EpisodeConfig, EpisodeEnd, InProcessPlanner, SceneSpec, hidden_scene};
use crate::study::plot::{Figure, Panel, Series, write_figure};

fn strategy(planner: SimPlanner, args: &SimStudyArgs) -> Strategy {
    match planner {
        SimPlanner::Adaptive => Strategy::Adaptive {
            initial: usize::from(args.run.horizon),
            cap: Some(usize::from(args.run.max_horizon.max(args.run.horizon))),
        },
        SimPlanner::Greedy => Strategy::GREEDY,
        SimPlanner::Random => Strategy::Random { horizon: 1 },
    }
}

fn name(planner: SimPlanner) -> &'static str {
    match planner {
        SimPlanner::Adaptive => "adaptive",
        SimPlanner::Greedy => "greedy",
        SimPlanner::Random => "random",
    }
}

/// The seed of scene `k` with `objects` objects: the same for every planner.
fn scene_seed(seed: u64, objects: usize, k: usize) -> u64 {
    seed.wrapping_mul(1_000_003)
        .wrapping_add(objects as u64 * 10_007)
        .wrapping_add(k as u64)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// Runs `rummage sim-study`.
pub fn run(args: &SimStudyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let camera = default_camera();
    let counts = &args.objects.0;
    let jobs: Vec<(SimPlanner, usize, usize)> = args
        .planner
        .iter()
        .flat_map(|&p| {
            counts
                .iter()
                .flat_map(move |&n| (0..args.scenes).map(move |k| (p, n, k)))
        })
        .collect();
    let results: Mutex<Vec<Option<Result<EpisodeEnd, String>>>> = Mutex::new(vec![None; jobs.len()]);
    let next = AtomicUsize::new(0);
    let progress = Mutex::new(Progress::new(jobs.len(), "sim-study"));
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let j = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(planner, objects, k)) = jobs.get(j) else {
                        break;
                    };
                    let spec = SceneSpec {
                        objects,
                        ..SceneSpec::default()
                    };
                    let seed = scene_seed(args.seed, objects, k);
                    let result = match hidden_scene(&spec, &camera, seed) {
                        None => Err(format!("{objects} objects do not fit (scene {k})")),
                        Some(shelf) => {
                            let mut episode = Episode {
                                shelf,
                                config: EpisodeConfig {
                                    camera,
                                    request: loop_request(&args.run, &spec, seed),
                                    max_iterations: args.run.max_iterations,
                                    seed,
                                },
                            };
                            let mut backend = InProcessPlanner::new(strategy(planner, args));
                            episode.run(&mut backend, |_| {})
                        }
                    };
                    results.lock().unwrap_or_else(|p| p.into_inner())[j] = Some(result);
                    progress.lock().unwrap_or_else(|p| p.into_inner()).tick();
                }
            });
        }
    });
    progress.lock().unwrap_or_else(|p| p.into_inner()).finish();
    let results = results.into_inner().unwrap_or_else(|p| p.into_inner());
    let outcome = |end: &EpisodeEnd| end.outcome(args.run.max_iterations).to_string();
    if args.per_scene {
        for (&(planner, objects, k), result) in jobs.iter().zip(&results) {
            let Some(Ok(end)) = result else { continue };
            let line = SimEpisodeLine {
                planner: name(planner).into(),
                objects,
                scene: k,
                seed: scene_seed(args.seed, objects, k),
                found: end.found,
                outcome: outcome(end),
                actions: end.actions,
                failed_actions: end.failed_actions,
                iterations: end.iterations,
                target_pixels: end.target_pixels,
            };
            if args.json {
                writeln!(out, "{}", serde_json::to_string(&line).unwrap_or_default())?;
            } else {
                writeln!(
                    out,
                    "{:<8} {:>2} objects, scene {:>2} (seed {}): {:<19} {} actions ({} failed), {} iterations, target {} px",
                    line.planner,
                    objects,
                    k,
                    line.seed,
                    line.outcome,
                    line.actions,
                    line.failed_actions,
                    line.iterations,
                    line.target_pixels
                )?;
            }
        }
    }
    let mut lines = Vec::new();
    for &planner in &args.planner {
        for &objects in counts {
            let ends: Vec<&EpisodeEnd> = jobs
                .iter()
                .zip(&results)
                .filter(|((p, n, _), _)| *p == planner && *n == objects)
                .filter_map(|(_, r)| match r {
                    Some(Ok(end)) => Some(end),
                    Some(Err(e)) => {
                        tracing::warn!("{} with {objects} objects: {e}", name(planner));
                        None
                    }
                    None => None,
                })
                .collect();
            let found: Vec<&&EpisodeEnd> = ends.iter().filter(|e| e.found).collect();
            let basis: Vec<&EpisodeEnd> = if found.is_empty() {
                ends.clone()
            } else {
                found.iter().map(|e| **e).collect()
            };
            let mut outcomes = std::collections::BTreeMap::new();
            for end in &ends {
                *outcomes.entry(outcome(end)).or_insert(0) += 1;
            }
            lines.push(SimSummaryLine {
                planner: name(planner).into(),
                objects,
                scenes: ends.len(),
                found_fraction: found.len() as f64 / ends.len().max(1) as f64,
                mean_actions: mean(basis.iter().map(|e| f64::from(e.actions))),
                mean_iterations: mean(basis.iter().map(|e| f64::from(e.iterations))),
                mean_plan_ms: mean(ends.iter().flat_map(|e| e.plan_ms.iter().copied())),
                outcomes,
            });
        }
    }
    for line in &lines {
        if args.json {
            writeln!(out, "{}", serde_json::to_string(line).unwrap_or_default())?;
        } else {
            writeln!(
                out,
                "{:<8} {:>2} objects: found {:>5.1}% of {} scenes, {:.2} actions, {:.2} iterations, plan {:.0} ms; {}",
                line.planner,
                line.objects,
                100.0 * line.found_fraction,
                line.scenes,
                line.mean_actions,
                line.mean_iterations,
                line.mean_plan_ms,
                line.outcomes
                    .iter()
                    .map(|(k, n)| format!("{k} {n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )?;
        }
    }
    if let Some(dir) = &args.plot {
        let series = |f: fn(&SimSummaryLine) -> f64| {
            args.planner
                .iter()
                .map(|&p| Series {
                    name: name(p).into(),
                    points: lines
                        .iter()
                        .filter(|l| l.planner == name(p))
                        .map(|l| (l.objects as f64, f(l)))
                        .collect(),
                })
                .collect()
        };
        let figure = Figure {
            stem: "sim_study".into(),
            panels: vec![
                Panel {
                    title: "Actions until the target is seen".into(),
                    x_label: "objects besides the target".into(),
                    y_label: "mean actions (scenes where found)".into(),
                    series: series(|l| l.mean_actions),
                },
                Panel {
                    title: "Scenes where the target was found".into(),
                    x_label: "objects besides the target".into(),
                    y_label: "found fraction".into(),
                    series: series(|l| l.found_fraction),
                },
            ],
        };
        write_figure(dir, &figure)?;
    }
    Ok(())
}
