//! A set of target samples, one bit per sample index: what a belief has revealed, what an
//! object hides where it stands. Beliefs are compared, hashed and combined by these, so
//! the operations the planner runs millions of times are whole-word loops.

/// Samples a set's word holds.
const WORD_BITS: usize = 64;

/// A set of sample indices below its capacity (the number of samples of one observation).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SampleSet {
    words: Vec<u64>,
}

impl SampleSet {
    /// The empty set with room for samples `0..capacity`.
    pub fn empty(capacity: usize) -> Self {
        Self {
            words: vec![0; capacity.div_ceil(WORD_BITS)],
        }
    }

    /// Whether sample `s` is in the set (false past the capacity).
    pub fn contains(&self, s: usize) -> bool {
        self.words
            .get(s / WORD_BITS)
            .is_some_and(|w| w & (1 << (s % WORD_BITS)) != 0)
    }

    /// Adds sample `s` (below the capacity).
    pub fn insert(&mut self, s: usize) {
        self.words[s / WORD_BITS] |= 1 << (s % WORD_BITS);
    }

    /// How many samples the set holds.
    pub fn count(&self) -> u64 {
        self.words.iter().map(|w| u64::from(w.count_ones())).sum()
    }

    /// Adds every sample of `other` (of the same capacity).
    pub fn union_with(&mut self, other: &SampleSet) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a |= b;
        }
    }

    /// `self ∪ (visible \ blocked)`, for sets of one capacity: what is revealed once
    /// `visible` comes into view except what `blocked` hides.
    pub fn revealing(&self, visible: &SampleSet, blocked: &SampleSet) -> SampleSet {
        SampleSet {
            words: self
                .words
                .iter()
                .zip(&visible.words)
                .zip(&blocked.words)
                .map(|((r, v), b)| r | (v & !b))
                .collect(),
        }
    }

    /// As [`SampleSet::revealing`] with `blocked ∪ also` in place of `blocked`.
    pub fn revealing_but(&self, visible: &SampleSet, blocked: &SampleSet, also: &SampleSet) -> SampleSet {
        SampleSet {
            words: self
                .words
                .iter()
                .zip(&visible.words)
                .zip(blocked.words.iter().zip(&also.words))
                .map(|((r, v), (b, a))| r | (v & !(b | a)))
                .collect(),
        }
    }

    /// The samples of `self` not in `before`, in increasing order.
    pub fn new_since<'a>(&'a self, before: &'a SampleSet) -> impl Iterator<Item = usize> + 'a {
        self.words
            .iter()
            .zip(&before.words)
            .enumerate()
            .flat_map(|(w, (a, b))| {
                let mut new = a & !b;
                std::iter::from_fn(move || {
                    (new != 0).then(|| {
                        let s = w * WORD_BITS + new.trailing_zeros() as usize;
                        new &= new - 1;
                        s
                    })
                })
            })
    }

    /// Heap bytes the set holds.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(self.words.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_holds_what_was_inserted_and_combines_by_words() {
        let mut a = SampleSet::empty(130);
        for s in [0, 63, 64, 129] {
            a.insert(s);
        }
        assert!(a.contains(63) && a.contains(64) && a.contains(129) && !a.contains(1));
        assert!(!a.contains(10_000), "past the capacity: not in the set");
        assert_eq!(a.count(), 4);
        let mut visible = SampleSet::empty(130);
        let mut blocked = SampleSet::empty(130);
        for s in [5, 70, 100] {
            visible.insert(s);
        }
        blocked.insert(70);
        let mut also = SampleSet::empty(130);
        also.insert(100);
        let revealed = a.revealing(&visible, &blocked);
        assert_eq!(revealed.new_since(&a).collect::<Vec<_>>(), vec![5, 100]);
        let fewer = a.revealing_but(&visible, &blocked, &also);
        assert_eq!(fewer.new_since(&a).collect::<Vec<_>>(), vec![5]);
        let mut union = a.clone();
        union.union_with(&visible);
        assert_eq!(union.count(), 7);
        assert_eq!(union.new_since(&union).count(), 0);
    }
}
