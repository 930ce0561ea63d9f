//! ROS 2 `sensor_msgs/PointCloud2` in CDR, as rmw_zenoh carries it: arbitrary bytes never
//! panic, and a message decoded encodes and decodes again to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rummage_schemas::ros2::RosPointCloud2;

fuzz_target!(|data: &[u8]| {
    let Ok(msg) = RosPointCloud2::from_cdr(data, 1 << 20) else {
        return;
    };
    let once = msg.to_cdr().expect("a decoded message encodes");
    let again = RosPointCloud2::from_cdr(&once, 1 << 21).expect("what was encoded decodes");
    assert_eq!(again.to_cdr().expect("and encodes"), once, "CDR round trip");
    // And into the daemon's cloud type.
    let _ = again.into_cloud();
});
