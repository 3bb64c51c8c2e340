//! A long time signal (a run-up's twist: hundreds of thousands of samples) drawn as its min/max
//! envelope per pixel column, reduced on the GPU (`shaders/signal.wgsl`), so a whole run draws
//! in one frame and a one-sample spike still shows.
//!
//! How it works: the samples are uploaded once (an `rg32float` texture of (time, value), [`ROW`]
//! a texel row) and kept while the signal's key is unchanged. Each frame whose plot or size
//! changed, a first pass draws one fragment per pixel column of the plot area into a
//! 1-pixel-high target: the column's samples are found by binary search and folded to their
//! min and max, written as places down the area in 16 bits (an `rgba8unorm` target, which every
//! device renders to; float targets are not renderable on some GL drivers, llvmpipe's among
//! them). The view's pass then draws a quad a column from min to max. The axes'
//! grid is drawn under it and the plot's series (an order-tracked envelope) over it, by the
//! curves pipeline. Times are stored relative to the signal's first, as f32.

use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use super::{CurvePipeline, CurvesView, Plot, RenderError, Rgba};

/// Samples a texel row of the signal texture.
pub const ROW: usize = 2048;
/// The most samples a signal holds (a square texture at WebGL2's least size limit).
pub const MAX_SAMPLES: usize = ROW * ROW;

/// A signal ready to draw: times ascending, values finite.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Signal {
    /// The first sample's time, which the texels' times are relative to.
    t0: f64,
    texels: Vec<[f32; 2]>,
    /// The samples given to the builder (more than those held where it folded them).
    given: usize,
    /// Identifies the samples: an unchanged key skips the upload.
    key: u64,
}

impl Signal {
    pub fn len(&self) -> usize {
        self.texels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.texels.is_empty()
    }

    /// The samples the signal was built from: [`Signal::len`] unless there were more than
    /// [`MAX_SAMPLES`] and each block's min and max were kept.
    pub fn given(&self) -> usize {
        self.given
    }

    /// The times of the first and last sample.
    pub fn time_range(&self) -> Option<(f64, f64)> {
        let (a, b) = (self.texels.first()?, self.texels.last()?);
        Some((self.t0 + f64::from(a[0]), self.t0 + f64::from(b[0])))
    }

    /// The least and largest value.
    pub fn value_range(&self) -> Option<(f64, f64)> {
        let r = self
            .texels
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), t| {
                (lo.min(t[1]), hi.max(t[1]))
            });
        (r.0 <= r.1).then(|| (f64::from(r.0), f64::from(r.1)))
    }

    /// The least and largest value over [ta, tb], the signal taken as linear between its
    /// samples (what a pixel column covering that span draws).
    pub fn range_between(&self, ta: f64, tb: f64) -> Option<(f64, f64)> {
        let rel = |t: f64| (t - self.t0) as f32;
        let (a, b) = (rel(ta), rel(tb));
        let x = &self.texels;
        let at = |t: f32| {
            let i = x.partition_point(|p| p[0] < t);
            (i > 0 && i < x.len()).then(|| {
                let (p, q) = (x[i - 1], x[i]);
                let span = q[0] - p[0];
                if span > 0.0 {
                    p[1] + (q[1] - p[1]) * (t - p[0]) / span
                } else {
                    q[1]
                }
            })
        };
        let first = x.partition_point(|p| p[0] < a);
        let last = x.partition_point(|p| p[0] <= b);
        let inside = x[first..last.max(first)].iter().map(|p| p[1]);
        let (lo, hi) = inside
            .chain(at(a))
            .chain(at(b))
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        (lo <= hi).then(|| (f64::from(lo), f64::from(hi)))
    }
}

/// Collects a signal sample by sample. Where more samples come than [`MAX_SAMPLES`], each block
/// of `stride` keeps its least and largest sample (in their order): every extreme stays, at a
/// resolution finer than a pixel for any signal shorter than a million pixels wide.
#[derive(Clone, Debug)]
pub struct SignalBuilder {
    stride: usize,
    block: Vec<(f64, f64)>,
    out: Vec<(f64, f64)>,
    last_time: f64,
    given: usize,
}

impl SignalBuilder {
    /// A builder for about `expected` samples.
    pub fn new(expected: usize) -> SignalBuilder {
        let stride = expected.div_ceil(MAX_SAMPLES / 2).max(1);
        SignalBuilder {
            stride,
            block: Vec::new(),
            out: Vec::with_capacity(expected.min(MAX_SAMPLES)),
            last_time: f64::NEG_INFINITY,
            given: 0,
        }
    }

    /// Adds a sample; one not after the last, or not finite, is left out.
    pub fn push(&mut self, time: f64, value: f64) {
        if !(time.is_finite() && value.is_finite() && time >= self.last_time) {
            return;
        }
        self.last_time = time;
        self.given += 1;
        if self.stride == 1 {
            self.keep(time, value);
            return;
        }
        self.block.push((time, value));
        if self.block.len() == self.stride {
            self.flush();
        }
    }

    fn keep(&mut self, time: f64, value: f64) {
        // past the cap (more samples than announced), what is kept folds again, four to two
        if self.out.len() >= MAX_SAMPLES {
            let kept = std::mem::take(&mut self.out);
            for chunk in kept.chunks(4) {
                extremes(chunk, &mut self.out);
            }
            self.stride *= 2;
        }
        self.out.push((time, value));
    }

    fn flush(&mut self) {
        let block = std::mem::take(&mut self.block);
        let mut kept = Vec::with_capacity(2);
        extremes(&block, &mut kept);
        for (t, v) in kept {
            self.keep(t, v);
        }
    }

    pub fn finish(mut self) -> Signal {
        if !self.block.is_empty() {
            self.flush();
        }
        let t0 = self.out.first().map_or(0.0, |s| s.0);
        let texels: Vec<[f32; 2]> = self
            .out
            .iter()
            .map(|&(t, v)| [(t - t0) as f32, v as f32])
            .collect();
        let key = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            t0.to_bits().hash(&mut h);
            bytemuck::cast_slice::<[f32; 2], u8>(&texels).hash(&mut h);
            h.finish()
        };
        Signal {
            t0,
            texels,
            given: self.given,
            key,
        }
    }
}

/// Pushes `block`'s least and largest sample onto `out`, in their order (one where they are one).
fn extremes(block: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    let lo = block
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1));
    let hi = block
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1));
    if let (Some((i, &a)), Some((j, &b))) = (lo, hi) {
        out.push(if i <= j { a } else { b });
        if i != j {
            out.push(if i <= j { b } else { a });
        }
    }
}

/// What a signal view shows: the plot's grid and bands under the signal, its series over it.
#[derive(Clone, Debug)]
pub struct SignalPlot {
    /// The transform (x the signal's time, y its value, both linear), the grid, the bands and
    /// the series.
    pub plot: Plot,
    pub signal: Arc<Signal>,
    pub color: Rgba,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
struct Globals {
    viewport: [f32; 2],
    srgb_target: u32,
    count: u32,
    area_min: [f32; 2],
    area_size: [f32; 2],
    x_range: [f32; 2],
    y_range: [f32; 2],
    color: [f32; 4],
    row: u32,
    columns: u32,
    pad: [u32; 2],
}

/// The two pipelines (reduce, draw) for one target format; shared by every [`SignalView`].
#[derive(Debug)]
pub struct SignalPipeline {
    reduce: wgpu::RenderPipeline,
    draw: wgpu::RenderPipeline,
    reduce_layout: wgpu::BindGroupLayout,
    draw_layout: wgpu::BindGroupLayout,
    srgb_target: bool,
}

impl SignalPipeline {
    /// Builds both pipelines; errors surface in the caller's error scope (see `Renderer::new`).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = super::shader_module(
            device,
            "signal.wgsl",
            include_str!("../../shaders/signal.wgsl"),
        );
        let pipeline = |label: &str, layout: &wgpu::BindGroupLayout, entries, target, blend| {
            let pl = super::pipeline_layout(device, label, layout);
            super::screen_pipeline(device, label, &shader, &pl, entries, target, blend)
        };
        let size = size_of::<Globals>() as u64;
        let layout = |label, stage| super::uniform_texture_layout(device, label, size, stage);
        let reduce_layout = layout("signal reduce", wgpu::ShaderStages::FRAGMENT);
        let draw_layout = layout("signal draw", wgpu::ShaderStages::VERTEX);
        SignalPipeline {
            reduce: pipeline(
                "signal reduce",
                &reduce_layout,
                ["vs_reduce", "fs_reduce"],
                wgpu::TextureFormat::Rgba8Unorm,
                None,
            ),
            draw: pipeline(
                "signal draw",
                &draw_layout,
                ["vs_draw", "fs_draw"],
                format,
                Some(wgpu::BlendState::ALPHA_BLENDING),
            ),
            reduce_layout,
            draw_layout,
            srgb_target: format.is_srgb(),
        }
    }
}

/// The columns' min/max target and the bind group the draw reads it by.
#[derive(Debug)]
struct Columns {
    view: wgpu::TextureView,
    draw: wgpu::BindGroup,
    width: u32,
}

/// GPU resources of one signal view. `prepare` uploads and reduces, `paint` draws into a pass
/// it does not own.
#[derive(Debug)]
pub struct SignalView {
    globals: wgpu::Buffer,
    /// The samples' texture's bind group and the key of the signal it holds.
    samples: Option<(wgpu::BindGroup, u64)>,
    columns: Option<Columns>,
    /// What the columns were last reduced from.
    reduced: Option<(u64, Globals)>,
    under: CurvesView,
    over: CurvesView,
    draw: bool,
}

impl SignalView {
    pub fn new(device: &wgpu::Device, curves: &CurvePipeline) -> Self {
        SignalView {
            globals: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("signal globals"),
                size: size_of::<Globals>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            samples: None,
            columns: None,
            reduced: None,
            under: CurvesView::new(device, curves),
            over: CurvesView::new(device, curves),
            draw: false,
        }
    }

    /// Uploads what changed and records the reduction into `encoder` (before the pass `paint`
    /// draws in); `viewport` is the size in pixels of the viewport `paint` will run under.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        pipelines: (&SignalPipeline, &CurvePipeline),
        sp: &SignalPlot,
        viewport: [u32; 2],
    ) -> Result<(), RenderError> {
        let (pipeline, curves) = pipelines;
        let sig = &sp.signal;
        if sig.len() > MAX_SAMPLES {
            return Err(RenderError::Gpu(format!(
                "a signal holds at most {MAX_SAMPLES} samples, not {}",
                sig.len()
            )));
        }
        let mut under = sp.plot.clone();
        under.series.clear();
        let mut over = Plot::new(sp.plot.transform);
        over.series.clone_from(&sp.plot.series);
        self.under.prepare(device, queue, curves, &under, viewport);
        self.over.prepare(device, queue, curves, &over, viewport);
        let t = &sp.plot.transform;
        let a = t.area;
        let max = device.limits().max_texture_dimension_2d;
        let width = (a.width.ceil().max(1.0) as u32).min(max);
        self.draw = !sig.is_empty() && a.width >= 1.0 && a.height >= 1.0;
        if !self.draw {
            return Ok(());
        }
        if self.samples.as_ref().is_none_or(|s| s.1 != sig.key) {
            let rows = sig.len().div_ceil(ROW);
            let texture = super::texture_2d(
                device,
                "signal samples",
                [ROW as u32, rows as u32],
                wgpu::TextureFormat::Rg32Float,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            );
            let mut texels = sig.texels.clone();
            texels.resize(rows * ROW, [0.0; 2]);
            super::upload_2d(
                queue,
                &texture,
                bytemuck::cast_slice(&texels),
                (ROW * 8) as u32,
            );
            let view = texture.create_view(&Default::default());
            let group =
                super::uniform_texture_group(device, &pipeline.reduce_layout, &self.globals, &view);
            self.samples = Some((group, sig.key));
            self.reduced = None;
        }
        if self.columns.as_ref().is_none_or(|c| c.width != width) {
            let texture = super::texture_2d(
                device,
                "signal columns",
                [width, 1],
                wgpu::TextureFormat::Rgba8Unorm,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::RENDER_ATTACHMENT,
            );
            let view = texture.create_view(&Default::default());
            let draw =
                super::uniform_texture_group(device, &pipeline.draw_layout, &self.globals, &view);
            self.columns = Some(Columns { view, draw, width });
            self.reduced = None;
        }
        let f = |v: f64| v as f32;
        let globals = Globals {
            viewport: [viewport[0].max(1) as f32, viewport[1].max(1) as f32],
            srgb_target: u32::from(pipeline.srgb_target),
            count: sig.len() as u32,
            area_min: [f(a.left), f(a.top)],
            area_size: [f(a.width), f(a.height)],
            x_range: [f(t.x.min - sig.t0), f(t.x.max - sig.t0)],
            y_range: [f(t.y.min), f(t.y.max)],
            color: sp.color.0,
            row: ROW as u32,
            columns: width,
            pad: [0; 2],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        let now = (sig.key, globals);
        if self.reduced != Some(now)
            && let (Some((samples, _)), Some(columns)) = (&self.samples, &self.columns)
        {
            let clear = Some(wgpu::Color::TRANSPARENT);
            let mut pass = super::target_pass(encoder, "signal reduce", &columns.view, clear);
            pass.set_pipeline(&pipeline.reduce);
            pass.set_bind_group(0, samples, &[]);
            pass.draw(0..3, 0..1);
            drop(pass);
            self.reduced = Some(now);
        }
        Ok(())
    }

    /// Records the draws; the caller owns the pass and has set the viewport (and scissor).
    pub fn paint(
        &self,
        pipelines: (&SignalPipeline, &CurvePipeline),
        pass: &mut wgpu::RenderPass<'_>,
    ) {
        let (pipeline, curves) = pipelines;
        self.under.paint(curves, pass);
        if self.draw
            && let Some(c) = &self.columns
        {
            pass.set_pipeline(&pipeline.draw);
            pass.set_bind_group(0, &c.draw, &[]);
            pass.draw(0..6, 0..c.width);
        }
        self.over.paint(curves, pass);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each sample as (time, value).
    fn samples(s: &Signal) -> impl Iterator<Item = (f64, f64)> + '_ {
        s.texels
            .iter()
            .map(|t| (s.t0 + f64::from(t[0]), f64::from(t[1])))
    }

    #[test]
    fn a_long_signal_keeps_every_blocks_extremes_in_their_order() {
        let n = 3 * MAX_SAMPLES;
        let mut b = SignalBuilder::new(n);
        for i in 0..n {
            // a spike a block would hide between two ordinary samples
            let v = if i == 1_234_567 {
                9.0
            } else {
                (i as f64 * 1e-3).sin()
            };
            b.push(i as f64, v);
        }
        let s = b.finish();
        assert!(s.len() <= MAX_SAMPLES, "{}", s.len());
        assert_eq!(s.given(), n);
        assert_eq!(s.value_range().map(|r| r.1), Some(9.0));
        let times: Vec<f64> = samples(&s).map(|p| p.0).collect();
        assert!(times.windows(2).all(|w| w[1] >= w[0]));
        assert!(times.contains(&1_234_567.0));
    }

    #[test]
    fn more_samples_than_announced_still_keep_the_extremes() {
        let n = MAX_SAMPLES + MAX_SAMPLES / 2;
        let mut b = SignalBuilder::new(10);
        for i in 0..n {
            let v = if i == 77 { -5.0 } else { (i % 7) as f64 };
            b.push(i as f64, v);
        }
        let s = b.finish();
        assert!(s.len() <= MAX_SAMPLES, "{}", s.len());
        assert_eq!(s.value_range(), Some((-5.0, 6.0)));
    }

    #[test]
    fn samples_out_of_order_or_not_finite_are_left_out() {
        let mut b = SignalBuilder::new(4);
        for (t, v) in [(0.0, 1.0), (1.0, f64::NAN), (0.5, 2.0), (2.0, 3.0)] {
            b.push(t, v);
        }
        let s = b.finish();
        let got: Vec<(f64, f64)> = samples(&s).collect();
        assert_eq!(got, vec![(0.0, 1.0), (0.5, 2.0), (2.0, 3.0)]);
        assert_eq!(s.time_range(), Some((0.0, 2.0)));
    }
}
