//! The scene records in one redb database in the state directory: one key per scene, one
//! fsynced transaction per write (redb's default durability), so a record is either the
//! old one or the new one after a crash.

use std::path::{Path, PathBuf};

use redb::{Database, ReadableTable, TableDefinition};
use rummage_schemas::store::{SceneRecord, SceneRecordV1, SceneRecordV2};
use rummage_schemas::{Encoding, decode, encode};

const SCENES: TableDefinition<&str, &[u8]> = TableDefinition::new("scenes");

/// Why the state directory could not be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The directory could not be created.
    #[error("state directory {path}: {source}")]
    Directory {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// redb refused.
    #[error("state database: {0}")]
    Database(String),
    /// A record could not be encoded.
    #[error("scene record: {0}")]
    Encode(#[from] rummage_schemas::CodecError),
}

fn db_error(e: impl std::fmt::Display) -> StoreError {
    StoreError::Database(e.to_string())
}

/// A stored record that no longer decodes: its scene and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unreadable {
    /// The scene.
    pub scene: String,
    /// Why.
    pub reason: String,
}

/// A stored record: the current layout, the one before outcomes were kept per action, or
/// the one before failed moves were kept (read as a scene with none). On failure, the
/// current layout's error.
fn decode_record(bytes: &[u8]) -> Result<SceneRecord, rummage_schemas::CodecError> {
    decode::<SceneRecord>(bytes, Encoding::Bincode).or_else(|e| {
        decode::<SceneRecordV2>(bytes, Encoding::Bincode)
            .or_else(|_| decode::<SceneRecordV1>(bytes, Encoding::Bincode).map(SceneRecordV2::from))
            .map(SceneRecord::from)
            .map_err(|_| e)
    })
}

/// The scene records.
#[derive(Debug)]
pub struct SceneStore {
    db: Database,
    path: PathBuf,
}

impl SceneStore {
    /// Opens (or creates) `dir/scenes.redb`.
    pub fn open(dir: &Path) -> Result<Self, StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::Directory {
            path: dir.to_path_buf(),
            source,
        })?;
        let path = dir.join("scenes.redb");
        let db = Database::create(&path).map_err(db_error)?;
        let txn = db.begin_write().map_err(db_error)?;
        txn.open_table(SCENES).map_err(db_error)?;
        txn.commit().map_err(db_error)?;
        Ok(Self { db, path })
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one scene's record, durably.
    pub fn put(&self, record: &SceneRecord) -> Result<(), StoreError> {
        let bytes = encode(record, Encoding::Bincode)?;
        let txn = self.db.begin_write().map_err(db_error)?;
        {
            let mut table = txn.open_table(SCENES).map_err(db_error)?;
            table
                .insert(record.scene.as_str(), bytes.as_slice())
                .map_err(db_error)?;
        }
        txn.commit().map_err(db_error)
    }

    /// Forgets a scene; whether it was stored.
    pub fn remove(&self, scene: &str) -> Result<bool, StoreError> {
        let txn = self.db.begin_write().map_err(db_error)?;
        let existed = {
            let mut table = txn.open_table(SCENES).map_err(db_error)?;
            table.remove(scene).map_err(db_error)?.is_some()
        };
        txn.commit().map_err(db_error)?;
        Ok(existed)
    }

    /// One scene's stored record, if it has one.
    pub fn get(&self, scene: &str) -> Result<Option<SceneRecord>, StoreError> {
        let txn = self.db.begin_read().map_err(db_error)?;
        let table = txn.open_table(SCENES).map_err(db_error)?;
        let Some(value) = table.get(scene).map_err(db_error)? else {
            return Ok(None);
        };
        Ok(Some(decode_record(value.value())?))
    }

    /// Every stored record; records that no longer decode are returned as errors, by scene.
    pub fn load_all(&self) -> Result<Vec<Result<SceneRecord, Unreadable>>, StoreError> {
        let txn = self.db.begin_read().map_err(db_error)?;
        let table = txn.open_table(SCENES).map_err(db_error)?;
        let mut out = Vec::new();
        for entry in table.iter().map_err(db_error)? {
            let (key, value) = entry.map_err(db_error)?;
            let scene = key.value().to_string();
            out.push(decode_record(value.value()).map_err(|e| Unreadable {
                scene,
                reason: e.to_string(),
            }));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Isometry3, Point3};
    use crate::perception::Intrinsics;
    use crate::wire::{camera_intrinsics, pose3, world_snapshot};
    use crate::world::WorldModel;
    use rummage_schemas::plan::{BoxPose, MoveKind, PlanStatus, PlanTimings, PlanarPose, SampleCounts};
    use rummage_schemas::store::{FailedMoveRecord, PlanReportV1, PlannedActionV1};

    fn v1() -> SceneRecordV1 {
        let world = WorldModel::new(Point3::new(-0.1, 0.0, 0.0), Point3::new(0.1, 0.2, 0.1), 0.02)
            .expect("a small world");
        SceneRecordV1 {
            version: rummage_schemas::PROTOCOL_VERSION,
            scene: "kitchen".into(),
            model_from_world: pose3(&Isometry3::identity()),
            model_from_camera: pose3(&Isometry3::translation(0.0, -0.5, 0.3)),
            intrinsics: camera_intrinsics(&Intrinsics::KINECT),
            extent: [-0.1, 0.0, 0.1, 0.2],
            objects: Vec::new(),
            world: world_snapshot(&world),
            iteration: 3,
            observations: 4,
            last_sequence: Some(4),
            last_plan: None,
            executed_iteration: Some(3),
        }
    }

    /// A state directory written before failed moves were kept still restores every scene.
    #[test]
    fn issue_7_a_record_without_failed_moves_still_loads() {
        let old = v1();
        let bytes = encode(&old, Encoding::Bincode).expect("encodes");
        let read = decode_record(&bytes).expect("the old layout decodes");
        assert_eq!(read, SceneRecord::from(SceneRecordV2::from(old)));
        assert!(read.failed_moves.is_empty());

        let mut new = read;
        new.failed_moves.push(FailedMoveRecord {
            kind: "push".into(),
            size: [0.1, 0.05],
            from: PlanarPose {
                position: [0.0, 0.1, 0.0],
                yaw: 0.2,
            },
            to: PlanarPose {
                position: [-0.2, 0.1, 0.0],
                yaw: 0.2,
            },
        });
        let bytes = encode(&new, Encoding::Bincode).expect("encodes");
        assert_eq!(decode_record(&bytes).expect("the new layout decodes"), new);
        let scene = crate::daemon::Scene::from_record(&new).expect("a valid record");
        assert_eq!(scene.record().expect("mapped").failed_moves, new.failed_moves);
    }

    /// A state directory written by protocol 1 (its plan's status and kinds as names, its
    /// snapshot of version 1) still restores every scene, the plan as enums (issue 15).
    #[test]
    fn issue_15_a_protocol_1_record_with_a_plan_still_loads() {
        let pose = |x: f32| PlanarPose {
            position: [x, 0.1, 0.0],
            yaw: 0.0,
        };
        let mut old = SceneRecordV2::from(v1());
        old.version = 1;
        old.world.version = 1;
        old.executed_iteration = Some(3);
        old.last_plan = Some(PlanReportV1 {
            status: "planned".into(),
            target_object: None,
            actions: vec![PlannedActionV1 {
                object: 0,
                kind: "push".into(),
                shape: BoxPose {
                    center: [0.0, 0.1, 0.05],
                    size: [0.05, 0.05, 0.1],
                    yaw: 0.0,
                },
                from: pose(0.0),
                to: pose(-0.05),
                arm: "left".into(),
                waypoints: Vec::new(),
                gain: 0.2,
            }],
            info_gain: 0.2,
            horizon_used: 1,
            samples: SampleCounts {
                target: 10,
                hidden: 10,
            },
            moves_considered: 3,
            timings_ms: PlanTimings {
                perceive: 0.0,
                map: 0.0,
                sample: 0.0,
                plan: 0.0,
                total: 0.0,
            },
        });
        let bytes = encode(&old, Encoding::Bincode).expect("encodes");
        let read = decode_record(&bytes).expect("the protocol 1 layout decodes");
        let plan = read.last_plan.as_ref().expect("the plan survives");
        assert_eq!(plan.status, PlanStatus::Planned);
        assert_eq!(plan.actions[0].kind, MoveKind::Push);
        assert_eq!(
            read.executed_actions,
            vec![0],
            "the old report applied every action"
        );
        let scene = crate::daemon::Scene::from_record(&read).expect("a version-1 snapshot restores");
        assert_eq!(scene.iteration(), 3);
    }
}
