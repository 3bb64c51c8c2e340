//! A parallel loop that a cancel stops within one item a thread.
//!
//! Why not one rayon loop over the items: an item whose own work is parallel (a multi-harmonic
//! sweep) lets its thread take up other items of the same loop while it waits for its parts, so
//! every item is started within moments, past any cancel. Nor batches with a barrier after each:
//! with cells of a multi-harmonic map costing from milliseconds to seconds, a core waited at
//! every barrier for the other's slow cell (a 12 × 12 map kept 1.05 of the 2 cores busy). Here
//! one worker a thread takes the next item as it finishes one, so at most one item a worker is
//! under way when a cancel comes, and no core waits while items are left.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// `f` of every item, in order, on the caller's rayon pool; `None` for the items not started
/// once `cancel` is set.
pub fn map_until<I: Sync, T: Send>(
    items: &[I],
    cancel: &AtomicBool,
    f: impl Fn(&I) -> T + Sync,
) -> Vec<Option<T>> {
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, T)>> = Mutex::new(Vec::with_capacity(items.len()));
    let workers = rayon::current_num_threads().clamp(1, items.len().max(1));
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| {
                let mut mine = Vec::new();
                while !cancel.load(Ordering::Relaxed) {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else {
                        break;
                    };
                    mine.push((i, f(item)));
                }
                // a worker that panicked poisons nothing of ours: its panic ends the scope
                done.lock().unwrap_or_else(|e| e.into_inner()).extend(mine);
            });
        }
    });
    let mut out: Vec<Option<T>> = std::iter::repeat_with(|| None).take(items.len()).collect();
    for (i, t) in done.into_inner().unwrap_or_else(|e| e.into_inner()) {
        out[i] = Some(t);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;
    use std::time::Duration;

    #[test]
    fn every_item_in_order_and_a_cancel_stops_nested_parallel_work_within_a_batch() {
        let never = AtomicBool::new(false);
        let squares = map_until(&(0..1000).collect::<Vec<u64>>(), &never, |x| x * x);
        assert!(
            squares
                .iter()
                .enumerate()
                .all(|(i, v)| *v == Some((i * i) as u64))
        );
        // items that are parallel inside and slow: cancelled after the first one ends
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (cancel, started) = (AtomicBool::new(false), AtomicUsize::new(0));
        let items: Vec<usize> = (0..64).collect();
        let out = pool.install(|| {
            map_until(&items, &cancel, |_| {
                started.fetch_add(1, Ordering::Relaxed);
                (0..4).into_par_iter().for_each(|_| {
                    std::thread::sleep(Duration::from_millis(30));
                });
                cancel.store(true, Ordering::Relaxed);
            })
        });
        let n = started.load(Ordering::Relaxed);
        // one loop over all 64 would have started most of them while the first waited
        assert!(n <= 4, "{n} items started after the cancel's batch");
        assert_eq!(out.iter().filter(|o| o.is_some()).count(), n);
        assert_eq!(out.len(), 64);
    }

    /// No barrier between items: while one worker is on a slow item, the other takes up every
    /// other item (the slow one waits for them all, with a timeout that fails the test instead
    /// of hanging it).
    #[test]
    fn a_slow_item_does_not_hold_up_the_others() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let others = std::sync::atomic::AtomicUsize::new(0);
        let never = AtomicBool::new(false);
        let items: Vec<usize> = (0..20).collect();
        let out = pool.install(|| {
            map_until(&items, &never, |&i| {
                if i > 0 {
                    others.fetch_add(1, Ordering::SeqCst);
                    return true;
                }
                let t = std::time::Instant::now();
                while others.load(Ordering::SeqCst) < items.len() - 1 {
                    if t.elapsed() > Duration::from_secs(5) {
                        return false;
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                true
            })
        });
        assert_eq!(
            out[0],
            Some(true),
            "the other items waited for the slow one"
        );
        assert!(out.iter().all(|o| *o == Some(true)));
    }
}
