//! The daemon's tasks and their teardown in one place (zenoh's `TaskController` is the
//! model): one stop signal and one tracker for every task, and a teardown bounded in time.
//!
//! The order of the teardown comes from ownership, not from a second signal. The stop
//! signal ends the bus loops, which stop taking requests and drop their handles on the
//! scenes; the requests in flight finish and drop theirs; a scene's task ends when the
//! last handle to it is gone, after the work already queued to it (a request accepted is
//! answered, an observation accepted is stored); the event loop ends when the last scene
//! has. Every one of those tasks is on the tracker, and the teardown waits for all of them
//! at most the grace period.

use std::time::Duration;

use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;

/// How a teardown went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Teardown {
    /// Every task ended within the grace period.
    Finished,
    /// Some task was still running when the grace period ran out (it is dropped with the
    /// runtime).
    TimedOut,
}

/// Owns every task of a running daemon.
#[derive(Debug, Clone, Default)]
pub struct TaskController {
    stop: CancellationToken,
    tracker: TaskTracker,
}

impl TaskController {
    /// A controller with nothing running.
    pub fn new() -> Self {
        Self::default()
    }

    /// Cancelled when the daemon stops taking requests: the bus loops watch it.
    pub fn stop(&self) -> &CancellationToken {
        &self.stop
    }

    /// Every task of the daemon: the bus loops, the tasks answering requests, the scenes.
    pub fn tracker(&self) -> &TaskTracker {
        &self.tracker
    }

    /// Stops taking requests and gives every task `grace` to end.
    pub async fn terminate(&self, grace: Duration) -> Teardown {
        self.stop.cancel();
        self.tracker.close();
        match tokio::time::timeout(grace, self.tracker.wait()).await {
            Ok(()) => Teardown::Finished,
            Err(_) => Teardown::TimedOut,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every tracked task is waited for; one that outlives the grace period is reported,
    /// not waited for.
    #[tokio::test(flavor = "current_thread")]
    async fn issue_15_one_stop_signal_one_tracker_and_a_bounded_teardown() {
        let controller = TaskController::new();
        let (tx, mut rx) = tokio::sync::mpsc::channel::<()>(1);
        let stop = controller.stop().clone();
        // A bus loop: ends on the stop signal, dropping its handle on the worker.
        controller.tracker().spawn(async move {
            stop.cancelled().await;
            drop(tx);
        });
        // A worker: ends when its last handle is gone, not on the signal.
        let ended = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let worker_ended = ended.clone();
        controller.tracker().spawn(async move {
            while rx.recv().await.is_some() {}
            tokio::time::sleep(Duration::from_millis(20)).await;
            worker_ended.store(true, std::sync::atomic::Ordering::SeqCst);
        });
        assert_eq!(
            controller.terminate(Duration::from_millis(500)).await,
            Teardown::Finished
        );
        assert!(
            ended.load(std::sync::atomic::Ordering::SeqCst),
            "the worker was waited for"
        );

        let stuck = TaskController::new();
        stuck.tracker().spawn(std::future::pending::<()>());
        assert_eq!(
            stuck.terminate(Duration::from_millis(100)).await,
            Teardown::TimedOut
        );
    }
}
