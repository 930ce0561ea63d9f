//! The one shape of the engine's parallel loops: a range cut into fixed pieces, each piece
//! worked by a plain loop, the pieces' results joined in order. The result is what one
//! sequential loop gives, on any number of threads.

use std::ops::Range;

use rayon::prelude::*;

/// What `piece` makes of each run of `piece_len` indices below `len`, joined in order (one
/// call, on this thread, when there is only one piece).
pub fn in_pieces<T: Send>(
    len: usize,
    piece_len: usize,
    piece: impl Fn(Range<usize>) -> Vec<T> + Sync,
) -> Vec<T> {
    let piece_len = piece_len.max(1);
    if len <= piece_len {
        return piece(0..len);
    }
    let parts: Vec<Vec<T>> = (0..len.div_ceil(piece_len))
        .into_par_iter()
        .map(|k| piece(k * piece_len..((k + 1) * piece_len).min(len)))
        .collect();
    parts.into_iter().flatten().collect()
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
}
