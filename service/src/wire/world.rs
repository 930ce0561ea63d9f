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

/// The oldest protocol version whose snapshots this build reads: a snapshot's layout has
/// not changed since protocol 1.
const OLDEST_SNAPSHOT_VERSION: u16 = 1;

/// The model a snapshot holds.
pub fn world_from_snapshot(snapshot: &WorldSnapshot) -> Result<WorldModel, WorldError> {
    if !(OLDEST_SNAPSHOT_VERSION..=PROTOCOL_VERSION).contains(&snapshot.version) {
        return Err(WorldError::BadSnapshot(format!(
            "protocol version {} (this build reads {OLDEST_SNAPSHOT_VERSION} to {PROTOCOL_VERSION})",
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
