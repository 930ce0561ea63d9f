//! Perception results into their wire form (`rummage_schemas::perception`).

use std::time::Duration;

use rummage_schemas::perception::{
    ObjectInfo, PerceptionReport, PerceptionTimings, PointCounts, SupportInfo,
};

use crate::perception::{ObjectBox, Perception};

/// Milliseconds of a duration.
pub fn millis(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// One object box on the wire.
pub fn object_info(o: &ObjectBox) -> ObjectInfo {
    ObjectInfo {
        id: o.id,
        center: o.center.coords.into(),
        size: o.size.into(),
        yaw: o.yaw,
        points: o.points,
        graspable: o.graspable,
        movable: o.movable,
        occluded_by: o.occluded_by.clone(),
        depth_extended: o.depth_extended,
        extended_to_support: o.extended_to_support,
        colour: o.colour,
    }
}

/// The report of `rummage perceive`, with `timings` in place of the run's own.
pub fn perception_report(p: &Perception, timings_ms: PerceptionTimings) -> PerceptionReport {
    PerceptionReport {
        points: PointCounts {
            total: p.total_points,
            // At most `PerceptionConfig::MAX_PIXEL_STRIDE` (8).
            pixel_stride: u32::try_from(p.pixel_stride).unwrap_or(u32::MAX),
            valid: p.valid_points,
            in_workspace: p.workspace_points,
        },
        support: SupportInfo {
            normal: p.support.normal.into(),
            offset: p.support.offset,
            inliers: p.support_inliers,
        },
        camera_in_support: p.frame.camera_in_support().coords.into(),
        objects: p.objects.iter().map(object_info).collect(),
        timings_ms,
    }
}
