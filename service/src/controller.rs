//! The daemon's tasks and their teardown in one place (zenoh's `TaskController` is the
//! model): the tasks that take and answer requests, and the scene tasks that do the work,
//! each with its own stop signal, stopped in that order and each stage bounded in time.
//!
//! Two stages, not one, because an answer in flight needs its scene: first no new requests
//! and the ones in flight finish, then the scenes stop (whatever is still queued is
//! refused), their state already stored.

use std::time::Duration;

use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;

/// How a teardown went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Teardown {
    /// The requests in flight finished within the grace period.
    pub requests_finished: bool,
    /// The scene tasks stopped within the grace period.
    pub scenes_stopped: bool,
}

/// Owns every task of a running daemon.
#[derive(Debug, Clone, Default)]
pub struct TaskController {
    intake: CancellationToken,
    requests: TaskTracker,
    work: CancellationToken,
    scenes: TaskTracker,
}

impl TaskController {
    /// A controller with nothing running.
    pub fn new() -> Self {
        Self::default()
    }

    /// Cancelled when the daemon stops taking requests: the bus loops watch it.
    pub fn intake(&self) -> &CancellationToken {
        &self.intake
    }

    /// The bus loops and the tasks answering requests.
    pub fn requests(&self) -> &TaskTracker {
        &self.requests
    }

    /// Cancelled when the scenes stop, after the requests in flight.
    pub fn work(&self) -> &CancellationToken {
        &self.work
    }

    /// The scene tasks.
    pub fn scenes(&self) -> &TaskTracker {
        &self.scenes
    }

    /// Stops taking requests and gives those in flight `grace` to finish; then stops the
    /// scenes and gives them `grace` more. Returns how each stage went (a stage that ran
    /// out of time has its tasks left to be dropped with the runtime).
    pub async fn terminate(&self, grace: Duration) -> Teardown {
        self.intake.cancel();
        self.requests.close();
        let requests_finished = tokio::time::timeout(grace, self.requests.wait()).await.is_ok();
        self.work.cancel();
        self.scenes.close();
        let scenes_stopped = tokio::time::timeout(grace, self.scenes.wait()).await.is_ok();
        Teardown {
            requests_finished,
            scenes_stopped,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A request in flight finishes before the scenes are told to stop; a task that
    /// outlives the grace period is reported, not waited for.
    #[tokio::test(flavor = "current_thread")]
    async fn issue_15_requests_finish_before_the_scenes_stop_and_each_stage_is_bounded() {
        let controller = TaskController::new();
        let order = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        {
            let (work, order) = (controller.work().clone(), order.clone());
            controller.requests().spawn(async move {
                tokio::time::sleep(Duration::from_millis(50)).await;
                let stopped = work.is_cancelled();
                order
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push(("request", stopped));
            });
        }
        {
            let (work, order) = (controller.work().clone(), order.clone());
            controller.scenes().spawn(async move {
                work.cancelled().await;
                order
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push(("scene", true));
            });
        }
        let teardown = controller.terminate(Duration::from_millis(500)).await;
        assert_eq!(
            teardown,
            Teardown {
                requests_finished: true,
                scenes_stopped: true
            }
        );
        assert_eq!(
            *order.lock().unwrap_or_else(|p| p.into_inner()),
            [("request", false), ("scene", true)],
            "the request ran to its end with the scenes still up"
        );

        let stuck = TaskController::new();
        stuck.requests().spawn(std::future::pending::<()>());
        let teardown = stuck.terminate(Duration::from_millis(100)).await;
        assert!(!teardown.requests_finished);
        assert!(teardown.scenes_stopped, "no scene task: nothing to wait for");
    }
}
