//! The one shape of the engine's parallel loops: a range cut into fixed pieces, each piece
//! worked by a plain loop, the pieces' results joined in order. The result is what one
//! sequential loop gives, on any number of threads.

use std::ops::Range;

use rayon::prelude::*;

/// What `piece` makes of each run of `piece_len` indices below `len`, in order: one call,
/// on this thread, when there is only one piece; the pieces in parallel otherwise.
fn pieces<T: Send>(len: usize, piece_len: usize, piece: impl Fn(Range<usize>) -> T + Sync) -> Vec<T> {
    let piece_len = piece_len.max(1);
    if len <= piece_len {
        return vec![piece(0..len)];
    }
    (0..len.div_ceil(piece_len))
        .into_par_iter()
        .map(|k| piece(k * piece_len..((k + 1) * piece_len).min(len)))
        .collect()
}

/// What `piece` makes of each run of `piece_len` indices below `len`, joined in order (one
/// call, on this thread, when there is only one piece).
pub fn in_pieces<T: Send>(
    len: usize,
    piece_len: usize,
    piece: impl Fn(Range<usize>) -> Vec<T> + Sync,
) -> Vec<T> {
    let mut parts = pieces(len, piece_len, piece);
    if parts.len() == 1 {
        return parts.pop().unwrap_or_default();
    }
    // Sized once: growing the list piece by piece copied it over and again.
    let mut joined = Vec::with_capacity(parts.iter().map(Vec::len).sum());
    for part in parts {
        joined.extend(part);
    }
    joined
}

/// What `piece` makes of each run of `piece_len` indices below `len`, each piece's result
/// joined onto the ones before it, in order, by `join` ([`in_pieces`] for results other than
/// one list: several lists, or two of different items).
pub fn in_pieces_joined<T: Send>(
    len: usize,
    piece_len: usize,
    piece: impl Fn(Range<usize>) -> T + Sync,
    mut join: impl FnMut(&mut T, T),
) -> T {
    let mut parts = pieces(len, piece_len, &piece).into_iter();
    let mut joined = parts.next().unwrap_or_else(|| piece(0..0));
    for part in parts {
        join(&mut joined, part);
    }
    joined
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_join_in_order_into_what_one_loop_gives() {
        let keep = |i: &usize| i % 7 == 3;
        let want: Vec<usize> = (0..1000).filter(keep).collect();
        for piece_len in [1, 10, 999, 1000, 5000] {
            assert_eq!(
                in_pieces(1000, piece_len, |r| r.filter(keep).collect()),
                want,
                "{piece_len}"
            );
        }
        assert!(in_pieces(0, 8, |r| r.collect::<Vec<_>>()).is_empty());
    }

    #[test]
    fn pieces_joined_in_order_give_what_one_loop_gives_for_two_lists() {
        let split = |r: Range<usize>| -> (Vec<usize>, Vec<usize>) { r.partition(|i| i % 3 == 0) };
        let want = split(0..1000);
        for piece_len in [1, 10, 999, 1000, 5000] {
            let joined = in_pieces_joined(1000, piece_len, split, |a, b| {
                a.0.extend(b.0);
                a.1.extend(b.1);
            });
            assert_eq!(joined, want, "{piece_len}");
        }
        assert_eq!(in_pieces_joined(0, 8, split, |_, _| ()), (Vec::new(), Vec::new()));
    }
}
