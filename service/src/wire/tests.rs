//! Wire forms round-trip the engine's state exactly.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use rummage_engine::math::{Isometry3, Point3};
use rummage_engine::perception::decode;
use rummage_engine::testing::scene::{Solid, block, board, camera, render};
use rummage_engine::world::{SensorModel, WorldModel, integrate};
use rummage_schemas::{Encoding, decode as decode_wire, encode};

use super::world::{world_from_snapshot, world_snapshot};

fn model(res: f32) -> WorldModel {
    WorldModel::new(Point3::new(-0.5, 0.0, -0.02), Point3::new(0.5, 1.0, 0.4), res).unwrap()
}

fn observe(model: &mut WorldModel, scene: &[Solid], pose: &Isometry3) {
    let cloud = decode(&render(scene, pose, 320, 240, false, 1), 1_000_000).unwrap();
    integrate(model, &cloud, pose, None, &SensorModel::default());
}

fn eye() -> Isometry3 {
    camera(Point3::new(0.0, -0.4, 0.3), 25.0, 0.0)
}

#[test]
fn snapshots_restore_bit_identically() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut m = model(0.01);
    observe(&mut m, &scene, &eye());
    let bytes = encode(&world_snapshot(&m), Encoding::Bincode).unwrap();
    let restored = world_from_snapshot(&decode_wire(&bytes, Encoding::Bincode).unwrap()).unwrap();
    assert_eq!(restored.counts(), m.counts());
    assert_eq!(
        encode(&world_snapshot(&restored), Encoding::Bincode).unwrap(),
        bytes
    );
    let dims = m.dims();
    for z in (0..dims[2]).step_by(3) {
        for y in (0..dims[1]).step_by(3) {
            for x in 0..dims[0] {
                assert_eq!(m.state([x, y, z]), restored.state([x, y, z]));
            }
        }
    }
    let mut broken = world_snapshot(&m);
    broken.slots.pop();
    assert!(world_from_snapshot(&broken).is_err());
    broken = world_snapshot(&m);
    broken.version = 99;
    assert!(world_from_snapshot(&broken).is_err());
}
