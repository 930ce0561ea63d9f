//! The colour field of a cloud, as docs/protocol.md promises it (issue 14): `rgb` or `rgba`,
//! float32, uint32 or int32, read as a packed 0x00RRGGBB in the cloud's byte order.

use crate::perception::{RawCloud, RawField, datatype, decode};

/// The bytes of one point at (0, 0, 1) whose colour field holds `packed`.
fn one_point(packed: u32) -> Vec<u8> {
    let mut data = Vec::new();
    for v in [0.0f32, 0.0, 1.0] {
        data.extend(v.to_le_bytes());
    }
    data.extend(packed.to_le_bytes());
    data
}

/// That point's layout, the colour field called `name` of type `kind`.
fn layout<'a>(name: &'a str, kind: u8, data: &'a [u8]) -> RawCloud<'a> {
    let field = |name, offset, datatype| RawField {
        name,
        offset,
        datatype,
    };
    RawCloud {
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
    }
}

#[test]
fn issue_14_rgb_and_rgba_are_read_as_float32_uint32_or_int32() {
    let packed = 0x00C8_1E0A; // r 200, g 30, b 10
    for name in ["rgb", "rgba"] {
        for kind in [datatype::FLOAT32, datatype::UINT32, datatype::INT32] {
            let data = one_point(packed);
            let cloud = decode(layout(name, kind, &data), 10).expect("decodes");
            let colours = cloud.colours.expect("a colour per point");
            assert_eq!(colours[0], [200, 30, 10], "{name} as datatype {kind}");
        }
    }
    // Another type carries no colour the daemon reads; the cloud itself is still good.
    let data = one_point(packed);
    let cloud = decode(layout("rgb", datatype::UINT16, &data), 10).expect("decodes");
    assert!(cloud.colours.is_none());
}

#[test]
fn issue_19_a_big_endian_clouds_colour_is_read_in_its_byte_order() {
    let big_endian = |data: &[u8]| {
        let cloud = RawCloud {
            is_bigendian: true,
            ..layout("rgb", datatype::UINT32, data)
        };
        decode(cloud, 10).expect("decodes")
    };
    // The same point and colour with every field big-endian: the colour's bytes are picked
    // from the other end of the word.
    let packed = 0x00C8_1E0Au32;
    let mut data = Vec::new();
    for v in [0.0f32, 0.0, 1.0] {
        data.extend(v.to_be_bytes());
    }
    data.extend(packed.to_be_bytes());
    let cloud = big_endian(&data);
    assert_eq!(cloud.points[0].z, 1.0);
    assert_eq!(cloud.colours.expect("a colour per point")[0], [200, 30, 10]);
    // Little-endian bytes read as big-endian give another colour: the order is honoured
    // (1.0's bytes read the other way round are still a finite float).
    let swapped = big_endian(&one_point(packed));
    assert_eq!(swapped.colours.expect("a colour per point")[0], [30, 200, 0]);
}
