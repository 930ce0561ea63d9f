//! A PointCloud2 from outside (bincode or JSON, as an observation carries it) through the
//! engine's cloud decoder: arbitrary layouts never panic, and a decoded cloud has at most
//! the points the layout holds.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rummage_schemas::Encoding;
use rummage_schemas::cloud::PointCloud2;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else {
        return;
    };
    let encoding = if kind % 2 == 0 {
        Encoding::Bincode
    } else {
        Encoding::Json
    };
    let Ok(cloud) = rummage_schemas::decode::<PointCloud2>(bytes, encoding) else {
        return;
    };
    let raw = rummage_service::wire::raw_cloud(&cloud);
    if let Ok(decoded) = rummage_engine::perception::decode(raw, 100_000) {
        let points = u64::from(cloud.width) * u64::from(cloud.height);
        assert!(
            decoded.len() as u64 <= points,
            "more points than the layout holds"
        );
    }
});
