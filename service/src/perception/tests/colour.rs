//! The colour field of a cloud, as docs/protocol.md promises it (issue 14): `rgb` or `rgba`,
//! float32, uint32 or int32, read as a packed 0x00RRGGBB in the cloud's byte order.

use rummage_schemas::cloud::{PointCloud2, PointField, datatype};

use crate::perception::decode;

fn cloud_with_colour(name: &str, kind: u8, packed: u32) -> PointCloud2 {
    let field = |name: &str, offset, datatype| PointField {
        name: name.into(),
        offset,
        datatype,
        count: 1,
    };
    let mut data = Vec::new();
    for v in [0.0f32, 0.0, 1.0] {
        data.extend(v.to_le_bytes());
    }
    data.extend(packed.to_le_bytes());
    PointCloud2 {
        height: 1,
        width: 1,
        fields: vec![
            field("x", 0, datatype::FLOAT32),
            field("y", 4, datatype::FLOAT32),
            field("z", 8, datatype::FLOAT32),
            field(name, 12, kind),
        ],
        is_bigendian: false,
        point_step: 16,
        row_step: 16,
        data,
        is_dense: true,
    }
}

#[test]
fn issue_14_rgb_and_rgba_are_read_as_float32_uint32_or_int32() {
    let packed = 0x00C8_1E0A; // r 200, g 30, b 10
    for name in ["rgb", "rgba"] {
        for kind in [datatype::FLOAT32, datatype::UINT32, datatype::INT32] {
            let cloud = decode(&cloud_with_colour(name, kind, packed), 10).expect("decodes");
            let colours = cloud.colours.expect("a colour per point");
            assert_eq!(colours[0], [200, 30, 10], "{name} as datatype {kind}");
        }
    }
    // Another type carries no colour the daemon reads; the cloud itself is still good.
    let cloud = decode(&cloud_with_colour("rgb", datatype::UINT16, packed), 10).expect("decodes");
    assert!(cloud.colours.is_none());
}
