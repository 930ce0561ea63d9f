//! The cores the engine runs on, shared fairly: one permit per core for all engine work,
//! and one core fewer for heavy plans, so that however many heavy plans come, one core is
//! always left for the observations and light plans of every other scene. Engine work runs
//! in one thread pool of as many threads as there are permits, so the engine's parallel
//! loops (the target samples' draw and classification) use the cores other scenes leave
//! idle, and never more threads than cores.

use std::sync::Arc;

use rummage_schemas::bus::PlanRequest;
use rummage_schemas::plan::PlanStrategy;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// A plan is heavy when its target samples × destinations × longest horizon pass this: four
/// times the default request (20,000 × 50 × 3). Its time grows about with that product.
pub const HEAVY_PLAN_WORK: u64 = 12_000_000;

/// The horizon a belief plan's work counts as: on the simulated shelf its median time is
/// 2-3x an adaptive plan's of the same samples and destinations searched to 3 (sim-study,
/// 4-8 objects), so a default belief request is light and one with twice its samples heavy.
pub const BELIEF_WORK_HORIZON: u64 = 8;

/// Whether `request` is heavy work: past [`HEAVY_PLAN_WORK`].
pub fn is_heavy(request: &PlanRequest) -> bool {
    let horizon = match request.strategy {
        PlanStrategy::Adaptive => u64::from(request.max_horizon),
        PlanStrategy::Belief => BELIEF_WORK_HORIZON,
    };
    let work = u64::from(request.target_samples)
        .saturating_mul(u64::from(request.placement_samples))
        .saturating_mul(horizon);
    work > HEAVY_PLAN_WORK
}

/// The permits, and the engine's threads.
#[derive(Debug, Clone)]
pub struct Cores {
    all: Arc<Semaphore>,
    heavy: Arc<Semaphore>,
    pool: Arc<rayon::ThreadPool>,
}

/// Held while engine work runs; dropping it gives the core back.
#[derive(Debug)]
pub struct CorePermit {
    _core: OwnedSemaphorePermit,
    _heavy: Option<OwnedSemaphorePermit>,
    pool: Arc<rayon::ThreadPool>,
}

impl CorePermit {
    /// Runs `work` (engine work, on a blocking thread) in the engine's pool: the calling
    /// thread waits, and the work's parallel loops share the pool's threads. A panic in the
    /// work comes back to the caller.
    pub fn run<R: Send>(&self, work: impl FnOnce() -> R + Send) -> R {
        self.pool.install(work)
    }
}

impl Cores {
    /// `n` cores (at least one); heavy plans get `n - 1` of them (at least one). Fails when
    /// the engine's `n` threads cannot be started.
    pub fn new(n: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let n = n.max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .thread_name(|i| format!("rummage-engine-{i}"))
            .build()?;
        Ok(Self {
            all: Arc::new(Semaphore::new(n)),
            heavy: Arc::new(Semaphore::new((n - 1).max(1))),
            pool: Arc::new(pool),
        })
    }

    /// Waits for a core, for heavy work (a heavy plan waits for its share first).
    pub async fn acquire(&self, heavy: bool) -> CorePermit {
        let heavy = if heavy {
            self.heavy.clone().acquire_owned().await.ok()
        } else {
            None
        };
        // Neither semaphore is ever closed, so acquiring only waits.
        let core = loop {
            if let Ok(p) = self.all.clone().acquire_owned().await {
                break p;
            }
            tokio::task::yield_now().await;
        };
        CorePermit {
            _core: core,
            _heavy: heavy,
            pool: self.pool.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_requests_are_heavy_and_belief_counts_as_a_deeper_search() {
        let light = PlanRequest::for_target([0.04, 0.04, 0.1]);
        assert_eq!(light.strategy, PlanStrategy::Belief);
        assert!(!is_heavy(&light), "the default request is light");
        let big = PlanRequest {
            target_samples: 200_000,
            placement_samples: 1_000,
            max_horizon: 4,
            ..light.clone()
        };
        assert!(is_heavy(&big));
        let twice = PlanRequest {
            target_samples: 40_000,
            ..light.clone()
        };
        assert!(is_heavy(&twice), "belief with twice the samples");
        let adaptive = PlanRequest {
            strategy: PlanStrategy::Adaptive,
            ..twice
        };
        assert!(!is_heavy(&adaptive), "adaptive with twice the samples, to 3");
    }

    #[tokio::test(flavor = "current_thread")]
    async fn heavy_work_leaves_a_core_for_light_work() {
        let cores = Cores::new(2).expect("two threads");
        let _first = cores.acquire(true).await;
        // A second heavy plan waits; light work still gets the other core.
        let second = tokio::time::timeout(std::time::Duration::from_millis(50), cores.acquire(true)).await;
        assert!(second.is_err(), "a second heavy plan got a core");
        let light = tokio::time::timeout(std::time::Duration::from_millis(50), cores.acquire(false)).await;
        assert!(light.is_ok(), "light work found no core");
    }

    #[tokio::test(flavor = "current_thread")]
    async fn issue_19_engine_work_runs_in_a_pool_of_as_many_threads_as_cores() {
        let cores = Cores::new(3).expect("three threads");
        let permit = cores.acquire(false).await;
        let (threads, index) = permit.run(|| (rayon::current_num_threads(), rayon::current_thread_index()));
        assert_eq!(threads, 3, "the engine's parallel loops get the daemon's cores");
        assert!(index.is_some(), "the work ran on a thread of the pool");
        // A panic in engine work comes back to the caller, and the pool keeps working.
        let panicked =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| permit.run(|| panic!("engine"))));
        assert!(panicked.is_err());
        assert_eq!(permit.run(rayon::current_num_threads), 3);
    }
}
