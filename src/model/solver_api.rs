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
        let mut all = Vec::with_capacity(grid.n);
        let _ = for_each_chunk(self.plan(grid).as_ref(), grid.n, |mut c| {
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
}

/// Chunks a batch holds for each thread, at most (see [`for_each_chunk`]).
const BATCH_CHUNKS_PER_THREAD: usize = 4;

/// Points a batch holds, at most, unless one chunk a thread is more.
const BATCH_POINTS: usize = 2048;

/// Hands the points of indices 0..n to `sink` in order, a chunk at a time, computing a batch of
/// chunks in parallel (a few a thread, within [`BATCH_POINTS`]); memory stays bounded whatever
/// n. Stops at the sink's first error, which is checked between batches (so a cancel is seen
/// within one batch).
pub fn for_each_chunk<E>(
    plan: &dyn SweepPlan,
    n: usize,
    mut sink: impl FnMut(Vec<Point>) -> Result<(), E>,
) -> Result<(), E> {
    use rayon::prelude::*;
    let chunk = plan.chunk().max(1);
    let threads = rayon::current_num_threads().max(1);
    // a few chunks a thread, so that uneven ones even out (a multi-harmonic point far below the
    // resonance costs ten of those above it), within a bounded number of points held
    let batch = (BATCH_CHUNKS_PER_THREAD * chunk * threads).min(BATCH_POINTS.max(chunk * threads));
    let mut start = 0;
    while start < n {
        let end = (start + batch).min(n);
        let chunks: Vec<Vec<Point>> = (start..end)
            .step_by(chunk)
            .collect::<Vec<_>>()
            .par_iter()
            .map(|&a| plan.points(a..(a + chunk).min(end)))
            .collect();
        for c in chunks {
            sink(c)?;
        }
        start = end;
    }
    Ok(())
}
