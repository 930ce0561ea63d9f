//! World model snapshots to and from their wire form.

use rummage_schemas::PROTOCOL_VERSION;
use rummage_schemas::world::{VoxelCounts, WorldSnapshot};

use crate::world::{StateCounts, WorldError, WorldModel, WorldParts};

/// The snapshot of `model`.
pub fn world_snapshot(model: &WorldModel) -> WorldSnapshot {
    let parts = model.to_parts();
    WorldSnapshot {
        version: PROTOCOL_VERSION,
        resolution: parts.resolution,
        origin: parts.origin,
        dims: parts.dims,
        slots: parts.slots,
        bricks: parts.bricks,
    }
}

/// The model a snapshot holds.
pub fn world_from_snapshot(snapshot: &WorldSnapshot) -> Result<WorldModel, WorldError> {
    if snapshot.version != PROTOCOL_VERSION {
        return Err(WorldError::BadSnapshot(format!(
            "protocol version {} (this build reads {PROTOCOL_VERSION})",
            snapshot.version
        )));
    }
    WorldModel::from_parts(&WorldParts {
        resolution: snapshot.resolution,
        origin: snapshot.origin,
        dims: snapshot.dims,
        slots: snapshot.slots.clone(),
        bricks: snapshot.bricks.clone(),
    })
}

/// Voxel counts on the wire.
pub fn voxel_counts(c: &StateCounts) -> VoxelCounts {
    VoxelCounts {
        free: c.free(),
        occupied: c.occupied(),
        unknown: c.unknown(),
    }
}
