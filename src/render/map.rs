//! Maps: a scalar field on a grid of two parameters drawn as a colour-mapped texture
//! (`shaders/map.wgsl`), with contour lines, hatching over marked cells (and cells without a
//! value), a colour bar, and the axes' frame and tick marks.
//!
//! How it works: the field's values are mapped on the CPU, in f64, to their fraction of the
//! colour scale (a linear or log [`Axis`]); only that fraction goes to the GPU, as one texel per
//! grid point of an rg32float texture (with the cell's mark). The fragment shader interpolates
//! between grid points, looks the colour up in the map's stops and draws contours of the
//! interpolated fraction, so the grid's first and last points sit on the plot area's edges. The
//! frame, tick marks and markers (the current design, an optimum) are drawn by a [`CurvesView`]
//! in view pixels. Labels are the caller's: [`MapPlot::x_ticks`] and friends give the ticks
//! with their pixel positions.

use bytemuck::{Pod, Zeroable};

use super::axis::{Axis, PlotArea, PlotTransform};
use super::curves::{CurvePipeline, CurvesView, Plot, Series};
use super::ticks::{Tick, ticks};
use super::{RenderError, Rgba};

/// The stops of the colour map (viridis: perceptually uniform, readable in grey and by most
/// colour-blind readers), evenly spaced from 0 to 1, in 8-bit sRGB.
pub const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [72, 40, 120],
    [62, 73, 137],
    [49, 104, 142],
    [38, 130, 142],
    [31, 158, 137],
    [53, 183, 121],
    [110, 206, 88],
    [253, 231, 37],
];

/// The colour of fraction `t` of the colour scale (clamped to [0, 1]), as the shader computes it.
pub fn colormap(t: f64) -> Rgba {
    let x = t.clamp(0.0, 1.0) * 8.0;
    let k = (x.floor() as usize).min(7);
    let f = (x - k as f64) as f32;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let c = |i: usize| (f32::from(a[i]) + f * (f32::from(b[i]) - f32::from(a[i]))) / 255.0;
    Rgba::new(c(0), c(1), c(2), 1.0)
}

/// The values of a grid: `values[j * nx + i]` at x\[i\], y\[j\]; NaN where there is none.
#[derive(Clone, Debug, PartialEq)]
pub struct MapField {
    pub nx: usize,
    pub ny: usize,
    pub values: Vec<f64>,
    /// Cells to hatch (an answer that cannot be trusted as it stands); empty: none.
    pub marked: Vec<bool>,
    /// Cells to dim (a design outside the study's limits); empty: none.
    pub shaded: Vec<bool>,
}

/// Line and tick colours of a map's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapFrame {
    pub color: Rgba,
    pub width: f32,
    /// Length of tick marks, outwards, in pixels.
    pub tick_length: f32,
    pub target_ticks: usize,
}

impl Default for MapFrame {
    fn default() -> Self {
        MapFrame {
            color: Rgba::new(0.2, 0.2, 0.2, 1.0),
            width: 1.0,
            tick_length: 5.0,
            target_ticks: 6,
        }
    }
}

/// Everything a map view draws.
#[derive(Clone, Debug, PartialEq)]
pub struct MapPlot {
    /// The grid's axes (first and last grid value at the area's edges) and the plot area.
    pub transform: PlotTransform,
    pub field: MapField,
    /// The colour scale: values mapped to [0, 1] along it (linear or log).
    pub scale: Axis,
    /// Contour levels strictly inside the scale (at fractions k/(levels + 1)); 0: none.
    pub contours: usize,
    pub contour_color: Rgba,
    pub missing_color: Rgba,
    /// Colour (and alpha) of the hatching over marked cells.
    pub hatch_color: Rgba,
    /// Where the vertical colour bar goes (view pixels), low values at the bottom.
    pub colorbar: Option<PlotArea>,
    pub frame: Option<MapFrame>,
    /// Drawn last, in data coordinates of `transform` (markers of designs, optima).
    pub overlay: Vec<Series>,
}

impl MapPlot {
    /// A plot of `field` over `transform` with the scale of the field's own range.
    pub fn new(transform: PlotTransform, field: MapField) -> MapPlot {
        let (lo, hi) = field
            .values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let scale = if lo < hi {
            Axis::linear(lo, hi)
        } else if lo.is_finite() {
            Axis::linear(lo - 0.5, lo + 0.5)
        } else {
            Axis::linear(0.0, 1.0)
        };
        MapPlot {
            transform,
            field,
            scale,
            contours: 0,
            contour_color: Rgba::new(0.0, 0.0, 0.0, 0.55),
            missing_color: Rgba::new(0.6, 0.6, 0.6, 1.0),
            hatch_color: Rgba::new(1.0, 1.0, 1.0, 0.45),
            colorbar: None,
            frame: Some(MapFrame::default()),
            overlay: Vec::new(),
        }
    }

    /// The fraction of the colour scale of a value (clamped to [0, 1]); `None` without one.
    pub fn fraction(&self, v: f64) -> Option<f64> {
        if !v.is_finite() {
            return None;
        }
        self.scale.fraction(v).map(|f| f.clamp(0.0, 1.0))
    }

    fn target_ticks(&self) -> usize {
        self.frame.map_or(6, |f| f.target_ticks)
    }

    /// Ticks of the x axis with their pixel positions.
    pub fn x_ticks(&self) -> Vec<(Tick, f64)> {
        self.transform.x_ticks(self.target_ticks())
    }

    /// Ticks of the y axis with their pixel positions.
    pub fn y_ticks(&self) -> Vec<(Tick, f64)> {
        self.transform.y_ticks(self.target_ticks())
    }

    /// The colour bar's ticks with their pixel y positions.
    pub fn bar_ticks(&self) -> Vec<(Tick, f64)> {
        let Some(bar) = self.colorbar else {
            return Vec::new();
        };
        let tr = PlotTransform::new(Axis::linear(0.0, 1.0), self.scale, bar);
        ticks(&self.scale, self.target_ticks())
            .into_iter()
            .filter_map(|t| tr.y_to_pixel(t.value).map(|p| (t, p)))
            .collect()
    }

    /// The frame, tick marks and overlay as a plot in view pixels (its own transform is the
    /// identity on the viewport, so nothing outside the map's area is clipped away).
    fn decorations(&self, viewport: [u32; 2]) -> Plot {
        let (w, h) = (f64::from(viewport[0]), f64::from(viewport[1]));
        let pixels = PlotTransform::new(
            Axis::linear(0.0, w),
            Axis::linear(h, 0.0),
            PlotArea::new(0.0, 0.0, w, h),
        );
        let mut plot = Plot::new(pixels);
        if let Some(f) = self.frame {
            // lines on pixel centres: a one-pixel line stays one crisp pixel wide
            let snap = |v: f64| v.floor() + 0.5;
            let a = self.transform.area;
            let mut boxes = vec![a];
            boxes.extend(self.colorbar);
            for b in boxes {
                let (l, r, t, bt) = (snap(b.left), snap(b.right()), snap(b.top), snap(b.bottom()));
                plot.series.push(Series::line(
                    vec![[l, t], [r, t], [r, bt], [l, bt], [l, t]],
                    f.color,
                    f.width,
                ));
            }
            let len = f64::from(f.tick_length);
            let tick = |from: [f64; 2], to: [f64; 2]| {
                let (a, b) = ([snap(from[0]), snap(from[1])], [snap(to[0]), snap(to[1])]);
                Series::line(vec![a, b], f.color, f.width)
            };
            for (t, x) in self.x_ticks() {
                let l = if t.major { len } else { 0.5 * len };
                plot.series.push(tick([x, a.bottom()], [x, a.bottom() + l]));
            }
            for (t, y) in self.y_ticks() {
                let l = if t.major { len } else { 0.5 * len };
                plot.series.push(tick([a.left - l, y], [a.left, y]));
            }
            if let Some(bar) = self.colorbar {
                for (t, y) in self.bar_ticks() {
                    let l = if t.major { len } else { 0.5 * len };
                    plot.series
                        .push(tick([bar.right(), y], [bar.right() + l, y]));
                }
            }
        }
        let a = self.transform.area;
        for s in &self.overlay {
            let points = s
                .points
                .iter()
                .filter_map(|&p| self.transform.to_pixel(p))
                .filter(|p| {
                    p[0] >= a.left - 1.0
                        && p[0] <= a.right() + 1.0
                        && p[1] >= a.top - 1.0
                        && p[1] <= a.bottom() + 1.0
                })
                .collect();
            plot.series.push(Series {
                points,
                ..s.clone()
            });
        }
        plot
    }

    /// The texels: (fraction or −1, marks) per grid point, rows from y[0] up; the marks are
    /// bits, 1 hatched and 2 dimmed.
    fn texels(&self) -> Vec<[f32; 2]> {
        let f = &self.field;
        (0..f.nx * f.ny)
            .map(|k| {
                let t = f.values.get(k).and_then(|&v| self.fraction(v));
                let marked = f.marked.get(k).copied().unwrap_or(false);
                let shaded = f.shaded.get(k).copied().unwrap_or(false);
                let bits = u8::from(marked) | (u8::from(shaded) << 1);
                [t.map_or(-1.0, |t| t as f32), f32::from(bits)]
            })
            .collect()
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    viewport: [f32; 2],
    srgb_target: u32,
    levels: u32,
    map_min: [f32; 2],
    map_max: [f32; 2],
    bar_min: [f32; 2],
    bar_max: [f32; 2],
    grid: [u32; 2],
    line_width: f32,
    hatch_period: f32,
    contour: [f32; 4],
    missing: [f32; 4],
    hatch: [f32; 4],
    stops: [[f32; 4]; 9],
}

/// Most grid points on one side of a map texture.
pub const MAX_GRID: usize = 4096;

/// The map pipeline for one target format; shared by every [`MapView`].
#[derive(Debug)]
pub struct MapPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    srgb_target: bool,
}

impl MapPipeline {
    /// Builds the pipeline; errors surface in the caller's error scope (see `Renderer::new`).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader =
            super::shader_module(device, "map.wgsl", include_str!("../../shaders/map.wgsl"));
        let size = size_of::<Globals>() as u64;
        let layout =
            super::uniform_texture_layout(device, "map", size, wgpu::ShaderStages::FRAGMENT);
        let pipeline_layout = super::pipeline_layout(device, "map", &layout);
        let pipeline = super::screen_pipeline(
            device,
            "map",
            &shader,
            &pipeline_layout,
            ["vs_map", "fs_map"],
            format,
            None,
        );
        MapPipeline {
            pipeline,
            layout,
            srgb_target: format.is_srgb(),
        }
    }
}

/// GPU resources of one map view. `prepare` uploads, `paint` draws into a pass it does not own.
#[derive(Debug)]
pub struct MapView {
    globals: wgpu::Buffer,
    texture: Option<(wgpu::Texture, wgpu::BindGroup, [usize; 2])>,
    decorations: CurvesView,
    bar: bool,
}

impl MapView {
    pub fn new(device: &wgpu::Device, curves: &CurvePipeline) -> Self {
        MapView {
            globals: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("map globals"),
                size: size_of::<Globals>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            texture: None,
            decorations: CurvesView::new(device, curves),
            bar: false,
        }
    }

    /// Uploads the field and the decorations; `viewport` is the size in pixels of the viewport
    /// `paint` will run under.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pipelines: (&MapPipeline, &CurvePipeline),
        map: &MapPlot,
        viewport: [u32; 2],
    ) -> Result<(), RenderError> {
        let (pipeline, curves) = pipelines;
        let f = &map.field;
        if f.nx < 2 || f.ny < 2 || f.nx > MAX_GRID || f.ny > MAX_GRID {
            return Err(RenderError::Gpu(format!(
                "a map needs 2 to {MAX_GRID} grid points each way, not {}×{}",
                f.nx, f.ny
            )));
        }
        if f.values.len() != f.nx * f.ny {
            return Err(RenderError::Gpu(format!(
                "a {}×{} map has {} values",
                f.nx,
                f.ny,
                f.values.len()
            )));
        }
        let size = [f.nx, f.ny];
        if self.texture.as_ref().is_none_or(|t| t.2 != size) {
            let texture = super::texture_2d(
                device,
                "map field",
                [f.nx as u32, f.ny as u32],
                wgpu::TextureFormat::Rg32Float,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            );
            let view = texture.create_view(&Default::default());
            let bind_group =
                super::uniform_texture_group(device, &pipeline.layout, &self.globals, &view);
            self.texture = Some((texture, bind_group, size));
        }
        if let Some((texture, _, _)) = &self.texture {
            super::upload_2d(
                queue,
                texture,
                bytemuck::cast_slice(&map.texels()),
                (f.nx * 8) as u32,
            );
        }
        let a = map.transform.area;
        let pt = |x: f64, y: f64| [x as f32, y as f32];
        let (bar_min, bar_max) = match map.colorbar {
            Some(b) => (pt(b.left, b.top), pt(b.right(), b.bottom())),
            None => ([0.0; 2], [0.0; 2]),
        };
        self.bar = map.colorbar.is_some();
        let color = |c: Rgba| c.0;
        let stops = VIRIDIS.map(|s| [s[0], s[1], s[2], 255].map(|v| f32::from(v) / 255.0));
        let globals = Globals {
            viewport: [viewport[0].max(1) as f32, viewport[1].max(1) as f32],
            srgb_target: u32::from(pipeline.srgb_target),
            levels: map.contours.min(1000) as u32,
            map_min: pt(a.left, a.top),
            map_max: pt(a.right(), a.bottom()),
            bar_min,
            bar_max,
            grid: [f.nx as u32, f.ny as u32],
            line_width: 1.0,
            hatch_period: 6.0,
            contour: color(map.contour_color),
            missing: color(map.missing_color),
            hatch: color(map.hatch_color),
            stops,
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.decorations
            .prepare(device, queue, curves, &map.decorations(viewport), viewport);
        Ok(())
    }

    /// Records the draws; the caller owns the pass and has set the viewport (and scissor).
    pub fn paint(
        &self,
        pipelines: (&MapPipeline, &CurvePipeline),
        pass: &mut wgpu::RenderPass<'_>,
    ) {
        let (pipeline, curves) = pipelines;
        if let Some((_, bind_group, _)) = &self.texture {
            pass.set_pipeline(&pipeline.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.draw(0..6, 0..if self.bar { 2 } else { 1 });
        }
        self.decorations.paint(curves, pass);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_map_runs_through_its_stops() {
        assert_eq!(colormap(0.0), Rgba::from_srgba_u8([68, 1, 84, 255]));
        assert_eq!(colormap(1.0), Rgba::from_srgba_u8([253, 231, 37, 255]));
        assert_eq!(colormap(0.5), Rgba::from_srgba_u8([38, 130, 142, 255]));
        assert_eq!(colormap(-3.0), colormap(0.0));
        // luminance rises monotonically: the map reads in grey
        let lum = |c: Rgba| 0.2126 * c.0[0] + 0.7152 * c.0[1] + 0.0722 * c.0[2];
        let l: Vec<f32> = (0..=64)
            .map(|k| lum(colormap(f64::from(k) / 64.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn texels_carry_the_scale_fraction_and_the_mark() {
        let tr = PlotTransform::new(
            Axis::linear(0.0, 1.0),
            Axis::linear(0.0, 1.0),
            PlotArea::new(0.0, 0.0, 10.0, 10.0),
        );
        let mut m = MapPlot::new(
            tr,
            MapField {
                nx: 2,
                ny: 2,
                values: vec![1.0, 10.0, f64::NAN, 100.0],
                marked: vec![false, true, false, true],
                shaded: vec![false, false, true, true],
            },
        );
        m.scale = Axis::log10(1.0, 100.0);
        let t = m.texels();
        assert_eq!(t[0], [0.0, 0.0]);
        assert_eq!(t[1], [0.5, 1.0]);
        assert_eq!(t[2], [-1.0, 2.0]);
        assert_eq!(t[3], [1.0, 3.0]);
    }
}
