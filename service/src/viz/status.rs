//! One `Log` line per request and per event of a scene, for the status panel: what each
//! observation and plan did and how long it took, and every refusal as an error.

use foxglove::messages::Log;
use foxglove::messages::log::Level;
use rummage_engine::scene::Integrated;
use rummage_schemas::bus::{Event, EventKind, PlanReply};

use super::geometry::timestamp;

fn line(scene: &str, stamp_ns: u64, level: Level, message: String) -> Log {
    Log {
        timestamp: Some(timestamp(stamp_ns)),
        level: level as i32,
        message,
        name: format!("rummaged/{scene}"),
        ..Default::default()
    }
}

/// An observation integrated.
pub fn observed(scene: &str, stamp_ns: u64, done: &Integrated) -> Log {
    line(
        scene,
        stamp_ns,
        Level::Info,
        format!(
            "observation {}: {} objects, {} voxels changed; perceive {:.1} ms, map {:.1} ms",
            done.sequence,
            done.objects,
            done.changed,
            done.perceive_time.as_secs_f64() * 1e3,
            done.map_time.as_secs_f64() * 1e3
        ),
    )
}

/// A plan made.
pub fn planned(scene: &str, stamp_ns: u64, reply: &PlanReply) -> Log {
    let p = &reply.plan;
    let t = &p.timings_ms;
    line(
        scene,
        stamp_ns,
        Level::Info,
        format!(
            "plan {} (observation {}): {}, {} action{}, horizon {}, gain {:.3}, {} of {} samples hidden; \
             sample {:.1} ms, search {:.1} ms, total {:.1} ms",
            reply.iteration,
            reply.observation_sequence,
            p.status,
            p.actions.len(),
            if p.actions.len() == 1 { "" } else { "s" },
            p.horizon_used,
            p.info_gain,
            p.samples.hidden,
            p.samples.target,
            t.sample,
            t.plan,
            t.total
        ),
    )
}

/// An event, or `None` for the ones a request's own line already tells (an observation
/// integrated, a plan made).
pub fn event(e: &Event) -> Option<Log> {
    let stamp_ns = e.stamp_ms.saturating_mul(1_000_000);
    let (level, message) = match &e.event {
        EventKind::ObservationIntegrated { .. } | EventKind::PlanMade { .. } => return None,
        EventKind::TargetFound { object } => (
            Level::Info,
            match object {
                Some(o) => format!("target found: object {o}"),
                None => "target found".into(),
            },
        ),
        EventKind::Executed { iteration, applied } => (
            Level::Info,
            format!("executed report for plan {iteration}: {applied} move(s) applied"),
        ),
        EventKind::Reset => (Level::Warning, "reset: the scene holds nothing now".into()),
        EventKind::Error { code, message } => {
            (Level::Error, format!("refused ({}): {message}", code.words()))
        }
    };
    Some(line(&e.scene, stamp_ns, level, message))
}
