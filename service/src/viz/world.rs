//! The clouds, the world model and the frames as Foxglove messages: the observation as a
//! `PointCloud` in the camera frame, the voxels as one `VoxelGrid` in the support frame,
//! the target samples as a coloured `PointCloud`, and the frame tree.

use foxglove::bytes::Bytes;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{FrameTransform, FrameTransforms, PackedElementField, PointCloud, VoxelGrid};
use rummage_engine::math::{Isometry3, Point2};
use rummage_engine::perception::CameraCloud;
use rummage_engine::scene::Mapped;
use rummage_engine::world::{VoxelState, WorldModel};

use super::geometry::{pose, timestamp, vector3};
use super::topics::{SceneFrame, frame_id};

/// Bytes per point or cell: x, y, z as f32 and r, g, b, a as u8.
const POINT_STRIDE: u32 = 16;
/// Bytes per voxel cell: r, g, b, a.
const CELL_STRIDE: u32 = 4;

/// Occupied voxels: opaque slate blue.
pub const OCCUPIED_RGBA: [u8; 4] = [70, 110, 200, 255];
/// Unknown voxels: a faint grey, so that what is behind shows through.
pub const UNKNOWN_RGBA: [u8; 4] = [150, 150, 150, 36];
/// A hidden target sample the latest plan leaves hidden: orange.
pub const HIDDEN_SAMPLE_RGBA: [u8; 4] = [250, 140, 20, 255];
/// A hidden target sample the latest plan reveals: green.
pub const REVEALED_SAMPLE_RGBA: [u8; 4] = [40, 200, 80, 255];
/// Points of a cloud without colour.
const UNCOLOURED: [u8; 3] = [200, 200, 200];

fn rgba_fields(float_fields: &[&str]) -> Vec<PackedElementField> {
    let mut fields: Vec<PackedElementField> = float_fields
        .iter()
        .enumerate()
        .map(|(i, name)| PackedElementField {
            name: (*name).into(),
            offset: 4 * i as u32,
            r#type: NumericType::Float32 as i32,
        })
        .collect();
    let base = 4 * float_fields.len() as u32;
    for (i, name) in ["red", "green", "blue", "alpha"].iter().enumerate() {
        fields.push(PackedElementField {
            name: (*name).into(),
            offset: base + i as u32,
            r#type: NumericType::Uint8 as i32,
        });
    }
    fields
}

fn push_point(data: &mut Vec<u8>, p: [f32; 3], rgba: [u8; 4]) {
    for c in p {
        data.extend_from_slice(&c.to_le_bytes());
    }
    data.extend_from_slice(&rgba);
}

/// The observation's valid points in the camera frame, with their colour where the cloud
/// has it.
pub fn cloud(scene: &str, stamp_ns: u64, cloud: &CameraCloud) -> PointCloud {
    let mut data = Vec::with_capacity(cloud.valid * POINT_STRIDE as usize);
    for (i, p) in cloud.points.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            continue;
        }
        let rgb = cloud
            .colours
            .as_ref()
            .and_then(|c| c.get(i).copied())
            .unwrap_or(UNCOLOURED);
        push_point(&mut data, [p.x, p.y, p.z], [rgb[0], rgb[1], rgb[2], 255]);
    }
    PointCloud {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: frame_id(scene, SceneFrame::Camera),
        pose: Some(pose(&Isometry3::identity())),
        point_stride: POINT_STRIDE,
        fields: rgba_fields(&["x", "y", "z"]),
        data: Bytes::from(data),
    }
}

/// The colour of a voxel: free voxels are transparent.
pub fn voxel_rgba(state: VoxelState) -> [u8; 4] {
    match state {
        VoxelState::Occupied => OCCUPIED_RGBA,
        VoxelState::Unknown => UNKNOWN_RGBA,
        VoxelState::Free => [0; 4],
    }
}

/// The whole world model as one grid in the support frame, one RGBA cell per voxel
/// (x fastest, then y, then z, as the schema lays them out).
pub fn world(scene: &str, stamp_ns: u64, world: &WorldModel) -> VoxelGrid {
    let [nx, ny, nz] = world.dims();
    let mut data = Vec::with_capacity((nx as usize) * (ny as usize) * (nz as usize) * CELL_STRIDE as usize);
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                data.extend_from_slice(&voxel_rgba(world.state([x, y, z])));
            }
        }
    }
    let origin = world.origin();
    let r = world.resolution();
    VoxelGrid {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: frame_id(scene, SceneFrame::Support),
        pose: Some(pose(&Isometry3::translation(origin.x, origin.y, origin.z))),
        row_count: ny,
        column_count: nx,
        cell_size: Some(vector3(r, r, r)),
        slice_stride: nx * ny * CELL_STRIDE,
        row_stride: nx * CELL_STRIDE,
        cell_stride: CELL_STRIDE,
        fields: rgba_fields(&[]),
        data: Bytes::from(data),
    }
}

/// The hidden target samples on the support (z a few millimetres up), coloured by whether
/// the latest plan reveals them.
pub fn samples(scene: &str, stamp_ns: u64, samples: &[(Point2, bool)]) -> PointCloud {
    let mut data = Vec::with_capacity(samples.len() * POINT_STRIDE as usize);
    for (p, revealed) in samples {
        let rgba = if *revealed {
            REVEALED_SAMPLE_RGBA
        } else {
            HIDDEN_SAMPLE_RGBA
        };
        push_point(&mut data, [p.x, p.y, 0.003], rgba);
    }
    PointCloud {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: frame_id(scene, SceneFrame::Support),
        pose: Some(pose(&Isometry3::identity())),
        point_stride: POINT_STRIDE,
        fields: rgba_fields(&["x", "y", "z"]),
        data: Bytes::from(data),
    }
}

/// World → support → camera.
pub fn transforms(scene: &str, stamp_ns: u64, mapped: &Mapped) -> FrameTransforms {
    let link = |parent: SceneFrame, child: SceneFrame, parent_from_child: &Isometry3| {
        let p = pose(parent_from_child);
        FrameTransform {
            timestamp: Some(timestamp(stamp_ns)),
            parent_frame_id: frame_id(scene, parent),
            child_frame_id: frame_id(scene, child),
            translation: p.position,
            rotation: p.orientation,
        }
    };
    FrameTransforms {
        transforms: vec![
            link(
                SceneFrame::World,
                SceneFrame::Support,
                &mapped.world_from_support(),
            ),
            link(SceneFrame::Support, SceneFrame::Camera, &mapped.model_from_camera),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rummage_engine::math::Point3;

    #[test]
    fn issue_18_the_voxel_grid_lays_cells_out_x_fastest() {
        let mut w = WorldModel::new(Point3::new(0.0, 0.0, 0.0), Point3::new(0.16, 0.08, 0.08), 0.01).unwrap();
        let [nx, ny, nz] = w.dims();
        assert!(nx > ny, "{:?}", w.dims());
        w.set([2, 1, 1], VoxelState::Occupied);
        w.set([0, 0, 0], VoxelState::Free);
        let g = world("s", 0, &w);
        assert_eq!((g.column_count, g.row_count), (nx, ny));
        assert_eq!(g.data.len(), (nx * ny * nz * 4) as usize);
        let cell = |x: u32, y: u32, z: u32| {
            let i = (z * g.slice_stride + y * g.row_stride + x * g.cell_stride) as usize;
            [g.data[i], g.data[i + 1], g.data[i + 2], g.data[i + 3]]
        };
        assert_eq!(cell(2, 1, 1), OCCUPIED_RGBA);
        assert_eq!(cell(0, 0, 0), [0; 4]);
        assert_eq!(cell(1, 0, 1), UNKNOWN_RGBA);
        assert_eq!(g.frame_id, "s/support");
    }

    #[test]
    fn issue_18_a_cloud_keeps_its_valid_points_and_colours() {
        let c = CameraCloud {
            width: 2,
            height: 1,
            points: vec![Point3::new(0.1, 0.2, 0.9), Point3::new(f32::NAN, 0.0, 0.0)],
            colours: Some(vec![[1, 2, 3], [4, 5, 6]]),
            valid: 1,
        };
        let m = cloud("s", 0, &c);
        assert_eq!(m.data.len(), 16);
        assert_eq!(&m.data[12..16], &[1, 2, 3, 255]);
        assert_eq!(f32::from_le_bytes(m.data[8..12].try_into().unwrap()), 0.9);
        assert_eq!(m.frame_id, "s/camera");
    }
}
