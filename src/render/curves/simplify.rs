//! Simplification before upload: chains of contiguous segments become the fewest segments
//! within a small fraction of a pixel of them (Douglas–Peucker), keeping the dash phase.

use super::instances::{Instance, KIND_SEGMENT};

/// How far (pixels) a merged segment may stray from the polyline it replaces: far below what
/// an 8-bit coverage ramp can show (at most 0.02 of coverage, about 5 of 255 levels).
pub const MERGE_TOLERANCE: f64 = 0.02;

/// Two segment instances continue one polyline: same style and colour, and the second starts
/// where the first ends (so a clip or a break in the data always ends a chain).
fn continues(a: &Instance, b: &Instance) -> bool {
    a.kind == KIND_SEGMENT
        && b.kind == KIND_SEGMENT
        && a.p1 == b.p0
        && a.color == b.color
        && a.params[..3] == b.params[..3]
}

/// Distance from `p` to the segment a→b (all in pixels).
fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let pa = [p[0] - a[0], p[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        ((pa[0] * d[0] + pa[1] * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (pa[0] - t * d[0]).hypot(pa[1] - t * d[1])
}

/// Copies `src` to `out`, replacing each chain of contiguous segments by the fewest segments
/// that stay within [`MERGE_TOLERANCE`] of it (Douglas–Peucker). Densely sampled curves have
/// many sub-pixel segments; drawing each one costs a lot on software rasterisers for no visible
/// gain. Dashes keep their phase: a merged segment takes the arclength of its first piece.
pub fn merge_segments(src: &[Instance], out: &mut Vec<Instance>, keep: &mut Vec<bool>) {
    let mut i = 0;
    while i < src.len() {
        let mut j = i + 1;
        while j < src.len() && continues(&src[j - 1], &src[j]) {
            j += 1;
        }
        let chain = &src[i..j];
        if chain.len() < 3 {
            out.extend_from_slice(chain);
            i = j;
            continue;
        }
        // Vertex k of the chain: the start of piece k, or the end of the last piece.
        let vertex = |k: usize| {
            let p = if k < chain.len() {
                chain[k].p0
            } else {
                chain[k - 1].p1
            };
            [f64::from(p[0]), f64::from(p[1])]
        };
        let n = chain.len() + 1;
        keep.clear();
        keep.resize(n, false);
        keep[0] = true;
        keep[n - 1] = true;
        let mut stack = vec![(0usize, n - 1)];
        while let Some((a, b)) = stack.pop() {
            let (pa, pb) = (vertex(a), vertex(b));
            let mut worst = (0.0f64, 0usize);
            for k in a + 1..b {
                let d = distance_to_segment(vertex(k), pa, pb);
                if d > worst.0 {
                    worst = (d, k);
                }
            }
            if worst.0 > MERGE_TOLERANCE {
                keep[worst.1] = true;
                stack.push((a, worst.1));
                stack.push((worst.1, b));
            }
        }
        let mut start = 0;
        for k in 1..n {
            if keep[k] {
                let mut seg = chain[start];
                seg.p1 = if k < chain.len() {
                    chain[k].p0
                } else {
                    chain[k - 1].p1
                };
                out.push(seg);
                start = k;
            }
        }
        i = j;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Rgba;
    use crate::render::curves::{
        Axis, LineStyle, Plot, PlotArea, PlotTransform, Series, build_instances,
    };

    fn polyline_instances(points: Vec<[f64; 2]>, style: LineStyle) -> Vec<Instance> {
        let t = PlotTransform::new(
            Axis::linear(0.0, 100.0),
            Axis::linear(0.0, 100.0),
            PlotArea::new(0.0, 0.0, 100.0, 100.0),
        );
        let mut plot = Plot::new(t);
        plot.series.push(Series {
            points,
            color: Rgba::BLACK,
            line: Some(style),
            markers: None,
        });
        let mut out = Vec::new();
        build_instances(&plot, &mut out);
        out
    }

    #[test]
    fn merging_keeps_the_shape_and_the_dash_phase() {
        // A dense straight run, a corner, then a dense arc.
        let mut pts: Vec<[f64; 2]> = (0..=200).map(|i| [f64::from(i) * 0.25, 20.0]).collect();
        pts.extend((0..=200).map(|i| {
            let a = f64::from(i) / 200.0 * std::f64::consts::PI;
            [50.0 + 20.0 * a.sin(), 40.0 - 20.0 * a.cos()]
        }));
        let style = LineStyle::Dashed {
            width: 2.0,
            dash: 4.0,
            gap: 3.0,
        };
        let src = polyline_instances(pts.clone(), style);
        let mut merged = Vec::new();
        merge_segments(&src, &mut merged, &mut Vec::new());
        assert!(
            merged.len() < src.len() / 4,
            "{} of {}",
            merged.len(),
            src.len()
        );
        // The straight run becomes one segment starting at arclength 0.
        assert_eq!(merged[0].p0, [0.0, 80.0]);
        assert_eq!(merged[0].p1, [50.0, 80.0]);
        assert_eq!(merged[0].params[3], 0.0);
        // Still one chain, from the first point to the last.
        assert!(merged.windows(2).all(|w| w[0].p1 == w[1].p0));
        assert_eq!(merged.last().unwrap().p1, src.last().unwrap().p1);
        // Every original vertex stays within the tolerance of the merged polyline, and each
        // merged segment starts with the dash phase of the piece it starts with.
        let f = |p: [f32; 2]| [f64::from(p[0]), f64::from(p[1])];
        for inst in &src {
            let d = merged
                .iter()
                .map(|m| distance_to_segment(f(inst.p0), f(m.p0), f(m.p1)))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= MERGE_TOLERANCE + 1e-9,
                "vertex {:?} off by {d}",
                inst.p0
            );
        }
        for m in &merged {
            let piece = src.iter().find(|i| i.p0 == m.p0).unwrap();
            assert_eq!(piece.params, m.params);
        }
        // Different styles or a break are never merged across.
        let a = polyline_instances(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], style);
        let mut b = a.clone();
        b[1].color = [1.0, 0.0, 0.0, 1.0];
        let mut out = Vec::new();
        merge_segments(&b, &mut out, &mut Vec::new());
        assert_eq!(out, b);
    }
}
