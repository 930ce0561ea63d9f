//! `rummage sim-study`: planners compared on seeded simulated shelves, in process (the
//! same scene code the daemon runs, without Zenoh: the study measures planning).

use std::io::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rummage_schemas::study::{SimEpisodeLine, SimSummaryLine, VersusAdaptive, VersusOracle};

use super::demo::loop_request;
use super::error::CliError;
use super::progress::Progress;
use super::report::json_line;
use super::sim_args::{SimPlanner, SimStudyArgs};
use crate::planner::Strategy;
use crate::sim::{Episode, EpisodeConfig, EpisodeEnd, InProcessPlanner, hidden_scene};
use crate::study::plot::{Figure, Panel, Series, write_figure};

fn strategy(planner: SimPlanner, args: &SimStudyArgs) -> Strategy {
    match planner {
        SimPlanner::Adaptive => Strategy::Adaptive {
            initial: usize::from(args.run.horizon),
            cap: Some(usize::from(args.run.max_horizon.max(args.run.horizon))),
        },
        SimPlanner::Belief => Strategy::Belief {
            initial: usize::from(args.run.horizon),
            cap: Some(BELIEF_HORIZON),
        },
        SimPlanner::Greedy => Strategy::GREEDY,
        SimPlanner::Random => Strategy::Random { horizon: 1 },
        SimPlanner::Oracle => Strategy::Belief {
            initial: 1,
            cap: Some(ORACLE_HORIZON),
        },
    }
}

/// The longest chain the belief planner's fallback search grows to (within the deadline).
const BELIEF_HORIZON: usize = 6;

/// The longest chain the oracle searches.
const ORACLE_HORIZON: usize = 6;

fn backend(planner: SimPlanner, args: &SimStudyArgs) -> InProcessPlanner {
    let backend = match planner {
        SimPlanner::Oracle => InProcessPlanner::oracle(ORACLE_HORIZON),
        _ => InProcessPlanner::new(strategy(planner, args)),
    };
    backend
        .with_incremental_integration(!args.full_integration)
        .with_pixel_stride(args.stride.get())
}

/// `ends` against the oracle's runs of the same scenes.
fn versus_oracle(ends: &[Option<&EpisodeEnd>], oracle: &[Option<&EpisodeEnd>]) -> VersusOracle {
    let (mut oracle_found, mut found, mut mine, mut theirs) = (0, 0, 0u64, 0u64);
    for (e, o) in ends.iter().zip(oracle) {
        let (Some(e), Some(o)) = (e, o) else { continue };
        if !o.found {
            continue;
        }
        oracle_found += 1;
        if e.found {
            found += 1;
            mine += u64::from(e.actions);
            theirs += u64::from(o.actions);
        }
    }
    VersusOracle {
        oracle_found,
        found,
        actions_ratio: if theirs == 0 {
            if mine == 0 { 1.0 } else { f64::INFINITY }
        } else {
            mine as f64 / theirs as f64
        },
    }
}

/// The nearest-rank `q` quantile (0..=1) of `values`, 0 when empty.
fn quantile(mut values: Vec<f64>, q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len());
    values[rank - 1]
}

fn name(planner: SimPlanner) -> &'static str {
    match planner {
        SimPlanner::Adaptive => "adaptive",
        SimPlanner::Belief => "belief",
        SimPlanner::Greedy => "greedy",
        SimPlanner::Random => "random",
        SimPlanner::Oracle => "oracle",
    }
}

/// The seed of scene `k` with `objects` objects: the same for every planner.
fn scene_seed(seed: u64, objects: usize, k: usize) -> u64 {
    seed.wrapping_mul(1_000_003)
        .wrapping_add(objects as u64 * 10_007)
        .wrapping_add(k as u64)
}

/// `ends` against `adaptive`, scene by scene (`None` in either: that scene did not run).
fn versus(ends: &[Option<&EpisodeEnd>], adaptive: &[Option<&EpisodeEnd>]) -> VersusAdaptive {
    let (mut all, mut both) = ((0, 0u64, 0u64), (0, 0u64, 0u64));
    for (e, a) in ends.iter().zip(adaptive) {
        let (Some(e), Some(a)) = (e, a) else { continue };
        if !a.found {
            continue;
        }
        all = (
            all.0 + 1,
            all.1 + u64::from(e.actions),
            all.2 + u64::from(a.actions),
        );
        if e.found {
            both = (
                both.0 + 1,
                both.1 + u64::from(e.actions),
                both.2 + u64::from(a.actions),
            );
        }
    }
    let ratio = |(_, mine, theirs): (usize, u64, u64)| mine as f64 / theirs.max(1) as f64;
    VersusAdaptive {
        scenes: all.0,
        actions_ratio: ratio(all),
        both_found_scenes: both.0,
        both_found_ratio: ratio(both),
    }
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// Runs `rummage sim-study`.
pub fn run(args: &SimStudyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let camera = args.scene.camera();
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
                    let spec = args.scene.spec(objects);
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
                            let mut backend = backend(planner, args);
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
    let outcome = |end: &EpisodeEnd| end.outcome();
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
                json_line(out, &line)?;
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
    // Scene by scene (index k), each planner's run at each object count.
    let by_scene = |planner: SimPlanner, objects: usize| -> Vec<Option<&EpisodeEnd>> {
        jobs.iter()
            .zip(&results)
            .filter(|((p, n, _), _)| *p == planner && *n == objects)
            .map(|(_, r)| match r {
                Some(Ok(end)) => Some(end),
                _ => None,
            })
            .collect()
    };
    for ((planner, objects, k), result) in jobs.iter().zip(&results) {
        if let Some(Err(e)) = result {
            tracing::warn!("{} with {objects} objects, scene {k}: {e}", name(*planner));
        }
    }
    let mut lines = Vec::new();
    for &planner in &args.planner {
        for &objects in counts {
            let runs = by_scene(planner, objects);
            let ends: Vec<&EpisodeEnd> = runs.iter().flatten().copied().collect();
            let found: Vec<&&EpisodeEnd> = ends.iter().filter(|e| e.found).collect();
            let basis: Vec<&EpisodeEnd> = if found.is_empty() {
                ends.clone()
            } else {
                found.iter().map(|e| **e).collect()
            };
            let plan_ms: Vec<f64> = ends.iter().flat_map(|e| e.plan_ms.iter().copied()).collect();
            let mut outcomes = std::collections::BTreeMap::new();
            for end in &ends {
                *outcomes.entry(outcome(end).as_str().to_string()).or_insert(0) += 1;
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
                versus_adaptive: (planner != SimPlanner::Adaptive
                    && args.planner.contains(&SimPlanner::Adaptive))
                .then(|| versus(&runs, &by_scene(SimPlanner::Adaptive, objects))),
                plan_ms_median: quantile(plan_ms.clone(), 0.5),
                plan_ms_p99: quantile(plan_ms, 0.99),
                versus_oracle: (planner != SimPlanner::Oracle && args.planner.contains(&SimPlanner::Oracle))
                    .then(|| versus_oracle(&runs, &by_scene(SimPlanner::Oracle, objects))),
            });
        }
    }
    for line in &lines {
        if args.json {
            json_line(out, line)?;
        } else {
            writeln!(
                out,
                "{:<8} {:>2} objects: found {:>5.1}% of {} scenes, {:.2} actions, {:.2} iterations, plan {:.0} ms (median {:.0}, p99 {:.0}); {}{}{}",
                line.planner,
                line.objects,
                100.0 * line.found_fraction,
                line.scenes,
                line.mean_actions,
                line.mean_iterations,
                line.mean_plan_ms,
                line.plan_ms_median,
                line.plan_ms_p99,
                line.outcomes
                    .iter()
                    .map(|(k, n)| format!("{k} {n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                line.versus_adaptive.as_ref().map_or(String::new(), |v| format!(
                    "; {:.2}x adaptive's actions on the {} scenes adaptive found, {:.2}x on the {} both found",
                    v.actions_ratio, v.scenes, v.both_found_ratio, v.both_found_scenes
                )),
                line.versus_oracle.as_ref().map_or(String::new(), |v| format!(
                    "; {:.2}x the oracle's actions on the {} of its {} scenes found",
                    v.actions_ratio, v.found, v.oracle_found
                ))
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
        let mut figure = Figure {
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
                Panel {
                    title: "Actions against adaptive (scenes adaptive found)".into(),
                    x_label: "objects besides the target".into(),
                    y_label: "actions / adaptive's (lower bound)".into(),
                    series: series(|l| l.versus_adaptive.as_ref().map_or(1.0, |v| v.actions_ratio)),
                },
            ],
        };
        if args.planner.contains(&SimPlanner::Oracle) {
            let mut ratio: Vec<Series> =
                series(|l| l.versus_oracle.as_ref().map_or(f64::NAN, |v| v.actions_ratio));
            ratio.retain(|s| s.points.iter().all(|p| p.1.is_finite()));
            figure.panels.push(Panel {
                title: "Actions against the oracle (scenes both found)".into(),
                x_label: "objects besides the target".into(),
                y_label: "actions / oracle's".into(),
                series: ratio,
            });
        }
        write_figure(dir, &figure)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rummage_schemas::plan::PlanStatus;

    fn end(found: bool, actions: u32) -> EpisodeEnd {
        EpisodeEnd {
            found,
            status: Some(if found {
                PlanStatus::TargetVisible
            } else {
                PlanStatus::Planned
            }),
            actions,
            iterations: actions + 1,
            explored_fraction: 0.5,
            plan_ms: vec![1.0],
            failed_actions: 0,
            target_pixels: 0,
        }
    }

    /// Scene by scene against adaptive: over the scenes adaptive found, a run cut off by
    /// the budget counts with what it took; over the scenes both found, only those.
    #[test]
    fn issue_7_actions_against_adaptive_are_counted_scene_by_scene() {
        let adaptive = [end(true, 2), end(true, 1), end(false, 3), end(true, 2)];
        let random = [end(true, 4), end(false, 15), end(true, 1), end(true, 2)];
        let a: Vec<Option<&EpisodeEnd>> = adaptive.iter().map(Some).collect();
        let mut r: Vec<Option<&EpisodeEnd>> = random.iter().map(Some).collect();
        r[3] = None; // that run failed to start: the scene is left out
        let v = versus(&r, &a);
        assert_eq!(
            v.scenes, 2,
            "scenes 0 and 1 (adaptive missed 2, random did not run 3)"
        );
        assert!((v.actions_ratio - 19.0 / 3.0).abs() < 1e-9, "{v:?}");
        assert_eq!(v.both_found_scenes, 1);
        assert!((v.both_found_ratio - 2.0).abs() < 1e-9, "{v:?}");
    }
}
