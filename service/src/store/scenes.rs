//! The scene records in one redb database in the state directory: one key per scene, one
//! fsynced transaction per write (redb's default durability), so a record is either the
//! old one or the new one after a crash.

use std::path::{Path, PathBuf};

use redb::{Database, ReadableTable, TableDefinition};
use rummage_schemas::store::{SceneRecord, SceneRecordV1, SceneRecordV2, SceneRecordV3};
use rummage_schemas::{Encoding, decode, encode};

const SCENES: TableDefinition<&str, &[u8]> = TableDefinition::new("scenes");
/// Records that failed their check on load, kept aside exactly as they were read.
const QUARANTINE: TableDefinition<&str, &[u8]> = TableDefinition::new("quarantine");

/// The first bytes of a checksummed record: this tag, then the CRC-32 (IEEE, little-endian)
/// of the rest, then the bincode record. Records written before checksums have no tag.
const CHECKED: &[u8; 4] = b"RCK1";

/// `payload` framed with [`CHECKED`] and its CRC-32.
fn framed(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + 8);
    out.extend_from_slice(CHECKED);
    out.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// Why a stored record was not loaded.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The checksum does not match: the bytes changed after they were written.
    #[error("checksum mismatch (stored {stored:08x}, computed {computed:08x})")]
    Checksum {
        /// The CRC-32 stored with the record.
        stored: u32,
        /// The CRC-32 of the bytes read.
        computed: u32,
    },
    /// The record is too short to hold its checksum.
    #[error("truncated record ({0} bytes)")]
    Truncated(usize),
    /// The bytes check out but do not decode as any known layout.
    #[error("undecodable record: {0}")]
    Decode(#[from] rummage_schemas::CodecError),
}

/// The bytes the store keeps for `record`: framed with its checksum.
pub fn encode_stored(record: &SceneRecord) -> Result<Vec<u8>, StoreError> {
    Ok(framed(&encode(record, Encoding::Bincode)?))
}

/// A stored value: checked (and then decoded) when it carries a checksum, decoded as an
/// older unchecked record when it does not.
pub fn decode_stored(bytes: &[u8]) -> Result<SceneRecord, RecordError> {
    let Some(rest) = bytes.strip_prefix(CHECKED) else {
        return Ok(decode_record(bytes)?);
    };
    let (crc, payload) = rest
        .split_first_chunk::<4>()
        .ok_or(RecordError::Truncated(bytes.len()))?;
    let (stored, computed) = (u32::from_le_bytes(*crc), crc32fast::hash(payload));
    if stored != computed {
        return Err(RecordError::Checksum { stored, computed });
    }
    Ok(decode_record(payload)?)
}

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
    /// The state file exists but cannot be opened: it is left exactly as it is.
    #[error(
        "state file {path} is damaged ({reason}); it was left untouched: move it aside (for example `mv {path} {path}.damaged`) and start again with no scenes, or restore it from a backup"
    )]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What redb said (or asserted).
        reason: String,
    },
    /// A record could not be encoded.
    #[error("scene record: {0}")]
    Encode(#[from] rummage_schemas::CodecError),
}

fn db_error(e: impl std::fmt::Display) -> StoreError {
    StoreError::Database(e.to_string())
}

/// A stored record that failed its check or no longer decodes: its scene and why.
#[derive(Debug)]
pub struct Unreadable {
    /// The scene.
    pub scene: String,
    /// Why.
    pub reason: RecordError,
}

/// A stored record: the current layout, the one before arms and failed moves' kinds were
/// enums, the one before outcomes were kept per action, or the one before failed moves
/// were kept (read as a scene with none). On failure, the current layout's error.
fn decode_record(bytes: &[u8]) -> Result<SceneRecord, rummage_schemas::CodecError> {
    decode::<SceneRecord>(bytes, Encoding::Bincode).or_else(|e| {
        decode::<SceneRecordV3>(bytes, Encoding::Bincode)
            .or_else(|_| decode::<SceneRecordV2>(bytes, Encoding::Bincode).map(SceneRecordV3::from))
            .or_else(|_| {
                decode::<SceneRecordV1>(bytes, Encoding::Bincode)
                    .map(|r| SceneRecordV3::from(SceneRecordV2::from(r)))
            })
            .ok()
            .and_then(SceneRecordV3::into_current)
            .ok_or(e)
    })
}

/// What a panic carried, as text.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "redb panicked".to_string())
}

/// Opens or creates the database at `path`. redb 2 asserts (panics) on some damaged files
/// (truncated, or with bytes appended); an existing file that does not open, by an error
/// or by such a panic, is reported as [`StoreError::Damaged`] and never written to. An
/// existing empty file is a loud warning: the scenes of an earlier run were expected there.
fn open_guarded(path: &Path) -> Result<Database, StoreError> {
    let existing = std::fs::metadata(path).ok().map(|m| m.len());
    if existing == Some(0) {
        tracing::warn!(
            "state file {} is empty: starting with no scenes (if an earlier run stored scenes, they are lost)",
            path.display()
        );
    }
    if existing.is_none_or(|len| len == 0) {
        return Database::create(path).map_err(db_error);
    }
    // redb may write to a file it opens (a repair, a truncation) before it gives up, so
    // it first opens a copy: the original is opened only once the copy opened cleanly.
    let damaged = |reason: String| StoreError::Damaged {
        path: path.to_path_buf(),
        reason,
    };
    let probe = path.with_extension("redb.probe");
    std::fs::copy(path, &probe).map_err(|e| damaged(format!("could not copy it to check it: {e}")))?;
    let checked = open_catching(&probe);
    let _ = std::fs::remove_file(&probe);
    match checked {
        Ok(db) => drop(db),
        Err(reason) => return Err(damaged(reason)),
    }
    open_catching(path).map_err(damaged)
}

/// Opens or creates `path`, a redb error or assertion (panic) as text.
fn open_catching(path: &Path) -> Result<Database, String> {
    // Silence the default hook's backtrace for redb's assertions: the error says it all.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let opened = std::panic::catch_unwind(|| Database::create(path));
    std::panic::set_hook(hook);
    match opened {
        Ok(Ok(db)) => Ok(db),
        Ok(Err(e)) => Err(e.to_string()),
        Err(payload) => Err(panic_text(payload.as_ref())),
    }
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
        let db = open_guarded(&path)?;
        let txn = db.begin_write().map_err(db_error)?;
        txn.open_table(SCENES).map_err(db_error)?;
        txn.open_table(QUARANTINE).map_err(db_error)?;
        txn.commit().map_err(db_error)?;
        Ok(Self { db, path })
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one scene's record, durably.
    pub fn put(&self, record: &SceneRecord) -> Result<(), StoreError> {
        let bytes = encode_stored(record)?;
        let txn = self.db.begin_write().map_err(db_error)?;
        {
            let mut table = txn.open_table(SCENES).map_err(db_error)?;
            table
                .insert(record.scene.as_str(), bytes.as_slice())
                .map_err(db_error)?;
        }
        txn.commit().map_err(db_error)
    }

    /// Forgets a scene, its quarantined record too; whether it was stored.
    pub fn remove(&self, scene: &str) -> Result<bool, StoreError> {
        let txn = self.db.begin_write().map_err(db_error)?;
        let existed = {
            let mut table = txn.open_table(SCENES).map_err(db_error)?;
            let mut quarantine = txn.open_table(QUARANTINE).map_err(db_error)?;
            let quarantined = quarantine.remove(scene).map_err(db_error)?.is_some();
            table.remove(scene).map_err(db_error)?.is_some() || quarantined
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
        decode_stored(value.value())
            .map(Some)
            .map_err(|e| StoreError::Database(format!("scene {scene}: {e}")))
    }

    /// Keeps the stored bytes of `scene` aside in the quarantine table, exactly as they
    /// are: a record already quarantined is never overwritten. The scene's record stays
    /// where it is (the daemon refuses the scene until it is reset).
    pub fn quarantine(&self, scene: &str) -> Result<(), StoreError> {
        let txn = self.db.begin_write().map_err(db_error)?;
        {
            let table = txn.open_table(SCENES).map_err(db_error)?;
            let mut quarantine = txn.open_table(QUARANTINE).map_err(db_error)?;
            let bytes = table.get(scene).map_err(db_error)?.map(|v| v.value().to_vec());
            let already = quarantine.get(scene).map_err(db_error)?.is_some();
            if let (Some(bytes), false) = (bytes, already) {
                quarantine.insert(scene, bytes.as_slice()).map_err(db_error)?;
            }
        }
        txn.commit().map_err(db_error)
    }

    /// The quarantined bytes of `scene`, if any.
    #[cfg(test)]
    pub fn quarantined(&self, scene: &str) -> Result<Option<Vec<u8>>, StoreError> {
        let txn = self.db.begin_read().map_err(db_error)?;
        let table = txn.open_table(QUARANTINE).map_err(db_error)?;
        Ok(table.get(scene).map_err(db_error)?.map(|v| v.value().to_vec()))
    }

    /// Every stored record; records that no longer decode are returned as errors, by scene.
    pub fn load_all(&self) -> Result<Vec<Result<SceneRecord, Unreadable>>, StoreError> {
        let txn = self.db.begin_read().map_err(db_error)?;
        let table = txn.open_table(SCENES).map_err(db_error)?;
        let mut out = Vec::new();
        for entry in table.iter().map_err(db_error)? {
            let (key, value) = entry.map_err(db_error)?;
            let scene = key.value().to_string();
            out.push(decode_stored(value.value()).map_err(|reason| Unreadable { scene, reason }));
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
    use rummage_schemas::plan::{Arm, BoxPose, MoveKind, PlanStatus, PlanTimings, PlanarPose, SampleCounts};
    use rummage_schemas::store::{
        FailedMoveRecord, FailedMoveRecordV1, PlanReportV1, PlanReportV2, PlannedActionV1, PlannedActionV2,
    };

    /// An old record as the current layout holds it.
    fn current(old: SceneRecordV1) -> SceneRecord {
        SceneRecordV3::from(SceneRecordV2::from(old))
            .into_current()
            .expect("nothing to convert")
    }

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
        assert_eq!(read, current(old));
        assert!(read.failed_moves.is_empty());

        let mut new = read;
        new.failed_moves.push(FailedMoveRecord {
            kind: MoveKind::Push,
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
            timings_ms: PlanTimings::default(),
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

    /// A state directory written by protocol 4 (a plan's arm and a failed move's kind as
    /// names) still restores every scene, both as enums; a kind no protocol knew makes the
    /// record unreadable rather than quietly dropping the failed move (issue 15).
    #[test]
    fn issue_15_a_protocol_4_record_with_arms_and_kinds_as_names_still_loads() {
        let pose = |x: f32| PlanarPose {
            position: [x, 0.1, 0.0],
            yaw: 0.0,
        };
        let mut old = SceneRecordV3::from(SceneRecordV2::from(v1()));
        old.version = 4;
        old.last_plan = Some(PlanReportV2 {
            status: PlanStatus::Planned,
            target_object: None,
            actions: vec![PlannedActionV2 {
                object: 0,
                kind: MoveKind::PickAndPlace,
                shape: BoxPose {
                    center: [0.0, 0.1, 0.05],
                    size: [0.05, 0.05, 0.1],
                    yaw: 0.0,
                },
                from: pose(0.0),
                to: pose(0.05),
                arm: "right".into(),
                waypoints: vec![[0.0, 0.0, 0.1]],
                gain: 0.2,
            }],
            info_gain: 0.2,
            horizon_used: 1,
            samples: SampleCounts {
                target: 10,
                hidden: 10,
            },
            moves_considered: 3,
            timings_ms: PlanTimings::default(),
        });
        old.failed_moves.push(FailedMoveRecordV1 {
            kind: "pick_and_place".into(),
            size: [0.05, 0.05],
            from: pose(0.0),
            to: pose(0.05),
        });
        let bytes = encode(&old, Encoding::Bincode).expect("encodes");
        let read = decode_record(&bytes).expect("the protocol 4 layout decodes");
        let plan = read.last_plan.as_ref().expect("the plan survives");
        assert_eq!(plan.actions[0].arm, Arm::Right);
        assert_eq!(read.failed_moves[0].kind, MoveKind::PickAndPlace);
        let scene = crate::daemon::Scene::from_record(&read).expect("it restores");
        assert_eq!(scene.failed_moves(), 1);
        let written = scene.record().expect("mapped");
        assert_eq!(written.version, rummage_schemas::PROTOCOL_VERSION);
        assert_eq!(
            SceneRecord {
                version: 4,
                ..written
            },
            read,
            "and is written in the new layout, as it was"
        );

        old.failed_moves[0].kind = "throw".into();
        let bytes = encode(&old, Encoding::Bincode).expect("encodes");
        assert!(
            decode_record(&bytes).is_err(),
            "an unknown kind is not dropped in silence"
        );
    }

    /// Damaged state files (truncated by a byte, to 4096 B or to half, or with 1 MB of
    /// garbage appended) are refused with a typed error naming the file, without a panic
    /// and without a byte of the file changed.
    #[test]
    fn issue_17_a_damaged_state_file_is_refused_and_left_untouched() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        {
            let store = SceneStore::open(dir.path()).expect("a fresh store");
            let mut record = current(v1());
            for k in 0..20 {
                record.scene = format!("scene-{k}");
                store.put(&record).expect("stored");
            }
        }
        let path = dir.path().join("scenes.redb");
        let good = std::fs::read(&path).expect("the state file");
        let damages: Vec<(&str, Vec<u8>)> = vec![
            ("one byte short", good[..good.len() - 1].to_vec()),
            ("4096 bytes", good[..4096.min(good.len())].to_vec()),
            ("half", good[..good.len() / 2].to_vec()),
            ("1 MB appended", [good.clone(), vec![0xA5; 1 << 20]].concat()),
        ];
        for (what, bytes) in damages {
            std::fs::write(&path, &bytes).expect("damaged");
            match SceneStore::open(dir.path()) {
                Err(StoreError::Damaged { path: p, .. }) => assert_eq!(p, path, "{what}"),
                Err(other) => panic!("{what}: {other}"),
                Ok(_) => panic!("{what}: the damaged file opened"),
            }
            let after = std::fs::read(&path).expect("still there");
            assert!(
                after == bytes,
                "{what}: written to ({} bytes, was {})",
                after.len(),
                bytes.len()
            );
            assert!(
                !dir.path().join("scenes.redb.probe").exists(),
                "{what}: probe left"
            );
        }
        std::fs::write(&path, &good).expect("restored");
        let store = SceneStore::open(dir.path()).expect("the good file opens again");
        assert_eq!(store.load_all().expect("loads").len(), 20);
    }
}
