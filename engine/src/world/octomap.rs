//! OctoMap's binary `.bt` format (loadable by OctoMap, RViz and MoveIt): a 16-level octree
//! over keys `floor(x / resolution) + 32768`, each node written as two bytes holding two
//! bits per child i at bits 2i and 2i + 1 (neither: no child, unknown; 2i: free leaf;
//! 2i + 1: occupied leaf; both: inner node), depth first. Uniform groups of eight are pruned into one leaf, as OctoMap's `prune` does. A
//! reader for the same format checks the export and counts what a file holds.

use rustc_hash::FxHashMap;

use super::model::WorldModel;
use super::state::VoxelState;

const DEPTH: u32 = 16;
const KEY_OFFSET: i64 = 32768;

/// One node as summarised for writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Node {
    Free,
    Occupied,
    Inner,
}

fn pack(k: [u32; 3]) -> u64 {
    u64::from(k[0]) << 42 | u64::from(k[1]) << 21 | u64::from(k[2])
}

fn child_key(parent: [u32; 3], pos: usize) -> [u32; 3] {
    [
        parent[0] << 1 | (pos & 1) as u32,
        parent[1] << 1 | ((pos >> 1) & 1) as u32,
        parent[2] << 1 | ((pos >> 2) & 1) as u32,
    ]
}

/// Why a model cannot be written as OctoMap.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OctomapError {
    /// OctoMap keys are 16 bits: the model reaches past ±32768 voxels from the origin.
    #[error("the model reaches beyond OctoMap's 16-bit keys")]
    OutOfKeys,
    /// A `.bt` file that does not parse.
    #[error("not an OctoMap binary file: {0}")]
    Malformed(String),
}

/// The model as an OctoMap binary tree (`.bt` bytes).
pub fn write_octomap(model: &WorldModel) -> Result<Vec<u8>, OctomapError> {
    let res = model.resolution();
    let base: Vec<i64> = (0..3)
        .map(|k| (model.origin()[k] / res).round() as i64 + KEY_OFFSET)
        .collect();
    let dims = model.dims();
    if (0..3).any(|k| base[k] < 0 || base[k] + i64::from(dims[k]) > 65536) {
        return Err(OctomapError::OutOfKeys);
    }
    // levels[d]: nodes at depth d (root 0, voxels 16) by packed key prefix.
    let mut levels: Vec<FxHashMap<u64, Node>> = vec![FxHashMap::default(); DEPTH as usize + 1];
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let node = match model.state([x, y, z]) {
                    VoxelState::Unknown => continue,
                    VoxelState::Free => Node::Free,
                    VoxelState::Occupied => Node::Occupied,
                };
                let key = [x as i64 + base[0], y as i64 + base[1], z as i64 + base[2]].map(|v| v as u32);
                levels[DEPTH as usize].insert(pack(key), node);
            }
        }
    }
    for d in (1..=DEPTH as usize).rev() {
        let mut parents: FxHashMap<u64, (u8, Option<Node>)> = FxHashMap::default();
        for (&key, &node) in &levels[d] {
            let k = [
                (key >> 42) as u32,
                ((key >> 21) & 0x1F_FFFF) as u32,
                (key & 0x1F_FFFF) as u32,
            ];
            let parent = pack([k[0] >> 1, k[1] >> 1, k[2] >> 1]);
            let entry = parents.entry(parent).or_insert((0, Some(node)));
            entry.0 += 1;
            if entry.1 != Some(node) || node == Node::Inner {
                entry.1 = None;
            }
        }
        let mut above = FxHashMap::default();
        for (parent, (children, same)) in parents {
            match same {
                Some(state) if children == 8 => {
                    above.insert(parent, state);
                }
                _ => {
                    above.insert(parent, Node::Inner);
                }
            }
        }
        // Children of pruned parents are not written.
        let pruned: Vec<u64> = above
            .iter()
            .filter(|(_, n)| **n != Node::Inner)
            .map(|(k, _)| *k)
            .collect();
        for parent in pruned {
            let p = [
                (parent >> 42) as u32,
                ((parent >> 21) & 0x1F_FFFF) as u32,
                (parent & 0x1F_FFFF) as u32,
            ];
            for pos in 0..8 {
                levels[d].remove(&pack(child_key(p, pos)));
            }
        }
        levels[d - 1] = above;
    }
    let size: usize = levels.iter().map(FxHashMap::len).sum::<usize>().max(1);
    let mut out = Vec::new();
    out.extend_from_slice(b"# Octomap OcTree binary file\n# written by rummage\n");
    out.extend_from_slice(b"id OcTree\n");
    out.extend_from_slice(format!("size {size}\n").as_bytes());
    out.extend_from_slice(format!("res {res}\n").as_bytes());
    out.extend_from_slice(b"data\n");
    write_node(&levels, 0, [0, 0, 0], &mut out);
    Ok(out)
}

fn write_node(levels: &[FxHashMap<u64, Node>], depth: usize, key: [u32; 3], out: &mut Vec<u8>) {
    let mut bits = [0u8; 2];
    let mut inner = Vec::new();
    for pos in 0..8 {
        let child = child_key(key, pos);
        let code = match levels[depth + 1].get(&pack(child)) {
            None => 0b00,
            Some(Node::Occupied) => 0b10,
            Some(Node::Free) => 0b01,
            Some(Node::Inner) => {
                inner.push(child);
                0b11
            }
        };
        // Child i's two bits sit at 2i (free, or both for inner) and 2i + 1 (occupied).
        bits[pos / 4] |= code << ((pos % 4) * 2);
    }
    out.extend_from_slice(&bits);
    for child in inner {
        write_node(levels, depth + 1, child, out);
    }
}

/// What a `.bt` file holds, counted in finest-level voxels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OctomapCounts {
    /// Nodes in the tree.
    pub nodes: u64,
    /// Voxels of free leaves.
    pub free: u64,
    /// Voxels of occupied leaves.
    pub occupied: u64,
}

/// Reads a `.bt` file (OctoMap's binary format) and counts its free and occupied voxels.
pub fn read_octomap_counts(bytes: &[u8]) -> Result<OctomapCounts, OctomapError> {
    let bad = |m: &str| OctomapError::Malformed(m.to_string());
    if !bytes.starts_with(b"# Octomap OcTree binary file") {
        return Err(bad("missing the first line"));
    }
    let mut at = 0;
    let mut declared = None;
    loop {
        let end = bytes[at..]
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| bad("no data line"))?;
        let line = String::from_utf8_lossy(&bytes[at..at + end]).trim().to_string();
        at += end + 1;
        if line == "data" {
            break;
        }
        if let Some(n) = line.strip_prefix("size ") {
            declared = n.trim().parse::<u64>().ok();
        }
        if let Some(id) = line.strip_prefix("id ")
            && id.trim() != "OcTree"
        {
            return Err(bad("not an OcTree"));
        }
    }
    let mut counts = OctomapCounts::default();
    read_node(bytes, &mut at, 0, &mut counts)?;
    if declared.is_some_and(|n| n != counts.nodes) {
        return Err(bad("size line disagrees with the tree"));
    }
    Ok(counts)
}

fn read_node(
    bytes: &[u8],
    at: &mut usize,
    depth: u32,
    counts: &mut OctomapCounts,
) -> Result<(), OctomapError> {
    let two = bytes
        .get(*at..*at + 2)
        .ok_or_else(|| OctomapError::Malformed("truncated tree".into()))?;
    *at += 2;
    counts.nodes += 1;
    let mut inner = 0;
    for pos in 0..8 {
        let code = (two[pos / 4] >> ((pos % 4) * 2)) & 3;
        let voxels = 1u64 << (3 * (DEPTH - depth - 1));
        match code {
            0b01 => {
                counts.free += voxels;
                counts.nodes += 1;
            }
            0b10 => {
                counts.occupied += voxels;
                counts.nodes += 1;
            }
            0b11 => inner += 1,
            _ => {}
        }
    }
    if depth + 1 >= DEPTH && inner > 0 {
        return Err(OctomapError::Malformed("inner node at the finest level".into()));
    }
    for _ in 0..inner {
        read_node(bytes, at, depth + 1, counts)?;
    }
    Ok(())
}
