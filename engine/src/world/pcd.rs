//! The known voxels as a binary PCD cloud: centres x y z (float32) and a `state` field
//! (uint8: 1 free, 2 occupied), for viewers and PCL tools.

use super::model::WorldModel;
use super::state::VoxelState;

/// PCD bytes of every free and occupied voxel centre.
pub fn write_voxel_pcd(model: &WorldModel) -> Vec<u8> {
    let dims = model.dims();
    let mut data = Vec::new();
    let mut n = 0usize;
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let state = model.state([x, y, z]);
                if state == VoxelState::Unknown {
                    continue;
                }
                let c = model.center([x, y, z]);
                for v in [c.x, c.y, c.z] {
                    data.extend(v.to_le_bytes());
                }
                data.push(state as u8);
                n += 1;
            }
        }
    }
    let mut out = format!(
        "# .PCD v0.7 - voxel centres written by rummage (state: 1 free, 2 occupied)\nVERSION 0.7\n\
         FIELDS x y z state\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH {n}\nHEIGHT 1\n\
         VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n"
    )
    .into_bytes();
    out.extend(data);
    out
}
