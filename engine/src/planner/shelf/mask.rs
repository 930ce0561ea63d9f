//! Which objects of a scene: a bit per object, for the first [`MAX_OBJECTS`] of them (an
//! object beyond them is never named in a mask: it hides nothing the planner counts and
//! stops no move).

use std::ops::{BitAnd, BitOr, BitOrAssign, Not};

/// The most objects a mask names.
pub const MAX_OBJECTS: usize = 64;

/// A set of objects by index in the scene, below [`MAX_OBJECTS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct ObjectMask(u64);

impl ObjectMask {
    /// No object.
    pub const EMPTY: Self = Self(0);

    /// Object `j` alone (nothing when `j` is not below [`MAX_OBJECTS`]).
    pub fn of(j: usize) -> Self {
        if j < MAX_OBJECTS {
            Self(1 << j)
        } else {
            Self::EMPTY
        }
    }

    /// Whether object `j` is in it.
    pub fn contains(self, j: usize) -> bool {
        j < MAX_OBJECTS && self.0 & (1 << j) != 0
    }

    /// Whether it names no object.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// How many objects it names.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The lowest object in it, if any.
    pub fn first(self) -> Option<usize> {
        (!self.is_empty()).then(|| self.0.trailing_zeros() as usize)
    }
}

impl BitOr for ObjectMask {
    type Output = Self;
    fn bitor(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }
}

impl BitOrAssign for ObjectMask {
    fn bitor_assign(&mut self, other: Self) {
        self.0 |= other.0;
    }
}

impl BitAnd for ObjectMask {
    type Output = Self;
    fn bitand(self, other: Self) -> Self {
        Self(self.0 & other.0)
    }
}

impl Not for ObjectMask {
    type Output = Self;
    fn not(self) -> Self {
        Self(!self.0)
    }
}

impl FromIterator<usize> for ObjectMask {
    /// The objects of `indices` (those below [`MAX_OBJECTS`]).
    fn from_iter<I: IntoIterator<Item = usize>>(indices: I) -> Self {
        indices.into_iter().fold(Self::EMPTY, |m, j| m | Self::of(j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_15_a_mask_names_up_to_max_objects() {
        let m: ObjectMask = [0, 5, 63, 64, 200].into_iter().collect();
        assert!(m.contains(0) && m.contains(5) && m.contains(63));
        assert!(!m.contains(64) && !m.contains(200) && !m.contains(1));
        assert_eq!(m.first(), Some(0));
        assert_eq!((m & !ObjectMask::of(0)).first(), Some(5));
        assert!(ObjectMask::EMPTY.is_empty() && ObjectMask::EMPTY.first().is_none());
        assert!(ObjectMask::of(MAX_OBJECTS).is_empty());
    }
}
