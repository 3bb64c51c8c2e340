//! One protocol for every view, whoever owns the pass: a [`Painter`] is made for what a view
//! shows ([`ViewRef`]), `prepare` uploads into its own buffers (and records any work that must
//! run before the pass), `paint` only records draws into a pass whose viewport the caller set.
//! The offscreen [`FrameRenderer`](super::FrameRenderer) and the explorer's egui callbacks
//! (`app::gpu`) both draw through it, so both offer the same views. (The Design view's map in
//! the window also keeps the map drawn once as a picture, `app::design_gpu`: redrawing the map
//! every frame costs a software rasteriser too much.)

use super::{
    CurvesView, LoopView, MapPlot, MapView, Plot, RenderError, Renderer, SchematicState,
    SchematicView, SectionView, SignalPlot, SignalView,
};

/// What a view shows, borrowed from whoever holds it.
#[derive(Clone, Copy, Debug)]
pub enum ViewRef<'a> {
    Plot(&'a Plot),
    /// The hysteresis loop (drawn as a plot of its own).
    Loop(&'a LoopView),
    /// The damper's front view.
    Schematic(&'a SchematicState),
    /// The damper's side section.
    Section(&'a SchematicState),
    Map(&'a MapPlot),
    /// A long time signal, reduced a pixel column at a time on the GPU before the pass.
    Signal(&'a SignalPlot),
}

/// The GPU buffers of one view, kept between frames.
#[derive(Debug)]
pub enum Painter {
    Curves(CurvesView),
    Schematic(SchematicView),
    Section(SectionView),
    Map(Box<MapView>),
    Signal(Box<SignalView>),
}

impl Painter {
    /// The buffers for a view showing `v`.
    pub fn new(device: &wgpu::Device, r: &Renderer, v: ViewRef) -> Painter {
        match v {
            ViewRef::Plot(_) | ViewRef::Loop(_) => {
                Painter::Curves(CurvesView::new(device, &r.curves))
            }
            ViewRef::Schematic(_) => Painter::Schematic(SchematicView::new(device, &r.schematic)),
            ViewRef::Section(_) => {
                Painter::Section(SectionView::new(device, r.schematic.section()))
            }
            ViewRef::Map(_) => Painter::Map(Box::new(MapView::new(device, &r.curves))),
            ViewRef::Signal(_) => Painter::Signal(Box::new(SignalView::new(device, &r.curves))),
        }
    }

    /// Whether these buffers can show `v` (else a new painter is made for it).
    pub fn fits(&self, v: ViewRef) -> bool {
        matches!(
            (self, v),
            (Painter::Curves(_), ViewRef::Plot(_) | ViewRef::Loop(_))
                | (Painter::Schematic(_), ViewRef::Schematic(_))
                | (Painter::Section(_), ViewRef::Section(_))
                | (Painter::Map(_), ViewRef::Map(_))
                | (Painter::Signal(_), ViewRef::Signal(_))
        )
    }

    /// Uploads `v` for a viewport of `viewport` pixels; the signal's reduction is recorded into
    /// `encoder`, before the pass that paints.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        r: &Renderer,
        v: ViewRef,
        viewport: [u32; 2],
    ) -> Result<(), RenderError> {
        match (self, v) {
            (Painter::Curves(p), ViewRef::Plot(plot)) => {
                p.prepare(device, queue, &r.curves, plot, viewport)
            }
            (Painter::Curves(p), ViewRef::Loop(lv)) => {
                p.prepare(device, queue, &r.curves, &lv.to_plot(), viewport)
            }
            (Painter::Schematic(p), ViewRef::Schematic(s)) => {
                p.prepare(queue, &r.schematic, s, viewport)
            }
            (Painter::Section(p), ViewRef::Section(s)) => {
                p.prepare(queue, r.schematic.section(), s, viewport)
            }
            (Painter::Map(p), ViewRef::Map(m)) => {
                p.prepare(device, queue, (&r.map, &r.curves), m, viewport)?
            }
            (Painter::Signal(p), ViewRef::Signal(s)) => {
                p.prepare(device, queue, encoder, (&r.signal, &r.curves), s, viewport)?
            }
            _ => {
                return Err(RenderError::Gpu(
                    "a view's buffers do not fit what it shows".into(),
                ));
            }
        }
        Ok(())
    }

    /// Records the draws into `pass`, whose viewport (and scissor) the caller has set.
    pub fn paint(&self, r: &Renderer, pass: &mut wgpu::RenderPass<'_>) {
        match self {
            Painter::Curves(p) => p.paint(&r.curves, pass),
            Painter::Schematic(p) => p.paint(&r.schematic, pass),
            Painter::Section(p) => p.paint(r.schematic.section(), pass),
            Painter::Map(p) => p.paint((&r.map, &r.curves), pass),
            Painter::Signal(p) => p.paint((&r.signal, &r.curves), pass),
        }
    }
}
