//! The PCD and PLY readers of the client (`rummage_client::cloud::read_cloud_file`):
//! arbitrary bytes never panic, and a cloud read has exactly the bytes its layout says.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else {
        return;
    };
    let name = if kind % 2 == 0 { "cloud.pcd" } else { "cloud.ply" };
    if let Ok(file) = rummage_client::cloud::read_cloud_file(name, bytes, 100_000) {
        let c = &file.cloud;
        assert_eq!(
            c.data.len() as u64,
            u64::from(c.row_step) * u64::from(c.height),
            "{name}: data and layout disagree"
        );
    }
});
