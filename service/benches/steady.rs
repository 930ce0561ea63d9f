//! Criterion benchmark of a steady-state iteration (issue 19's goal: at most 10 ms in the
//! daemon): a fixed camera's next cloud of a simulated shelf, one object moved since the
//! last one, observed and planned at H = 1 by the daemon's scene code (decode, perceive,
//! integrate, sample, search, commit), beside the same with every cloud integrated in full
//! and beside the belief strategy, all on one thread; the same iteration by tiles in engine
//! thread pools of 1, 2, 4 ... threads (`RUMMAGE_BENCH_THREADS=1,8,16` picks them); and the
//! perception of that cloud alone, its support and walls searched or refined from the
//! cloud before. Prints each stage's median.
#![allow(clippy::expect_used)] // fixed, valid inputs

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_engine::scene::ObservationLimits;
use rummage_engine::with_threads_awake;
use rummage_schemas::bus::{ObservationPut, PlanRequest};
use rummage_schemas::plan::PlanStrategy;
use rummage_service::daemon::Scene;
use rummage_service::math::Point2;
use rummage_service::sim::{SceneSpec, SimCamera, SimShelf, hidden_scene, observation};
use rummage_service::wire::raw_cloud;

/// The simulated scene (5 objects and the hidden target).
const SEED: u64 = 1_050_031;

/// How far the moved object goes, metres.
const SHIFT: f32 = 0.15;

/// The shelf with its first object (not the target) shifted sideways to a free place.
fn one_moved(shelf: &SimShelf) -> SimShelf {
    let target = shelf.target();
    let mut moved = shelf.clone();
    for i in (0..shelf.objects.len()).filter(|&i| Some(i) != target) {
        let o = &shelf.objects[i];
        for dx in [SHIFT, -SHIFT] {
            let to = o.position + Point2::new(dx, 0.0).coords;
            if shelf.is_free(i, to, o.yaw, 0.01) {
                moved.objects[i].position = to;
                return moved;
            }
        }
    }
    panic!("no object of scene {SEED} can move {SHIFT} m sideways");
}

/// The scene, its camera, and the shelf before and after one object moved.
fn scene() -> (SceneSpec, SimCamera, SimShelf, SimShelf) {
    let spec = SceneSpec {
        objects: 5,
        ..SceneSpec::default()
    };
    let camera = SimCamera::in_front(0.55, 0.35, 25.0);
    let before = hidden_scene(&spec, &camera, SEED).expect("a scene");
    let after = one_moved(&before);
    (spec, camera, before, after)
}

/// Stage times of the iterations measured.
#[derive(Default)]
struct Stages {
    perceive: Vec<Duration>,
    map: Vec<Duration>,
    sample: Vec<Duration>,
    search: Vec<Duration>,
    total: Vec<Duration>,
}

fn median(v: &mut [Duration]) -> f64 {
    v.sort_unstable();
    v.get(v.len() / 2).map_or(f64::NAN, |d| d.as_secs_f64() * 1e3)
}

impl Stages {
    fn report(mut self, name: &str) {
        if self.total.is_empty() {
            return; // filtered out
        }
        println!(
            "{name}: stage medians over {} iterations: perceive {:.2} ms, map {:.2} ms, sample {:.2} ms, \
             search {:.2} ms, total {:.2} ms",
            self.total.len(),
            median(&mut self.perceive),
            median(&mut self.map),
            median(&mut self.sample),
            median(&mut self.search),
            median(&mut self.total),
        );
    }
}

/// The four frames the bench cycles through: two of each state, their noise drawn apart,
/// so that the cycle A, B, A', B' moves one object between every two clouds.
fn frames() -> (SceneSpec, Vec<ObservationPut>) {
    let (spec, camera, before, after) = scene();
    let frames = [(&before, 1), (&after, 2), (&before, 3), (&after, 4)]
        .into_iter()
        .map(|(shelf, seed)| observation(&camera, shelf, 0, seed).1)
        .collect();
    (spec, frames)
}

/// A scene fed the frames in turn, observed and planned as the daemon does.
struct Iterations<'f> {
    frames: &'f [ObservationPut],
    request: PlanRequest,
    limits: ObservationLimits,
    scene: Scene,
    sequence: u64,
}

impl<'f> Iterations<'f> {
    /// The scene, framed by its first cloud (the second is the first steady one).
    fn new(
        spec: &SceneSpec,
        frames: &'f [ObservationPut],
        strategy: PlanStrategy,
        incremental: bool,
        pixel_stride: usize,
        pool: &rayon::ThreadPool,
    ) -> Self {
        let mut request = PlanRequest::for_target(spec.target_size.into());
        request.target.colour = Some(spec.target_colour);
        request.strategy = strategy;
        request.max_horizon = 1;
        let limits = ObservationLimits {
            incremental,
            pixel_stride,
            ..ObservationLimits::default()
        };
        let mut iterations = Self {
            frames,
            request,
            limits,
            scene: Scene::new("steady"),
            sequence: 0,
        };
        iterations.next(pool, &mut Stages::default());
        iterations
    }

    /// One iteration: the next frame observed and planned, its plan committed. The
    /// observation and the plan each run in `pool` as the daemon's `CorePermit::run` runs
    /// them (the pool's threads kept awake until each returns).
    fn next(&mut self, pool: &rayon::ThreadPool, stages: &mut Stages) {
        self.sequence += 1;
        let mut put = self.frames[(self.sequence % 4) as usize].clone();
        put.sequence = self.sequence;
        let started = Instant::now();
        let observed =
            in_pool(pool, || self.scene.observe(&put, &self.limits, Duration::MAX)).expect("observes");
        let job = self.scene.plan_job(&self.request).expect("plans");
        let plan = in_pool(pool, || job.run());
        let total = started.elapsed();
        self.scene
            .commit_plan(&plan, total.as_secs_f64() * 1e3, Some(&observed));
        stages.perceive.push(observed.perceive_time);
        stages.map.push(observed.map_time);
        stages.sample.push(plan.sample_time);
        stages.search.push(plan.plan_time);
        stages.total.push(total);
    }
}

/// Engine work in `pool`, as the daemon's `CorePermit::run` runs it.
fn in_pool<R: Send>(pool: &rayon::ThreadPool, work: impl FnOnce() -> R + Send) -> R {
    pool.install(|| with_threads_awake(work))
}

/// The engine's threads, as the daemon's pool has them.
fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

fn steady(c: &mut Criterion) {
    let (spec, frames) = frames();
    // One thread: the engine's work alone (the scaling group below gives it more).
    let pool = pool(1);
    let mut group = c.benchmark_group("steady_state_iteration_5_objects");
    group.sample_size(20);
    // The last: perception on every other pixel of every other row (off by default).
    for (name, strategy, incremental, stride) in [
        ("H = 1, by tiles", PlanStrategy::Adaptive, true, 1),
        ("H = 1, in full", PlanStrategy::Adaptive, false, 1),
        ("belief, by tiles", PlanStrategy::Belief, true, 1),
        ("H = 1, by tiles, pixel stride 2", PlanStrategy::Adaptive, true, 2),
    ] {
        let mut stages = Stages::default();
        let mut iterations = Iterations::new(&spec, &frames, strategy, incremental, stride, &pool);
        group.bench_function(name, |b| b.iter(|| iterations.next(&pool, &mut stages)));
        stages.report(name);
    }
    group.finish();
}

/// The thread counts the scaling group runs: `RUMMAGE_BENCH_THREADS` (a comma-separated
/// list, for a machine with more cores than this one), or 1 up to the machine's cores in
/// powers of two.
fn thread_counts() -> Vec<usize> {
    if let Ok(list) = std::env::var("RUMMAGE_BENCH_THREADS") {
        let counts: Vec<usize> = list
            .split(',')
            .filter_map(|n| n.trim().parse().ok())
            .filter(|&n| n > 0)
            .collect();
        assert!(
            !counts.is_empty(),
            "RUMMAGE_BENCH_THREADS={list:?}: no thread count"
        );
        return counts;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    std::iter::successors(Some(1usize), |&n| (n < cores).then(|| (n * 2).min(cores))).collect()
}

/// The steady iteration (H = 1, by tiles) in engine pools of 1, 2, 4 ... threads: how its
/// parallel loops scale with the cores a fleet server gives it.
fn threads(c: &mut Criterion) {
    let (spec, frames) = frames();
    let mut group = c.benchmark_group("steady_state_iteration_by_threads");
    group.sample_size(20);
    for n in thread_counts() {
        let pool = pool(n);
        let name = format!("H = 1, by tiles, {n} thread{}", if n == 1 { "" } else { "s" });
        let mut stages = Stages::default();
        let mut iterations = Iterations::new(&spec, &frames, PlanStrategy::Adaptive, true, 1, &pool);
        group.bench_function(&name, |b| b.iter(|| iterations.next(&pool, &mut stages)));
        stages.report(&name);
    }
    group.finish();
}

/// Perception alone of the moved frame: searched, and given the planes of the frame before
/// it (what a steady-state cloud does), with each stage's median. It runs in a pool of a
/// thread a core, its threads kept awake, as the daemon's engine work on idle cores does:
/// called from outside a pool, each parallel pass would hand its work to a sleeping pool
/// and wait for it (about 115 context switches a call on two threads).
fn perception(c: &mut Criterion) {
    use rummage_service::perception::{
        PerceptionConfig, Workspace, decode, perceive_decoded, perceive_tracked,
    };
    let (_, camera, before, after) = scene();
    let (_, first) = observation(&camera, &before, 1, 1);
    let (_, next) = observation(&camera, &after, 2, 2);
    let workspace = first
        .workspace
        .clone()
        .expect("the simulator sends its workspace");
    let config = PerceptionConfig {
        workspace: Workspace::Box {
            min: workspace.min.into(),
            max: workspace.max.into(),
        },
        world_from_camera: Some(camera.world_from_camera),
        ..PerceptionConfig::default()
    };
    let decoded = |put: &ObservationPut| decode(raw_cloud(&put.cloud), 5_000_000).expect("decodes");
    let last = perceive_decoded(&decoded(&first), &config).expect("perceives");
    let cloud = decoded(&next);
    // Rayon's default size: a thread a core, or `RAYON_NUM_THREADS`.
    let pool = pool(0);
    let mut group = c.benchmark_group("steady_state_perception_5_objects");
    group.sample_size(30);
    for (name, tracks) in [("searched", None), ("tracked", Some(&last.tracks))] {
        let mut stages: Vec<[Duration; 6]> = Vec::new();
        group.bench_function(name, |b| {
            b.iter(|| {
                let p = in_pool(&pool, || perceive_tracked(&cloud, &config, tracks)).expect("perceives");
                let t = p.timings;
                stages.push([t.crop, t.plane, t.downsample, t.cluster, t.boxes, t.total]);
            })
        });
        if !stages.is_empty() {
            let column = |k: usize| median(&mut stages.iter().map(|s| s[k]).collect::<Vec<_>>());
            println!(
                "{name}: stage medians: crop {:.2}, plane and walls {:.2}, downsample {:.2}, cluster {:.2}, \
                 boxes {:.2}, total {:.2} ms (decoded points)",
                column(0),
                column(1),
                column(2),
                column(3),
                column(4),
                column(5),
            );
        }
    }
    group.finish();
}

criterion_group!(benches, steady, threads, perception);
criterion_main!(benches);
