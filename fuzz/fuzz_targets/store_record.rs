//! A stored scene record, as the daemon loads it at start: the checksum frame, the record
//! layouts, then the scene rebuilt from it (its world model restored). Arbitrary bytes
//! never panic, and a record decoded is stored and loaded again to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rummage_service::store::{decode_stored, encode_stored};

fuzz_target!(|data: &[u8]| {
    let Ok(record) = decode_stored(data) else { return };
    let once = encode_stored(&record).expect("a decoded record encodes");
    let again = decode_stored(&once).expect("what was stored loads");
    assert_eq!(
        encode_stored(&again).expect("and encodes"),
        once,
        "store round trip"
    );
    let _ = rummage_service::daemon::Scene::from_record(&record);
});
