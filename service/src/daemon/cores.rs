//! The cores the engine runs on, shared fairly: one permit per core for all engine work,
//! and one core fewer for heavy plans, so that however many heavy plans come, one core is
//! always left for the observations and light plans of every other scene. Light work that
//! finds every core idle takes them all and runs in a pool of a thread a core, so its
//! parallel loops (perception's point passes, the target samples) use them; work that
//! shares the cores runs in a one-thread pool of its own, so parallel loops never fight
//! over busy cores (on a busy fleet that cost 12-25% of throughput: docs/benchmarks.md).
//! Work with every core keeps their threads awake between its parallel loops: a sleeping
//! thread is slow to wake on a virtual machine.

use std::sync::{Arc, Mutex};

use rummage_engine::with_threads_awake;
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
    n: usize,
    all: Arc<Semaphore>,
    heavy: Arc<Semaphore>,
    /// A thread a core, for light work that found every core idle.
    wide: Arc<rayon::ThreadPool>,
    /// One-thread pools, one a core, for work that shares the cores; a permit takes one and
    /// gives it back (there are as many as permits, so one is always free to take).
    narrow: Arc<Mutex<Vec<Arc<rayon::ThreadPool>>>>,
}

/// Held while engine work runs; dropping it gives the cores back.
#[derive(Debug)]
pub struct CorePermit {
    _core: OwnedSemaphorePermit,
    _heavy: Option<OwnedSemaphorePermit>,
    /// The other cores, when the work found them idle.
    _rest: Option<OwnedSemaphorePermit>,
    pool: Arc<rayon::ThreadPool>,
    /// Where a one-thread pool goes back.
    narrow: Option<Arc<Mutex<Vec<Arc<rayon::ThreadPool>>>>>,
}

impl Drop for CorePermit {
    fn drop(&mut self) {
        if let Some(narrow) = &self.narrow {
            narrow
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .push(self.pool.clone());
        }
    }
}

impl CorePermit {
    /// Runs `work` (engine work, on a blocking thread) in the permit's pool: the calling
    /// thread waits, and the work's parallel loops share the pool's threads, which stay
    /// awake between the loops until the work returns (`with_threads_awake`: the pool is
    /// the work's alone). A panic in the work comes back to the caller.
    pub fn run<R: Send>(&self, work: impl FnOnce() -> R + Send) -> R {
        self.pool.install(|| with_threads_awake(work))
    }

    /// How many threads the work gets.
    #[cfg(test)]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

impl Cores {
    /// `n` cores (at least one); heavy plans get `n - 1` of them (at least one). Fails when
    /// the engine's threads (`2n`, at most `n` of them busy) cannot be started.
    pub fn new(n: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let n = n.max(1);
        let wide = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .thread_name(|i| format!("rummage-engine-{i}"))
            .build()?;
        let narrow = (0..n)
            .map(|k| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .thread_name(move |_| format!("rummage-engine-1-{k}"))
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            n,
            all: Arc::new(Semaphore::new(n)),
            heavy: Arc::new(Semaphore::new((n - 1).max(1))),
            wide: Arc::new(wide),
            narrow: Arc::new(Mutex::new(narrow)),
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
        // Light work takes every core when all are idle; otherwise one, in a pool of its own.
        let rest = (heavy.is_none() && self.n > 1)
            .then(|| self.all.clone().try_acquire_many_owned((self.n - 1) as u32).ok())
            .flatten();
        // Every core; otherwise a one-thread pool (there is one for every permit; were none
        // left, the wide pool).
        let narrow = match rest {
            Some(_) => None,
            None => self
                .narrow
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .pop(),
        };
        CorePermit {
            _core: core,
            _heavy: heavy,
            _rest: rest,
            pool: narrow.clone().unwrap_or_else(|| self.wide.clone()),
            narrow: narrow.map(|_| self.narrow.clone()),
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
    async fn issue_19_light_work_on_idle_cores_takes_them_all_and_shared_cores_get_one_thread_each() {
        let cores = Cores::new(3).expect("engine threads");
        let permit = cores.acquire(false).await;
        let (threads, index) = permit.run(|| (rayon::current_num_threads(), rayon::current_thread_index()));
        assert_eq!(threads, 3, "light work on an idle daemon gets every core");
        assert!(index.is_some(), "the work ran on a thread of the pool");
        // A panic in engine work comes back to the caller, and the pool keeps working.
        let panicked =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| permit.run(|| panic!("engine"))));
        assert!(panicked.is_err());
        assert_eq!(permit.run(rayon::current_num_threads), 3);
        // While it holds them, other work waits for a core.
        let waiting = tokio::time::timeout(std::time::Duration::from_millis(50), cores.acquire(false)).await;
        assert!(
            waiting.is_err(),
            "work got a core that light work on idle cores held"
        );
        drop(permit);
        // Heavy work, and work that shares the cores, run one thread each.
        let heavy = cores.acquire(true).await;
        assert_eq!(heavy.run(rayon::current_num_threads), 1);
        let light = cores.acquire(false).await;
        assert_eq!(light.threads(), 1, "another core is busy");
        let third = cores.acquire(false).await;
        assert_eq!(third.threads(), 1);
        assert!(
            !Arc::ptr_eq(&light.pool, &third.pool),
            "two pieces of work share a one-thread pool"
        );
        drop((heavy, light, third));
        assert_eq!(cores.acquire(false).await.threads(), 3, "all idle again");
    }
}
