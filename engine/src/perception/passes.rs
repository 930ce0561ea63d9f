//! Passes over a cloud's points in parallel: fixed chunks, each filtered by a plain loop,
//! joined in order, so the result is what one sequential filter gives on any number of
//! threads (and a chunk's loop is as tight as the sequential one). A chunk's list is sized
//! for all of its items at once: growing it copied what it held over and again.

use crate::parallel::{concat, in_pieces, in_pieces_kept, pieces};

/// The points one parallel task of a pass takes (a point's test is a few nanoseconds;
/// handing out a task costs about a microsecond).
pub const PER_TASK: usize = 8192;

/// The items of `items` that `keep` passes, in order.
pub fn filter_items<T: Copy + Send + Sync>(items: &[T], keep: impl Fn(T) -> bool + Sync) -> Vec<T> {
    in_pieces_kept(items.len(), PER_TASK, |r| {
        items[r].iter().copied().filter(|&t| keep(t))
    })
}

/// The items of `items` that `keep` passes, in order, and those it does not, in order.
pub fn partition_items<T: Copy + Send + Sync>(
    items: &[T],
    keep: impl Fn(T) -> bool + Sync,
) -> (Vec<T>, Vec<T>) {
    in_two_lists(items.len(), |r| {
        let (mut kept, mut left) = (Vec::with_capacity(r.len()), Vec::with_capacity(r.len()));
        for &t in &items[r] {
            if keep(t) {
                kept.push(t);
            } else {
                left.push(t);
            }
        }
        (kept, left)
    })
}

/// The items of `items` that `keep` passes, in order, and beside them what `keep` made of
/// each.
pub fn filter_with<T: Copy + Send + Sync, U: Send>(
    items: &[T],
    keep: impl Fn(T) -> Option<U> + Sync,
) -> (Vec<T>, Vec<U>) {
    filter_pairs(items.len(), |k| keep(items[k]).map(|u| (items[k], u)))
}

/// The pairs `keep` makes of the positions below `len`, in order, as two lists.
pub fn filter_pairs<T: Send, U: Send>(
    len: usize,
    keep: impl Fn(usize) -> Option<(T, U)> + Sync,
) -> (Vec<T>, Vec<U>) {
    in_two_lists(len, |r| {
        let mut kept = (Vec::with_capacity(r.len()), Vec::with_capacity(r.len()));
        for k in r {
            if let Some((t, u)) = keep(k) {
                kept.0.push(t);
                kept.1.push(u);
            }
        }
        kept
    })
}

/// The two lists `piece` makes of each run of [`PER_TASK`] positions below `len`, each
/// joined in order.
fn in_two_lists<T: Send, U: Send>(
    len: usize,
    piece: impl Fn(std::ops::Range<usize>) -> (Vec<T>, Vec<U>) + Sync,
) -> (Vec<T>, Vec<U>) {
    let (first, second): (Vec<Vec<T>>, Vec<Vec<U>>) = pieces(len, PER_TASK, piece).into_iter().unzip();
    (concat(first), concat(second))
}

/// The positions (below `u32::MAX`, as a cloud's are) of the items of `items` that `keep`
/// passes, in order.
pub fn positions_of<T: Sync>(items: &[T], keep: impl Fn(&T) -> bool + Sync) -> Vec<u32> {
    in_pieces(items.len(), PER_TASK, |r| {
        let mut kept = Vec::with_capacity(r.len());
        let first = r.start;
        for (k, item) in items[r].iter().enumerate() {
            if keep(item) {
                kept.push((first + k) as u32);
            }
        }
        kept
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pass_keeps_what_a_sequential_filter_keeps_in_its_order() {
        let n = 3 * PER_TASK as u32 + 17;
        let keep = |i: u32| i % 7 == 3 || i.is_multiple_of(1000);
        let want: Vec<u32> = (0..n).filter(|&i| keep(i)).collect();
        let all: Vec<u32> = (0..n).collect();
        assert_eq!(positions_of(&all, |&i| keep(i)), want);
        let items: Vec<u32> = (0..n).rev().collect();
        let want: Vec<u32> = items.iter().copied().filter(|&i| keep(i)).collect();
        assert_eq!(filter_items(&items, keep), want);
        assert_eq!(positions_of(&all[..5], |&i| keep(i)), vec![0, 3]);
        // Positions, not items: `items` holds n - 1 - k at position k.
        let at: Vec<u32> = (0..n).filter(|&k| keep(n - 1 - k)).collect();
        assert_eq!(positions_of(&items, |&i| keep(i)), at);
        assert!(filter_items::<u32>(&[], keep).is_empty());
        let (kept, left) = partition_items(&items, keep);
        assert_eq!(kept, want);
        let others: Vec<u32> = items.iter().copied().filter(|&i| !keep(i)).collect();
        assert_eq!(left, others);
        let (kept, made) = filter_with(&items, |i| keep(i).then_some(2 * i));
        assert_eq!(kept, want);
        assert_eq!(made, want.iter().map(|i| 2 * i).collect::<Vec<_>>());
    }
}
