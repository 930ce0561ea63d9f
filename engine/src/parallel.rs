//! The one shape of the engine's parallel loops: a range cut into fixed pieces, each piece
//! worked by a plain loop, the pieces' results joined in order. The result is what one
//! sequential loop gives, on any number of threads.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// Runs `work` on this thread of a pool with the pool's other threads kept awake until it
/// returns: each waits in a loop that runs any of the pool's work the moment some is
/// queued, in place of going to sleep between `work`'s parallel loops and being woken for
/// the next one (on a virtual machine a sleeping thread takes tens of microseconds to wake,
/// at times milliseconds, and a steady iteration has about fifteen such waits). For work
/// that has the pool to itself (the daemon's light work on idle cores): the threads spin
/// while `work`'s sequential stretches run. Outside a pool, or in a one-thread pool, it is
/// `work()`. What `work` computes is the same either way; a panic in it comes back here.
pub fn with_threads_awake<R>(work: impl FnOnce() -> R) -> R {
    let Some(owner) = rayon::current_thread_index() else {
        return work();
    };
    let helpers = rayon::current_num_threads().saturating_sub(1);
    if helpers == 0 {
        return work();
    }
    let done = AtomicBool::new(false);
    let awake = || {
        // This thread's own wait for one of `work`'s loops may take a helper that no other
        // thread took: it returns at once (it would wait for `work`, which waits for it).
        if rayon::current_thread_index() == Some(owner) {
            return;
        }
        while !done.load(Ordering::Acquire) {
            if rayon::yield_now() != Some(rayon::Yield::Executed) {
                std::hint::spin_loop();
            }
        }
    };
    rayon::in_place_scope(|scope| {
        for _ in 0..helpers {
            scope.spawn(|_| awake());
        }
        // Set when `work` returns or unwinds: the scope waits for the helpers, and a panic
        // must not leave them waiting.
        let _done = SetOnDrop(&done);
        work()
    })
}

/// Sets its flag when dropped.
struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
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

    #[test]
    fn issue_19_work_with_the_threads_kept_awake_gives_what_it_gives_alone() {
        let want: Vec<usize> = (0..100_000).filter(|i| i % 7 == 3).collect();
        let filter = || in_pieces(100_000, 1000, |r| r.filter(|i| i % 7 == 3).collect::<Vec<_>>());
        // Outside a pool, and in pools of one and three threads, nested too.
        assert_eq!(with_threads_awake(filter), want);
        on_one_and_three_threads(|_| {
            assert_eq!(with_threads_awake(filter), want);
            assert_eq!(with_threads_awake(|| with_threads_awake(filter)), want);
        });
    }

    #[test]
    fn issue_19_the_threads_kept_awake_take_pieces_of_the_work_then_stop() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .expect("a pool");
        // A loop whose pieces each wait for the others to start can finish only when every
        // thread takes one: the helpers do, though they were spinning, not asleep.
        let started = std::sync::atomic::AtomicUsize::new(0);
        let threads = pool.install(|| {
            with_threads_awake(|| {
                pieces(3, 1, |_| {
                    started.fetch_add(1, Ordering::SeqCst);
                    let t0 = std::time::Instant::now();
                    while started.load(Ordering::SeqCst) < 3
                        && t0.elapsed() < std::time::Duration::from_secs(10)
                    {
                        std::hint::spin_loop();
                    }
                    rayon::current_thread_index()
                })
            })
        });
        assert_eq!(started.load(Ordering::SeqCst), 3);
        let mut distinct = threads.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), 3, "each piece on its own thread: {threads:?}");
        // The helpers stopped with the work: the pool takes the next job.
        assert_eq!(pool.install(|| with_threads_awake(|| 7)), 7);
    }

    #[test]
    fn issue_19_a_panic_in_work_with_the_threads_kept_awake_comes_back() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool");
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| with_threads_awake(|| panic!("engine")))
        }));
        assert!(caught.is_err(), "the panic came back");
        // And no helper was left spinning: the pool runs the next job.
        assert_eq!(pool.install(|| with_threads_awake(rayon::current_num_threads)), 2);
    }
}
