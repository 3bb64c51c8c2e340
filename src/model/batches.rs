//! A parallel loop that a cancel stops within about one batch of its items.
//!
//! Why batches: an item whose own work is parallel (a multi-harmonic sweep) lets its thread take
//! up other items of the same parallel loop while it waits for its parts, so one loop over all
//! the items has every item started within moments, past any cancel. A batch starts at one item
//! a thread and doubles while batches take under [`BATCH_TIME`], so cheap items pay no barrier
//! to speak of.

use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The longest a batch may take and still be followed by one twice its size: about how long a
/// cancel waits, unless one item takes longer.
pub const BATCH_TIME: Duration = Duration::from_millis(20);

/// `f` of every item, in order, on the caller's rayon pool; `None` for the items not started
/// once `cancel` is set.
pub fn map_until<I: Sync, T: Send>(
    items: &[I],
    cancel: &AtomicBool,
    f: impl Fn(&I) -> T + Sync,
) -> Vec<Option<T>> {
    let cancelled = || cancel.load(Ordering::Relaxed);
    let mut out: Vec<Option<T>> = Vec::with_capacity(items.len());
    let mut batch = rayon::current_num_threads().max(1);
    let mut rest = items;
    while !rest.is_empty() && !cancelled() {
        let (now, later) = rest.split_at(batch.min(rest.len()));
        let t = Instant::now();
        out.par_extend(now.par_iter().map(|x| (!cancelled()).then(|| f(x))));
        if t.elapsed() < BATCH_TIME {
            batch = batch.saturating_mul(2);
        }
        rest = later;
    }
    out.resize_with(items.len(), || None);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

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
}
