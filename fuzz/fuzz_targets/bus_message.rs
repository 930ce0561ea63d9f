//! Every bus message, in JSON and in bincode, as the daemon and the clients read them: the
//! version peek, then the decode. Arbitrary bytes never panic, and a message decoded
//! encodes, decodes and encodes again to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rummage_schemas::bus::{
    DaemonStatus, ErrorReply, Event, ExecutedPut, ObservationPut, PlanReply, PlanRequest, ResetReply,
    ResetRequest, WorldReply, WorldRequest, check_version,
};
use rummage_schemas::{Encoding, decode, encode};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<T: Serialize + DeserializeOwned>(bytes: &[u8], encoding: Encoding) {
    if check_version(bytes, encoding).is_err() {
        return;
    }
    let Ok(value) = decode::<T>(bytes, encoding) else {
        return;
    };
    let once = encode(&value, encoding).expect("a decoded message encodes");
    let again: T = decode(&once, encoding).expect("what was encoded decodes");
    assert_eq!(encode(&again, encoding).expect("and encodes"), once, "round trip");
}

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else {
        return;
    };
    let encoding = if kind & 0x80 == 0 {
        Encoding::Bincode
    } else {
        Encoding::Json
    };
    match kind & 0x7f {
        0 => round_trip::<ObservationPut>(bytes, encoding),
        1 => round_trip::<PlanRequest>(bytes, encoding),
        2 => round_trip::<PlanReply>(bytes, encoding),
        3 => round_trip::<WorldRequest>(bytes, encoding),
        4 => round_trip::<WorldReply>(bytes, encoding),
        5 => round_trip::<ExecutedPut>(bytes, encoding),
        6 => round_trip::<ResetRequest>(bytes, encoding),
        7 => round_trip::<ResetReply>(bytes, encoding),
        8 => round_trip::<Event>(bytes, encoding),
        9 => round_trip::<ErrorReply>(bytes, encoding),
        _ => round_trip::<DaemonStatus>(bytes, encoding),
    }
});
