//! Criterion benchmark of what the daemon does to an observation put before the engine
//! sees it: the bincode of `floor_laptop_box.pcd` (4.9 MB of points) decoded into an
//! `ObservationPut`, under `rummaged`'s own allocator (jemalloc with background purging),
//! and the page faults each decode takes (a fresh page costs more than its copy).
#![allow(clippy::expect_used)] // a fixed, valid input

use criterion::{Criterion, criterion_group, criterion_main};
use rummage_client::cloud::read_pcd;
use rummage_client::observation;
use rummage_client::schemas::bus::ObservationPut;
use rummage_client::schemas::{Encoding, decode, encode};

#[cfg(all(target_os = "linux", not(target_env = "musl")))]
#[global_allocator]
static ALLOCATOR: tikv_jemallocator::Jemalloc = tikv_jemallocator::Jemalloc;

fn fixture() -> Option<Vec<u8>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../fixtures/real/floor_laptop_box.pcd"
    );
    std::fs::read(path).ok()
}

/// This process's minor page faults so far (`/proc/self/stat`'s tenth field), on Linux.
fn minor_faults() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name may hold spaces: count fields after its closing parenthesis.
    let rest = stat.rsplit_once(')')?.1;
    rest.split_whitespace().nth(7)?.parse().ok()
}

fn observation_put(c: &mut Criterion) {
    let Some(bytes) = fixture() else {
        eprintln!("fixtures/real/floor_laptop_box.pcd is missing: nothing to measure");
        return;
    };
    #[cfg(all(target_os = "linux", not(target_env = "musl")))]
    if let Err(e) = tikv_jemalloc_ctl::background_thread::write(true) {
        eprintln!("jemalloc's background purging is off ({e})");
    }
    let cloud = read_pcd(&bytes, 5_000_000).expect("the fixture reads").cloud;
    let put = encode(&observation(cloud, 1), Encoding::Bincode).expect("encodes");
    let decoded = || decode::<ObservationPut>(&put, Encoding::Bincode).expect("decodes");
    std::hint::black_box(decoded());
    const DECODES: u64 = 50;
    if let Some(before) = minor_faults() {
        for _ in 0..DECODES {
            std::hint::black_box(decoded());
        }
        if let Some(after) = minor_faults() {
            eprintln!(
                "decoding the observation put ({:.1} MB): {} page faults a decode (over {DECODES})",
                put.len() as f64 / 1e6,
                after.saturating_sub(before) / DECODES
            );
        }
    }
    c.bench_function(
        "decode observation put floor_laptop_box (bincode, jemalloc)",
        |b| b.iter(|| std::hint::black_box(decoded())),
    );
}

criterion_group!(benches, observation_put);
criterion_main!(benches);
