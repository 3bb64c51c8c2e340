//! The interface every steady-state solver implements (the closed form, first-harmonic and
//! multi-harmonic balance): every steady state at one γ, and a prepared sweep whose chunks any
//! thread computes; [`for_each_chunk`] streams a sweep in order within bounded memory.
//! [`super::solver`] picks the solver.

use std::ops::Range;

use super::grid::{GammaGrid, Point, Solver};

/// A steady-state solver of one parameter set.
pub trait SteadySolver: Send + Sync {
    fn kind(&self) -> Solver;
    /// Every steady state at γ; a point without one carries the reason.
    fn solve_at(&self, gamma: f64) -> Point;
    /// `p`'s states with the solver's error estimate where it makes one only on demand (the
    /// first harmonic's check costs more than its state: made for what is reported, not for
    /// every point a scan passes over).
    fn estimated(&self, p: Point) -> Point {
        p
    }
    /// Prepares a sweep over `grid` (continuation runs here); the plan then gives any range of
    /// the grid's points, from any thread.
    fn plan<'a>(&'a self, grid: &GammaGrid) -> Box<dyn SweepPlan + 'a>;
    /// Every steady state at each γ of the grid, in order.
    fn sweep(&self, grid: &GammaGrid) -> Vec<Point> {
        self.sweep_reporting(grid, &|_| {})
    }
    /// As [`SteadySolver::sweep`], telling `points_done` how many points each finished chunk
    /// held (a progress bar's steps; the points are the same).
    fn sweep_reporting(&self, grid: &GammaGrid, points_done: &dyn Fn(usize)) -> Vec<Point> {
        let mut all = Vec::with_capacity(grid.n);
        let _ = for_each_chunk(self.plan(grid).as_ref(), grid.n, |mut c| {
            points_done(c.len());
            all.append(&mut c);
            Ok::<(), ()>(())
        });
        all
    }
}

/// A prepared sweep: the points of any index range of its grid, in order.
pub trait SweepPlan: Send + Sync {
    fn points(&self, range: Range<usize>) -> Vec<Point>;

    /// The points a range is cut into for parallel work. Each range starts afresh (no warm start
    /// across its edge), so a sweep's numbers depend on this and on nothing else: not on how
    /// many threads there are, nor on whether the sweep is streamed.
    fn chunk(&self) -> usize {
        1024
    }

    /// The first range's points, where less than [`SweepPlan::chunk`]: that range is a batch
    /// of its own, so a sweep whose points are dear shows its first after their work alone.
    fn first_chunk(&self) -> usize {
        self.chunk()
    }
}

/// Chunks a batch holds for each thread, at most (see [`for_each_chunk`]).
const BATCH_CHUNKS_PER_THREAD: usize = 4;

/// Points a batch holds, at most, unless one chunk a thread is more.
const BATCH_POINTS: usize = 2048;

/// Hands the points of indices 0..n to `sink` in order, a chunk at a time, computing a batch of
/// chunks in parallel (a few a thread, within `BATCH_POINTS`); memory stays bounded whatever
/// n. Stops at the sink's first error, which is checked between batches (so a cancel is seen
/// within one batch). Where the plan's first chunk is short it goes alone and the ranges after
/// it double up to a chunk (the ranges fixed by the plan alone, whatever the threads).
pub fn for_each_chunk<E>(
    plan: &dyn SweepPlan,
    n: usize,
    mut sink: impl FnMut(Vec<Point>) -> Result<(), E>,
) -> Result<(), E> {
    use rayon::prelude::*;
    let chunk = plan.chunk().max(1);
    let mut size = plan.first_chunk().clamp(1, chunk);
    let threads = rayon::current_num_threads().max(1);
    // a few chunks a thread, so that uneven ones even out (a multi-harmonic point far below the
    // resonance costs ten of those above it), within a bounded number of points held
    let batch = (BATCH_CHUNKS_PER_THREAD * chunk * threads).min(BATCH_POINTS.max(chunk * threads));
    let mut start = 0;
    let mut first = true;
    while start < n {
        // a short first range goes alone, then the ranges double up to a chunk (by position
        // alone, so the cut does not depend on the threads), one a thread in a batch: a sweep
        // whose first points are dear shows them after their own work (capped, Mm = 30 N m from
        // γ = 0.05, 10⁶ points: the second row after 8.8 s when the second range was a whole
        // batch of chunks)
        let ramp = size < chunk;
        let mut ranges = Vec::new();
        let mut held = 0;
        while start < n
            && (ranges.is_empty()
                || if ramp {
                    !first && ranges.len() < threads
                } else {
                    held + size <= batch
                })
        {
            let end = (start + size).min(n);
            ranges.push(start..end);
            held += end - start;
            start = end;
            size = (size * 2).min(chunk);
        }
        first = false;
        let chunks: Vec<Vec<Point>> = ranges.into_par_iter().map(|r| plan.points(r)).collect();
        for c in chunks {
            sink(c)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// Records the ranges it is asked for; its points are empty ones at γ = index.
    struct Ranges {
        chunk: usize,
        first: usize,
        asked: Mutex<Vec<Range<usize>>>,
    }

    impl SweepPlan for Ranges {
        fn points(&self, range: Range<usize>) -> Vec<Point> {
            self.asked.lock().unwrap().push(range.clone());
            range.map(|i| Point::none(i as f64, "test")).collect()
        }
        fn chunk(&self) -> usize {
            self.chunk
        }
        fn first_chunk(&self) -> usize {
            self.first
        }
    }

    /// The chunks `for_each_chunk` cuts 0..n into on `threads` threads, and the sizes the sink
    /// saw, in its order.
    fn cut(
        chunk: usize,
        first: usize,
        n: usize,
        threads: usize,
    ) -> (Vec<Range<usize>>, Vec<usize>) {
        let plan = Ranges {
            chunk,
            first,
            asked: Mutex::new(Vec::new()),
        };
        let mut seen = Vec::new();
        let mut next = 0.0;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            for_each_chunk(&plan, n, |c| {
                for p in &c {
                    assert_eq!(p.gamma, next, "in order");
                    next += 1.0;
                }
                seen.push(c.len());
                Ok::<(), ()>(())
            })
        })
        .unwrap();
        assert_eq!(next as usize, n);
        let mut asked = plan.asked.into_inner().unwrap();
        asked.sort_by_key(|r| r.start);
        (asked, seen)
    }

    #[test]
    fn a_short_first_chunk_goes_alone_and_the_cut_does_not_depend_on_the_threads() {
        let (asked, seen) = cut(16, 1, 100, 2);
        let sizes: Vec<usize> = asked.iter().map(|r| r.len()).collect();
        assert_eq!(sizes, [1, 2, 4, 8, 16, 16, 16, 16, 16, 5]);
        assert_eq!(seen, sizes, "each chunk handed on as it is");
        for threads in [1, 3, 8] {
            assert_eq!(cut(16, 1, 100, threads).0, asked, "{threads} threads");
        }
        // without a short first chunk: every chunk whole, as before
        let (asked, _) = cut(16, 16, 100, 2);
        assert!(
            asked
                .iter()
                .all(|r| r.start % 16 == 0 && r.len() == 16.min(100 - r.start))
        );
        assert_eq!(cut(1024, 1024, 5000, 3).0, cut(1024, 1024, 5000, 1).0);
    }
}
