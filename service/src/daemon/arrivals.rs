//! The puts of each scene that have arrived but are not yet queued to it, so that a plan
//! waits for the puts its client sent before it. The bus hands puts and queries to
//! separate loops, and a put is decoded before it is queued to its scene: without this, a
//! plan naming an observation whose sequence the scene has passed (its source started over)
//! would run on the world before that observation.
//!
//! Counts are kept per scene and per kind of put ([`PutKind`]): each kind's puts are queued
//! in the order they arrive (one loop each), so "as many queued as had arrived" means those
//! very puts are queued.

use std::collections::HashMap;
use std::sync::Mutex;

use tokio::sync::watch;

/// What a put carries: each kind is decoded and queued by its own loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PutKind {
    /// An observation (a cloud).
    Observation,
    /// An executed report.
    Executed,
}

/// The number of [`PutKind`]s.
const PUT_KINDS: usize = 2;

impl PutKind {
    fn index(self) -> usize {
        match self {
            PutKind::Observation => 0,
            PutKind::Executed => 1,
        }
    }
}

/// Per scene and kind, the puts arrived and those queued (or refused) since.
#[derive(Debug, Default)]
pub struct Arrivals {
    scenes: Mutex<HashMap<String, [Option<Tally>; PUT_KINDS]>>,
}

#[derive(Debug)]
struct Tally {
    arrived: u64,
    queued: watch::Sender<u64>,
}

/// The puts of one scene that had arrived when a request did: await
/// [`PutsAhead::queued`] before queueing the request behind them.
#[derive(Debug, Default)]
pub struct PutsAhead {
    waits: Vec<(watch::Receiver<u64>, u64)>,
}

impl Arrivals {
    /// A put of `scene` has arrived (call in the bus's delivery order, before decoding it).
    pub fn arrived(&self, scene: &str, kind: PutKind) {
        let mut scenes = self.scenes.lock().unwrap_or_else(|p| p.into_inner());
        let tallies = scenes.entry(scene.to_string()).or_default();
        let tally = tallies[kind.index()].get_or_insert_with(|| Tally {
            arrived: 0,
            queued: watch::channel(0).0,
        });
        tally.arrived += 1;
    }

    /// The oldest put of `scene` of this kind not yet queued has been queued to the scene,
    /// or refused. A scene whose puts are all queued is forgotten.
    pub fn queued(&self, scene: &str, kind: PutKind) {
        let mut scenes = self.scenes.lock().unwrap_or_else(|p| p.into_inner());
        let Some(tallies) = scenes.get_mut(scene) else {
            return;
        };
        if let Some(tally) = &mut tallies[kind.index()] {
            tally.queued.send_modify(|q| *q = (*q + 1).min(tally.arrived));
            if *tally.queued.borrow() >= tally.arrived {
                // Waiters keep their receivers: they see the last count.
                tallies[kind.index()] = None;
            }
        }
        if tallies.iter().all(Option::is_none) {
            scenes.remove(scene);
        }
    }

    /// The puts of `scene` that have arrived so far and are not yet queued (call in the
    /// bus's delivery order, when a request arrives).
    pub fn ahead(&self, scene: &str) -> PutsAhead {
        let scenes = self.scenes.lock().unwrap_or_else(|p| p.into_inner());
        let waits = scenes
            .get(scene)
            .map(|tallies| {
                tallies
                    .iter()
                    .flatten()
                    .map(|t| (t.queued.subscribe(), t.arrived))
                    .collect()
            })
            .unwrap_or_default();
        PutsAhead { waits }
    }

    /// Scenes with puts not yet queued.
    #[cfg(test)]
    fn scenes(&self) -> usize {
        self.scenes.lock().unwrap_or_else(|p| p.into_inner()).len()
    }
}

impl PutsAhead {
    /// Until every put that had arrived is queued (or refused).
    pub async fn queued(self) {
        for (mut queued, arrived) in self.waits {
            // A forgotten tally's sender is gone after its last count, which is enough.
            let _ = queued.wait_for(|q| *q >= arrived).await;
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use std::time::Duration;

    use super::*;

    async fn done(ahead: PutsAhead) -> bool {
        tokio::time::timeout(Duration::from_millis(20), ahead.queued())
            .await
            .is_ok()
    }

    #[tokio::test]
    async fn a_request_waits_for_the_puts_that_arrived_before_it_only() {
        let arrivals = Arrivals::default();
        assert!(done(arrivals.ahead("a")).await, "nothing arrived: no wait");
        arrivals.arrived("a", PutKind::Observation);
        arrivals.arrived("a", PutKind::Observation);
        arrivals.arrived("b", PutKind::Observation);
        arrivals.arrived("a", PutKind::Executed);
        let (first, other) = (arrivals.ahead("a"), arrivals.ahead("b"));
        // Arrived after the request: not waited for.
        arrivals.arrived("a", PutKind::Observation);
        arrivals.queued("a", PutKind::Observation);
        arrivals.queued("a", PutKind::Executed);
        let first_again = arrivals.ahead("a");
        assert!(
            !done(first_again).await,
            "one of the first two observations is still decoding"
        );
        arrivals.queued("a", PutKind::Observation);
        assert!(
            done(first).await,
            "both observations and the report ahead of it are queued"
        );
        assert!(!done(arrivals.ahead("b")).await, "scene b's put is not queued");
        arrivals.queued("a", PutKind::Observation);
        arrivals.queued("b", PutKind::Observation);
        assert!(done(other).await);
        assert_eq!(arrivals.scenes(), 0, "every put queued: nothing kept");
        // More queued than arrived (a put that arrived before a tally was forgotten) is
        // ignored.
        arrivals.queued("a", PutKind::Observation);
        assert_eq!(arrivals.scenes(), 0);
    }
}
