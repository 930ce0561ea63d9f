//! The one shape of the engine's parallel loops: a range cut into fixed pieces, each piece
//! worked by a plain loop, the pieces' results joined in order. The result is what one
//! sequential loop gives, on any number of threads.

use std::ops::Range;

use rayon::prelude::*;

/// What `piece` makes of each run of `piece_len` indices below `len`, in order: one call,
/// on this thread, when there is only one piece or one thread to run them (joining pieces
/// costs more than nothing, and the result is the same); the pieces in parallel otherwise.
pub fn pieces<T: Send>(len: usize, piece_len: usize, piece: impl Fn(Range<usize>) -> T + Sync) -> Vec<T> {
    let piece_len = piece_len.max(1);
    if len <= piece_len || rayon::current_num_threads() == 1 {
        return vec![piece(0..len)];
    }
    (0..len.div_ceil(piece_len))
        .into_par_iter()
        .map(|k| piece(k * piece_len..((k + 1) * piece_len).min(len)))
        .collect()
}

/// [`pieces`] over the runs of `piece_len` items of `items`, each run handed to `piece`
/// (with where it starts) to write in place: what it makes of each, in order.
pub fn pieces_mut<T: Send, R: Send>(
    items: &mut [T],
    piece_len: usize,
    piece: impl Fn(usize, &mut [T]) -> R + Sync,
) -> Vec<R> {
    let piece_len = piece_len.max(1);
    if items.len() <= piece_len || rayon::current_num_threads() == 1 {
        return vec![piece(0, items)];
    }
    items
        .par_chunks_mut(piece_len)
        .enumerate()
        .map(|(k, run)| piece(k * piece_len, run))
        .collect()
}

/// What `piece` makes of each run of `piece_len` indices below `len`, joined in order (one
/// call, on this thread, when there is only one piece).
pub fn in_pieces<T: Send>(
    len: usize,
    piece_len: usize,
    piece: impl Fn(Range<usize>) -> Vec<T> + Sync,
) -> Vec<T> {
    concat(pieces(len, piece_len, piece))
}

/// What the iterator `piece` makes of each run of `piece_len` indices below `len` yields,
/// joined in order ([`in_pieces`]), each piece's list sized for the whole run at once (a
/// filter's list grown as it goes copied what it held over and again).
pub fn in_pieces_kept<T: Send, I: Iterator<Item = T>>(
    len: usize,
    piece_len: usize,
    piece: impl Fn(Range<usize>) -> I + Sync,
) -> Vec<T> {
    in_pieces(len, piece_len, |r| {
        let mut kept = Vec::with_capacity(r.len());
        kept.extend(piece(r));
        kept
    })
}

/// The lists one after the other, in order: the first list, grown once to hold them all
/// (growing it list by list copied it over and again).
pub fn concat<T>(parts: Vec<Vec<T>>) -> Vec<T> {
    let total: usize = parts.iter().map(Vec::len).sum();
    let mut parts = parts.into_iter();
    let mut joined = parts.next().unwrap_or_default();
    joined.reserve_exact(total - joined.len());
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

    /// Runs `f` on pools of one and of three threads (one thread works a single piece).
    fn on_one_and_three_threads(f: impl Fn(usize) + Send + Sync) {
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            pool.install(|| f(threads));
        }
    }

    #[test]
    fn pieces_join_in_order_into_what_one_loop_gives() {
        let keep = |i: &usize| i % 7 == 3;
        let want: Vec<usize> = (0..1000).filter(keep).collect();
        on_one_and_three_threads(|threads| {
            for piece_len in [1, 10, 999, 1000, 5000] {
                let calls = std::sync::atomic::AtomicUsize::new(0);
                let got = in_pieces(1000, piece_len, |r| {
                    calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    r.filter(keep).collect()
                });
                assert_eq!(got, want, "{piece_len}");
                let pieces = if threads == 1 {
                    1
                } else {
                    1000usize.div_ceil(piece_len)
                };
                assert_eq!(calls.into_inner(), pieces, "{threads} threads, {piece_len}");
            }
            assert!(in_pieces(0, 8, |r| r.collect::<Vec<_>>()).is_empty());
        });
    }

    #[test]
    fn pieces_joined_in_order_give_what_one_loop_gives_for_two_lists() {
        let split = |r: Range<usize>| -> (Vec<usize>, Vec<usize>) { r.partition(|i| i % 3 == 0) };
        let want = split(0..1000);
        on_one_and_three_threads(|_| {
            for piece_len in [1, 10, 999, 1000, 5000] {
                let joined = in_pieces_joined(1000, piece_len, split, |a, b| {
                    a.0.extend(b.0);
                    a.1.extend(b.1);
                });
                assert_eq!(joined, want, "{piece_len}");
            }
            assert_eq!(in_pieces_joined(0, 8, split, |_, _| ()), (Vec::new(), Vec::new()));
        });
    }

    #[test]
    fn runs_written_in_place_are_those_of_one_loop() {
        on_one_and_three_threads(|threads| {
            for piece_len in [1, 10, 999, 1000, 5000] {
                let mut items = vec![0usize; 1000];
                let starts = pieces_mut(&mut items, piece_len, |start, run| {
                    for (k, item) in run.iter_mut().enumerate() {
                        *item = start + k;
                    }
                    start
                });
                assert_eq!(items, (0..1000).collect::<Vec<_>>(), "{piece_len}");
                let want: Vec<usize> = if threads == 1 {
                    vec![0]
                } else {
                    (0..1000).step_by(piece_len).collect()
                };
                assert_eq!(starts, want, "{threads} threads, {piece_len}");
            }
        });
    }

    #[test]
    fn lists_concatenate_in_order() {
        assert_eq!(concat::<u8>(Vec::new()), Vec::<u8>::new());
        assert_eq!(concat(vec![vec![1, 2]]), vec![1, 2]);
        assert_eq!(
            concat(vec![vec![1], Vec::new(), vec![2, 3], vec![4]]),
            vec![1, 2, 3, 4]
        );
    }
}
