//! Engine work from the command line: run on rayon's global pool with its other threads
//! kept awake (`with_threads_awake`), as the daemon runs work that has every core. From
//! the main thread, each of the engine's parallel loops would hand its pieces to a
//! sleeping pool and wait for a thread to wake (docs/benchmarks.md, "Threads kept awake
//! between the loops"). Only for CPU-bound work: the helpers spin until it returns.

use rummage_engine::with_threads_awake;

/// `work` on a thread of rayon's global pool, the pool's other threads kept awake until it
/// returns; its result, or its panic.
pub fn on_engine_threads<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| with_threads_awake(work))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_19_command_line_engine_work_runs_on_the_global_pool() {
        let (index, threads) =
            on_engine_threads(|| (rayon::current_thread_index(), rayon::current_num_threads()));
        assert!(index.is_some(), "on a thread of the pool");
        assert_eq!(threads, rayon::current_num_threads());
        let caught = std::panic::catch_unwind(|| on_engine_threads(|| panic!("engine")));
        assert!(caught.is_err(), "a panic comes back");
        assert_eq!(on_engine_threads(|| 7), 7, "and the pool runs the next work");
    }
}
