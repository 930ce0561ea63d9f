//! Step 3: a voxel grid over the object points: one centroid per occupied voxel, and each
//! point's voxel, so clusters can be fitted on a few hundred points instead of thousands.

use rustc_hash::FxHashMap;

use crate::math::{Point3, floor_i32};

/// Occupied voxels of a point set.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelGrid {
    /// Voxel edge, metres.
    pub edge: f32,
    /// Centroid of each voxel's points.
    pub centroids: Vec<Point3>,
    /// Highest z of each voxel's points.
    pub top: Vec<f32>,
    /// Lowest z of each voxel's points.
    pub bottom: Vec<f32>,
    /// Points in each voxel.
    pub counts: Vec<u32>,
    /// The voxel integer coordinates, for neighbour lookups.
    pub keys: Vec<[i32; 3]>,
    /// The voxel of each input point.
    pub voxel_of: Vec<u32>,
}

/// The key of the voxel holding `p`.
pub fn voxel_key(p: &Point3, edge: f32) -> [i32; 3] {
    [
        floor_i32(p.x / edge),
        floor_i32(p.y / edge),
        floor_i32(p.z / edge),
    ]
}

/// `key` packed into 64 bits (21 bits an axis: ±10 km at 1 cm), for hashing.
pub fn packed(key: [i32; 3]) -> u64 {
    let axis = |v: i32| (v as u64) & 0x1F_FFFF;
    axis(key[0]) << 42 | axis(key[1]) << 21 | axis(key[2])
}

/// Bins `points` into voxels of `edge` metres.
pub fn voxel_grid(points: &[Point3], edge: f32) -> VoxelGrid {
    let mut index: FxHashMap<u64, u32> = FxHashMap::default();
    index.reserve(points.len() / 8);
    let mut grid = VoxelGrid {
        edge,
        centroids: Vec::new(),
        top: Vec::new(),
        bottom: Vec::new(),
        counts: Vec::new(),
        keys: Vec::new(),
        voxel_of: Vec::with_capacity(points.len()),
    };
    let mut sums: Vec<nalgebra::Vector3<f32>> = Vec::new();
    // Points of an organized cloud come in pixel order: neighbours mostly share a voxel.
    let mut last: Option<([i32; 3], u32)> = None;
    for p in points {
        let key = voxel_key(p, edge);
        let v = match last {
            Some((k, v)) if k == key => v,
            _ => *index.entry(packed(key)).or_insert_with(|| {
                grid.keys.push(key);
                grid.counts.push(0);
                grid.top.push(f32::NEG_INFINITY);
                grid.bottom.push(f32::INFINITY);
                sums.push(nalgebra::Vector3::zeros());
                (grid.keys.len() - 1) as u32
            }),
        };
        last = Some((key, v));
        let i = v as usize;
        grid.counts[i] += 1;
        sums[i] += p.coords;
        grid.top[i] = grid.top[i].max(p.z);
        grid.bottom[i] = grid.bottom[i].min(p.z);
        grid.voxel_of.push(v);
    }
    grid.centroids = sums
        .iter()
        .zip(&grid.counts)
        .map(|(s, &n)| Point3::from(s / n as f32))
        .collect();
    grid
}
