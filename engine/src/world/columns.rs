//! Which columns of voxels hold a free or an occupied voxel within a band of layers: the
//! planner asks it of the layers a target would fill, every iteration, over the whole
//! support. A pass over the bricks settles a collapsed brick's 64 columns at once, where
//! asking voxel by voxel costs a brick lookup each.

use super::bricks::{BRICK, local_state};
use super::model::WorldModel;
use super::state::VoxelState;

/// Per column of voxels (x fastest, then y), whether any voxel of a band of layers is known
/// free, and whether any is known occupied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnStates {
    /// Some voxel of the band is free.
    pub free: Vec<bool>,
    /// Some voxel of the band is occupied.
    pub occupied: Vec<bool>,
}

impl WorldModel {
    /// The states of the columns' layers `z0..z1` (clipped to the model).
    pub fn column_states(&self, z0: u32, z1: u32) -> ColumnStates {
        let [nx, ny, nz] = self.dims();
        let (nx, ny) = (nx as usize, ny as usize);
        let mut states = ColumnStates {
            free: vec![false; nx * ny],
            occupied: vec![false; nx * ny],
        };
        let z1 = z1.min(nz);
        if z0 >= z1 {
            return states;
        }
        let [bnx, bny, _] = self.grid.brick_dims;
        for bz in z0 / BRICK..=(z1 - 1) / BRICK {
            // The band's layers within this row of bricks.
            let (lz0, lz1) = (
                z0.max(bz * BRICK) - bz * BRICK,
                z1.min((bz + 1) * BRICK) - bz * BRICK,
            );
            for by in 0..bny {
                for bx in 0..bnx {
                    let slot = self.grid.slot_index([bx, by, bz]);
                    let (x0, y0) = ((bx * BRICK) as usize, (by * BRICK) as usize);
                    let (x1, y1) = ((x0 + BRICK as usize).min(nx), (y0 + BRICK as usize).min(ny));
                    if let Some(state) = self.grid.uniform(slot) {
                        let flags = match state {
                            VoxelState::Unknown => continue,
                            VoxelState::Free => &mut states.free,
                            VoxelState::Occupied => &mut states.occupied,
                        };
                        for y in y0..y1 {
                            flags[y * nx + x0..y * nx + x1].fill(true);
                        }
                    } else if let Some(brick) = self.grid.brick(slot) {
                        for lz in lz0..lz1 {
                            for y in y0..y1 {
                                for x in x0..x1 {
                                    let local = [(x - x0) as u32, (y - y0) as u32, lz];
                                    match local_state(brick, local) {
                                        VoxelState::Unknown => {}
                                        VoxelState::Free => states.free[y * nx + x] = true,
                                        VoxelState::Occupied => states.occupied[y * nx + x] = true,
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        states
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point3;

    #[test]
    fn issue_19_column_states_are_what_asking_voxel_by_voxel_gives() {
        // 21 x 13 x 19 voxels: bricks cut at every edge.
        let mut world = WorldModel::new(Point3::origin(), Point3::new(0.21, 0.13, 0.19), 0.01).unwrap();
        let [nx, ny, nz] = world.dims();
        let mut seed = 7u64;
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    seed = seed
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    // Whole bricks of one state in part of the model (collapsed), noise elsewhere.
                    let state = if x < 8 && y < 8 {
                        if z < 8 {
                            VoxelState::Free
                        } else {
                            VoxelState::Occupied
                        }
                    } else {
                        VoxelState::ALL[(seed >> 60) as usize % 3]
                    };
                    world.set([x, y, z], state);
                }
            }
        }
        world.grid.collapse(world.grid.slot_index([0, 0, 0]));
        world.grid.collapse(world.grid.slot_index([0, 0, 1]));
        assert_eq!(
            world.grid.uniform(world.grid.slot_index([0, 0, 0])),
            Some(VoxelState::Free)
        );
        for (z0, z1) in [(0, 19), (2, 5), (6, 11), (8, 9), (17, 40), (5, 5), (30, 40)] {
            let states = world.column_states(z0, z1);
            for y in 0..ny {
                for x in 0..nx {
                    let band = z0..z1.min(nz);
                    let any = |s| band.clone().any(|z| world.state([x, y, z]) == s);
                    let i = (y * nx + x) as usize;
                    assert_eq!(
                        states.free[i],
                        any(VoxelState::Free),
                        "free at {x}, {y}, {z0}..{z1}"
                    );
                    assert_eq!(
                        states.occupied[i],
                        any(VoxelState::Occupied),
                        "occupied at {x}, {y}, {z0}..{z1}"
                    );
                }
            }
        }
    }
}
