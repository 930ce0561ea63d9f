//! The cloud file readers on the real fixtures and on hand-made files (issue 3).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test fails loudly on bad data

use std::path::PathBuf;

use pcd_rs::{DynReader, DynRecord, Field};
use rummage_client::cloud::{CloudFileError, DEFAULT_MAX_POINTS, read_cloud_file, read_pcd, read_ply};
use rummage_client::schemas::cloud::{PointCloud2, datatype};

fn fixture(name: &str) -> Vec<u8> {
    let path = PathBuf::from(
        std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| env!("CARGO_MANIFEST_DIR").into()),
    )
    .join("../fixtures/real")
    .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn f32_at(cloud: &PointCloud2, index: usize, field: &str) -> f32 {
    let f = cloud.field(field).unwrap();
    let at = index * cloud.point_step as usize + f.offset as usize;
    f32::from_le_bytes(cloud.data[at..at + 4].try_into().unwrap())
}

fn u32_at(cloud: &PointCloud2, index: usize, field: &str) -> u32 {
    let f = cloud.field(field).unwrap();
    let at = index * cloud.point_step as usize + f.offset as usize;
    u32::from_le_bytes(cloud.data[at..at + 4].try_into().unwrap())
}

#[test]
fn issue_3_binary_compressed_fixtures_match_pcd_rs_point_by_point() {
    for name in ["floor_laptop_box.pcd", "table_mug_stereo.pcd"] {
        let bytes = fixture(name);
        let ours = read_pcd(&bytes, DEFAULT_MAX_POINTS).unwrap().cloud;
        assert_eq!((ours.width, ours.height), (640, 480));
        assert_eq!(ours.point_step, 16);
        assert!(!ours.is_dense);
        let names: Vec<&str> = ours.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["x", "y", "z", "rgba"]);
        let reference: Vec<DynRecord> = DynReader::from_bytes(&bytes)
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(reference.len(), ours.len());
        let mut valid = 0;
        for (i, record) in reference.iter().enumerate() {
            let [Field::F32(x), Field::F32(y), Field::F32(z), Field::U32(c)] = &record.0[..] else {
                panic!("unexpected record {record:?}");
            };
            for (want, axis) in [(x[0], "x"), (y[0], "y"), (z[0], "z")] {
                let got = f32_at(&ours, i, axis);
                assert!(
                    got.to_bits() == want.to_bits(),
                    "{name} point {i} {axis}: {got} vs {want}"
                );
            }
            assert_eq!(u32_at(&ours, i, "rgba"), c[0]);
            valid += usize::from(z[0].is_finite());
        }
        assert!(valid > 200_000, "{name}: {valid} valid points");
    }
}

#[test]
fn ascii_and_binary_pcd_read_the_same_points() {
    let header = |data: &str| {
        format!(
            "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n\
             WIDTH 3\nHEIGHT 1\nVIEWPOINT 1 2 3 1 0 0 0\nPOINTS 3\nDATA {data}\n"
        )
    };
    let ascii = header("ascii") + "0.5 -1 2.25 16711680\nnan nan nan 0\n1 2 3 255\n";
    let a = read_pcd(ascii.as_bytes(), 10).unwrap();
    assert_eq!(a.viewpoint, [1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0]);
    let mut binary = header("binary").into_bytes();
    for (x, y, z, c) in [
        (0.5f32, -1.0f32, 2.25f32, 0xFF0000u32),
        (f32::NAN, f32::NAN, f32::NAN, 0),
        (1.0, 2.0, 3.0, 255),
    ] {
        binary.extend(x.to_le_bytes());
        binary.extend(y.to_le_bytes());
        binary.extend(z.to_le_bytes());
        binary.extend(c.to_le_bytes());
    }
    let b = read_pcd(&binary, 10).unwrap();
    for cloud in [&a.cloud, &b.cloud] {
        assert_eq!(f32_at(cloud, 0, "x"), 0.5);
        assert_eq!(f32_at(cloud, 0, "z"), 2.25);
        assert!(f32_at(cloud, 1, "y").is_nan());
        assert_eq!(u32_at(cloud, 2, "rgb"), 255);
        assert!(!cloud.is_dense);
    }
    assert_eq!(a.cloud.data.len(), b.cloud.data.len());
}

#[test]
fn bad_pcd_files_are_typed_errors() {
    let ok = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
    let mut truncated = ok.as_bytes().to_vec();
    truncated.extend([0u8; 20]);
    assert!(matches!(
        read_pcd(&truncated, 10),
        Err(CloudFileError::Truncated {
            expected: 24,
            found: 20,
            ..
        })
    ));
    assert!(matches!(
        read_pcd(b"hello world\n", 10),
        Err(CloudFileError::Header { .. })
    ));
    let inconsistent = ok.replace("WIDTH 2", "WIDTH 3");
    assert!(matches!(
        read_pcd(inconsistent.as_bytes(), 10),
        Err(CloudFileError::Inconsistent { .. })
    ));
    assert!(matches!(
        read_pcd(&truncated, 1),
        Err(CloudFileError::TooManyPoints { points: 2, cap: 1 })
    ));
    let no_z = ok.replace("FIELDS x y z", "FIELDS x y w");
    assert!(matches!(
        read_pcd(no_z.as_bytes(), 10),
        Err(CloudFileError::NoCoordinates { .. })
    ));
    let unknown_type = ok.replace("TYPE F F F", "TYPE F F Q");
    assert!(read_pcd(unknown_type.as_bytes(), 10).is_err());
    let ascii = ok.replace("DATA binary", "DATA ascii") + "1 2 3\n4 five 6\n";
    assert!(matches!(
        read_pcd(ascii.as_bytes(), 10),
        Err(CloudFileError::BadValue { line: 2, .. })
    ));
    // A corrupted compressed block.
    let mut bytes = fixture("table_mug_stereo.pcd");
    let data_at = bytes
        .windows(22)
        .position(|w| w == b"DATA binary_compressed")
        .unwrap()
        + 23;
    for b in &mut bytes[data_at + 8..data_at + 4000] {
        *b = 0xFF;
    }
    assert!(matches!(
        read_pcd(&bytes, DEFAULT_MAX_POINTS),
        Err(CloudFileError::Compression(_))
    ));
    // Cut short.
    let bytes = fixture("table_mug_stereo.pcd");
    assert!(matches!(
        read_pcd(&bytes[..bytes.len() / 2], DEFAULT_MAX_POINTS),
        Err(CloudFileError::Truncated { .. })
    ));
}

fn ply_header(format: &str, colour: bool) -> String {
    let colour = if colour {
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    } else {
        ""
    };
    format!(
        "ply\nformat {format} 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty double z\n{colour}end_header\n"
    )
}

#[test]
fn ply_ascii_and_binary_little_endian_read_the_same_points() {
    let ascii = ply_header("ascii", true) + "0.5 1 2 255 0 0\n-1 -2 -3.5 0 0 255\n";
    let a = read_ply(ascii.as_bytes(), 10).unwrap();
    let mut binary = ply_header("binary_little_endian", true).into_bytes();
    for (x, y, z, rgb) in [
        (0.5f32, 1.0f32, 2.0f64, [255u8, 0, 0]),
        (-1.0, -2.0, -3.5, [0, 0, 255]),
    ] {
        binary.extend(x.to_le_bytes());
        binary.extend(y.to_le_bytes());
        binary.extend(z.to_le_bytes());
        binary.extend(rgb);
    }
    let b = read_ply(&binary, 10).unwrap();
    for cloud in [&a, &b] {
        assert_eq!((cloud.width, cloud.height), (2, 1));
        assert_eq!(f32_at(cloud, 0, "x"), 0.5);
        assert_eq!(f32_at(cloud, 1, "z"), -3.5);
        assert_eq!(cloud.field("rgb").unwrap().datatype, datatype::UINT32);
        assert_eq!(u32_at(cloud, 0, "rgb"), 0xFF0000);
        assert_eq!(u32_at(cloud, 1, "rgb"), 0x0000FF);
    }
}

#[test]
fn bad_ply_files_are_typed_errors() {
    let short = ply_header("ascii", false) + "0.5 1 2\n";
    assert!(read_ply(short.as_bytes(), 10).is_err());
    assert!(matches!(
        read_ply(b"not a ply", 10),
        Err(CloudFileError::Header { .. })
    ));
    let no_vertex =
        "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
    assert!(matches!(
        read_ply(no_vertex.as_bytes(), 10),
        Err(CloudFileError::Header { .. })
    ));
    let ok = ply_header("ascii", false) + "0.5 1 2\n1 1 1\n";
    assert!(matches!(
        read_ply(ok.as_bytes(), 1),
        Err(CloudFileError::TooManyPoints { .. })
    ));
    assert!(matches!(
        read_cloud_file("scan.xyz", b"", 10),
        Err(CloudFileError::UnknownFormat(_))
    ));
    assert!(read_cloud_file("SCAN.PLY", ok.as_bytes(), 10).is_ok());
}

/// Found by the `cloud_file` fuzz target: a PCD header whose COUNT claims a point of
/// gigabytes (`COUNT 1 177777777777777 7 11`, WIDTH 2 × HEIGHT 2) made the ASCII reader
/// reserve 9.9 GB before reading a line. Now the point size is bounded and checked.
#[test]
fn issue_17_a_pcd_header_claiming_gigabytes_is_refused_before_allocating() {
    let header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 177777777777777 7 11\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0\n";
    let e = read_cloud_file("huge.pcd", header.as_bytes(), 100_000).unwrap_err();
    assert!(matches!(e, CloudFileError::Inconsistent { .. }), "{e}");
    // A wide but honest point (33 floats, an FPFH signature) still reads.
    let fpfh = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z fpfh\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 33\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n0 0 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
    let file = read_cloud_file("fpfh.pcd", fpfh.as_bytes(), 100_000).unwrap();
    assert_eq!(file.cloud.point_step, 4 * 36);
}
