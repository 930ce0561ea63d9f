//! Request counters and plan latency percentiles, for the status queryable.

use std::collections::VecDeque;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use rummage_schemas::bus::{LatencyMs, RequestCounts};

/// Plans whose latencies the percentiles cover.
const WINDOW: usize = 1_000;

/// Which counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Counter {
    /// Observations integrated.
    Observation,
    /// Plans answered.
    Plan,
    /// World queries answered.
    World,
    /// Executed reports applied.
    Executed,
    /// Resets.
    Reset,
    /// Requests refused.
    Error,
}

/// The daemon's counters.
#[derive(Debug, Default)]
pub struct Stats {
    counts: [AtomicU64; 6],
    latencies: Mutex<VecDeque<f64>>,
}

impl Stats {
    /// Counts one request.
    pub fn count(&self, counter: Counter) {
        self.counts[counter as usize].fetch_add(1, Ordering::Relaxed);
    }

    /// Records one plan's latency.
    pub fn plan_latency(&self, ms: f64) {
        let mut l = self.latencies.lock().unwrap_or_else(|p| p.into_inner());
        if l.len() == WINDOW {
            l.pop_front();
        }
        l.push_back(ms);
    }

    /// The counters now.
    pub fn counts(&self) -> RequestCounts {
        let c = |k: Counter| self.counts[k as usize].load(Ordering::Relaxed);
        RequestCounts {
            observations: c(Counter::Observation),
            plans: c(Counter::Plan),
            worlds: c(Counter::World),
            executed: c(Counter::Executed),
            resets: c(Counter::Reset),
            errors: c(Counter::Error),
        }
    }

    /// Percentiles of the latest plans' latencies.
    pub fn latency(&self) -> LatencyMs {
        let mut v: Vec<f64> = {
            let l = self.latencies.lock().unwrap_or_else(|p| p.into_inner());
            l.iter().copied().collect()
        };
        if v.is_empty() {
            return LatencyMs::default();
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        LatencyMs {
            count: v.len() as u64,
            p50: at(0.5),
            p90: at(0.9),
            p99: at(0.99),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_known_latencies() {
        let s = Stats::default();
        assert_eq!(s.latency().count, 0);
        for ms in 1..=100 {
            s.plan_latency(f64::from(ms));
        }
        let l = s.latency();
        assert_eq!((l.count, l.p50, l.p90, l.p99), (100, 51.0, 90.0, 99.0));
        s.count(Counter::Plan);
        s.count(Counter::Plan);
        assert_eq!(s.counts().plans, 2);
    }
}
