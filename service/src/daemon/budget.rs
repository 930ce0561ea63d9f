//! The memory that queued clouds may hold, per scene and for the whole daemon: a flood of
//! big clouds is refused as `busy` instead of growing the daemon without bound. A cloud is
//! charged when it is queued and released when its scene is done with it.

use std::sync::Arc;

use tokio::sync::{OwnedSemaphorePermit, Semaphore, TryAcquireError};

use super::error::RequestError;

/// The unit of a charge, bytes (semaphore permits count in `u32`).
const UNIT: usize = 1 << 10;

/// Budgets, in bytes of queued cloud data.
#[derive(Debug, Clone)]
pub struct Budget {
    daemon: Arc<Semaphore>,
    daemon_bytes: usize,
    scene_bytes: usize,
}

/// One scene's share of the budget.
#[derive(Debug, Clone)]
pub struct SceneBudget(Arc<Semaphore>);

/// What a queued cloud holds of the budgets; dropping it gives them back.
#[derive(Debug)]
pub struct Charge {
    _daemon: Option<OwnedSemaphorePermit>,
    _scene: Option<OwnedSemaphorePermit>,
}

impl Charge {
    /// Nothing charged (a request without a cloud).
    pub fn none() -> Self {
        Self {
            _daemon: None,
            _scene: None,
        }
    }
}

fn units(bytes: usize) -> u32 {
    u32::try_from(bytes.div_ceil(UNIT)).unwrap_or(u32::MAX)
}

impl Budget {
    /// At most `daemon_bytes` of queued clouds in all, `scene_bytes` in one scene.
    pub fn new(daemon_bytes: usize, scene_bytes: usize) -> Self {
        let permits = (units(daemon_bytes) as usize).min(Semaphore::MAX_PERMITS);
        Self {
            daemon: Arc::new(Semaphore::new(permits)),
            daemon_bytes,
            scene_bytes,
        }
    }

    /// A new scene's share.
    pub fn scene(&self) -> SceneBudget {
        let permits = (units(self.scene_bytes) as usize).min(Semaphore::MAX_PERMITS);
        SceneBudget(Arc::new(Semaphore::new(permits)))
    }

    /// Charges a cloud of `bytes` to `scene` and to the daemon, or refuses it as `busy`
    /// when either budget has not that much left.
    pub fn charge(&self, scene_id: &str, scene: &SceneBudget, bytes: usize) -> Result<Charge, RequestError> {
        let n = units(bytes);
        let over = |whose: &'static str, budget: usize| RequestError::OverBudget {
            scene: scene_id.to_string(),
            bytes,
            whose,
            budget,
        };
        let scene_permit = match scene.0.clone().try_acquire_many_owned(n) {
            Ok(p) => p,
            Err(TryAcquireError::NoPermits | TryAcquireError::Closed) => {
                return Err(over("the scene's", self.scene_bytes));
            }
        };
        let daemon_permit = match self.daemon.clone().try_acquire_many_owned(n) {
            Ok(p) => p,
            Err(TryAcquireError::NoPermits | TryAcquireError::Closed) => {
                return Err(over("the daemon's", self.daemon_bytes));
            }
        };
        Ok(Charge {
            _daemon: Some(daemon_permit),
            _scene: Some(scene_permit),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn charges_are_bounded_per_scene_and_in_all_and_come_back() {
        let budget = Budget::new(3 << 20, 2 << 20);
        let (a, b) = (budget.scene(), budget.scene());
        let first = budget.charge("a", &a, 1 << 20).unwrap();
        let _second = budget.charge("a", &a, 1 << 20).unwrap();
        let e = budget.charge("a", &a, 1).unwrap_err();
        assert!(e.to_string().contains("the scene's"), "{e}");
        let _third = budget.charge("b", &b, 1 << 20).unwrap();
        let e = budget.charge("b", &b, 1).unwrap_err();
        assert!(e.to_string().contains("the daemon's"), "{e}");
        assert_eq!(e.code(), rummage_schemas::bus::ErrorCode::Busy);
        drop(first);
        budget.charge("b", &b, 1 << 20).unwrap();
    }
}
