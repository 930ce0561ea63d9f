//! A PointCloud2 from outside (bincode or JSON, as an observation carries it) through the
//! engine's cloud decoder: arbitrary layouts never panic, a decoded cloud has at most the
//! points the layout holds, and a strided decode (the stride from the first byte) keeps the
//! pixels the whole decode's strided copy keeps.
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
    let stride = usize::from(kind / 2 % 8) + 1;
    let raw = rummage_service::wire::raw_cloud(&cloud);
    let whole = rummage_engine::perception::decode(raw.clone(), 100_000);
    if let Ok(decoded) = &whole {
        let points = u64::from(cloud.width) * u64::from(cloud.height);
        assert!(
            decoded.len() as u64 <= points,
            "more points than the layout holds"
        );
    }
    let strided = rummage_engine::perception::decode_strided(raw, 100_000, stride);
    match (&whole, &strided) {
        (Ok(whole), Ok(strided)) => {
            let kept = whole.strided(stride);
            assert_eq!((strided.width, strided.height), (kept.width, kept.height));
            assert_eq!(strided.colours, kept.colours);
            let same = |a: &rummage_engine::math::Point3, b: &rummage_engine::math::Point3| {
                a == b || (a.x.is_nan() && b.x.is_nan())
            };
            assert!(strided.points.iter().zip(&kept.points).all(|(a, b)| same(a, b)));
            assert_eq!(strided.points.len(), kept.points.len());
        }
        // A strided decode may find no valid point where the whole one finds some.
        (Ok(_), Err(e)) => assert!(
            matches!(
                e,
                rummage_engine::perception::PerceptionError::NoValidPoints { .. }
            ),
            "{e}"
        ),
        (Err(_), Ok(_)) => panic!("a strided decode took a cloud the whole decode refused"),
        (Err(_), Err(_)) => {}
    }
});
