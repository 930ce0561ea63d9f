//! The voxel store: a root grid of brick slots over the workspace, each slot either a
//! uniform state (a collapsed region: no storage) or a dense 8 x 8 x 8 brick at 2 bits a
//! voxel (128 bytes). A lookup is two array steps; memory for a dense region is 2 bits a
//! voxel plus a 4-byte slot per 512 voxels (3%). (The OpenVDB / Bonxai idea with one
//! inner level: a shelf-sized workspace needs no deeper tree.)

use super::state::{StateCounts, VoxelState};

/// Voxels along a brick's edge.
pub const BRICK: u32 = 8;
/// Voxels in a brick.
pub const BRICK_VOXELS: u32 = BRICK * BRICK * BRICK;
const WORDS: usize = (BRICK_VOXELS as usize * 2) / 64;

/// A dense brick: 512 voxels, 2 bits each, x fastest.
pub type Brick = [u64; WORDS];

/// Slot values below this are uniform states; at or above, `value - UNIFORM_LIMIT` indexes
/// a brick.
const UNIFORM_LIMIT: u32 = 3;

/// The voxel store.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BrickGrid {
    /// Bricks along x, y, z.
    pub(super) brick_dims: [u32; 3],
    /// One slot per brick position.
    pub(super) slots: Vec<u32>,
    /// Dense bricks.
    pub(super) bricks: Vec<Brick>,
    /// Brick storage released by collapses, for reuse.
    pub(super) spare: Vec<u32>,
    /// Voxels per state.
    pub(super) counts: StateCounts,
}

/// A 64-bit word with every 2-bit voxel in `state`.
fn uniform_word(state: VoxelState) -> u64 {
    match state {
        VoxelState::Unknown => 0,
        VoxelState::Free => 0x5555_5555_5555_5555,
        VoxelState::Occupied => 0xAAAA_AAAA_AAAA_AAAA,
    }
}

/// Voxels per state in a brick.
pub fn brick_counts(brick: &Brick) -> [u64; 3] {
    let (mut free, mut occupied) = (0u64, 0u64);
    for &w in brick {
        let low = w & 0x5555_5555_5555_5555;
        let high = (w >> 1) & 0x5555_5555_5555_5555;
        free += u64::from((low & !high).count_ones());
        occupied += u64::from((high & !low).count_ones() + (high & low).count_ones());
    }
    [u64::from(BRICK_VOXELS) - free - occupied, free, occupied]
}

/// Sets voxel `local` (0..8 each) of `brick` (words of a brick not in a grid); returns its
/// previous state.
#[inline]
pub(super) fn set_in(brick: &mut Brick, local: [u32; 3], state: VoxelState) -> VoxelState {
    let bit = BrickGrid::bit(local);
    let word = &mut brick[bit / 64];
    let before = VoxelState::from_code(*word >> (bit % 64));
    *word = (*word & !(3u64 << (bit % 64))) | (state.code() << (bit % 64));
    before
}

/// The state of voxel `local` (0..8 each) of a dense brick.
pub(super) fn local_state(brick: &Brick, local: [u32; 3]) -> VoxelState {
    let bit = BrickGrid::bit(local);
    VoxelState::from_code(brick[bit / 64] >> (bit % 64))
}

impl BrickGrid {
    /// `brick_dims` bricks, all unknown.
    pub fn new(brick_dims: [u32; 3]) -> Self {
        let n = brick_dims.iter().map(|&d| d as usize).product::<usize>();
        Self {
            brick_dims,
            slots: vec![VoxelState::Unknown as u32; n],
            bricks: Vec::new(),
            spare: Vec::new(),
            counts: StateCounts([n as u64 * u64::from(BRICK_VOXELS), 0, 0]),
        }
    }

    /// Slot index of the brick at brick coordinates `b`.
    #[inline]
    pub fn slot_index(&self, b: [u32; 3]) -> usize {
        (b[2] as usize * self.brick_dims[1] as usize + b[1] as usize) * self.brick_dims[0] as usize
            + b[0] as usize
    }

    /// Bit offset of voxel `local` (0..8 each) within a brick.
    #[inline]
    fn bit(local: [u32; 3]) -> usize {
        (((local[2] * BRICK + local[1]) * BRICK + local[0]) * 2) as usize
    }

    /// The state of voxel `v` (voxel coordinates, inside the grid).
    // Inlined across codegen units: the planner's per-voxel loops call it.
    #[inline]
    pub fn get(&self, v: [u32; 3]) -> VoxelState {
        let slot = self.slots[self.slot_index([v[0] / BRICK, v[1] / BRICK, v[2] / BRICK])];
        if slot < UNIFORM_LIMIT {
            return VoxelState::from_code(u64::from(slot));
        }
        let brick = &self.bricks[(slot - UNIFORM_LIMIT) as usize];
        let bit = Self::bit([v[0] % BRICK, v[1] % BRICK, v[2] % BRICK]);
        VoxelState::from_code(brick[bit / 64] >> (bit % 64))
    }

    /// The uniform state of a slot, if it is collapsed.
    pub fn uniform(&self, slot: usize) -> Option<VoxelState> {
        let s = self.slots[slot];
        (s < UNIFORM_LIMIT).then(|| VoxelState::from_code(u64::from(s)))
    }

    /// The dense brick of a slot, if it has one.
    pub fn brick(&self, slot: usize) -> Option<&Brick> {
        let s = self.slots[slot];
        (s >= UNIFORM_LIMIT).then(|| &self.bricks[(s - UNIFORM_LIMIT) as usize])
    }

    /// Sets voxel `local` (0..8 each) of dense brick `index`; returns its previous state.
    pub fn set_local(&mut self, index: usize, local: [u32; 3], state: VoxelState) -> VoxelState {
        let before = set_in(&mut self.bricks[index], local, state);
        if before != state {
            self.counts.0[before as usize] -= 1;
            self.counts.0[state as usize] += 1;
        }
        before
    }

    /// The voxels of brick `slot`, as words (a uniform one's filled in).
    pub fn words(&self, slot: usize) -> Brick {
        match self.brick(slot) {
            Some(brick) => *brick,
            None => [uniform_word(VoxelState::from_code(u64::from(self.slots[slot]))); WORDS],
        }
    }

    /// Makes brick `slot` dense and sets its voxels to `brick`'s, whose voxels per state
    /// differ from the slot's by `moved` (what [`set_in`] changed, counted as
    /// [`BrickGrid::set_local`] counts).
    pub fn replace(&mut self, slot: usize, brick: &Brick, moved: [i64; 3]) {
        let index = self.densify(slot);
        self.bricks[index] = *brick;
        for (count, d) in self.counts.0.iter_mut().zip(moved) {
            *count = count.saturating_add_signed(d);
        }
    }

    /// Makes slot `slot` dense and returns its brick index.
    fn densify(&mut self, slot: usize) -> usize {
        let s = self.slots[slot];
        if s >= UNIFORM_LIMIT {
            return (s - UNIFORM_LIMIT) as usize;
        }
        let fill = [uniform_word(VoxelState::from_code(u64::from(s))); WORDS];
        let index = match self.spare.pop() {
            Some(i) => {
                self.bricks[i as usize] = fill;
                i as usize
            }
            None => {
                self.bricks.push(fill);
                self.bricks.len() - 1
            }
        };
        self.slots[slot] = index as u32 + UNIFORM_LIMIT;
        index
    }

    /// Sets voxel `v` to `state`; returns its previous state.
    pub fn set(&mut self, v: [u32; 3], state: VoxelState) -> VoxelState {
        let slot = self.slot_index([v[0] / BRICK, v[1] / BRICK, v[2] / BRICK]);
        if self.slots[slot] == state as u32 {
            return state;
        }
        let index = self.densify(slot);
        self.set_local(index, [v[0] % BRICK, v[1] % BRICK, v[2] % BRICK], state)
    }

    /// Sets the whole brick at `slot` to `state` (collapsed); returns the voxels that were
    /// in each state before.
    pub fn fill(&mut self, slot: usize, state: VoxelState) -> [u64; 3] {
        let s = self.slots[slot];
        let before = if s < UNIFORM_LIMIT {
            let mut c = [0u64; 3];
            c[s as usize] = u64::from(BRICK_VOXELS);
            c
        } else {
            let index = s - UNIFORM_LIMIT;
            let c = brick_counts(&self.bricks[index as usize]);
            self.spare.push(index);
            c
        };
        for (k, n) in before.iter().enumerate() {
            self.counts.0[k] -= n;
        }
        self.counts.0[state as usize] += u64::from(BRICK_VOXELS);
        self.slots[slot] = state as u32;
        before
    }

    /// Collapses the brick at `slot` if all its voxels share one state.
    pub fn collapse(&mut self, slot: usize) {
        let s = self.slots[slot];
        if s < UNIFORM_LIMIT {
            return;
        }
        let index = (s - UNIFORM_LIMIT) as usize;
        let first = self.bricks[index][0];
        for state in VoxelState::ALL {
            if first == uniform_word(state) && self.bricks[index].iter().all(|&w| w == first) {
                self.slots[slot] = state as u32;
                self.spare.push(index as u32);
                return;
            }
        }
    }

    /// Bytes held: slots and live bricks.
    pub fn memory_bytes(&self) -> usize {
        self.slots.len() * std::mem::size_of::<u32>()
            + (self.bricks.len() - self.spare.len()) * std::mem::size_of::<Brick>()
    }

    /// Voxels per state.
    pub fn counts(&self) -> StateCounts {
        self.counts
    }
}
