//! A representative frame for timing the renderer: four plotted curves of 2000 points, a
//! hysteresis loop and the schematic.

use crate::render::{
    Axis, Band, Frame, Gpu, GridStyle, LoopView, MarkerStyle, OffscreenRenderer, PixelRect, Plot,
    PlotArea, PlotTransform, RenderError, Rgba, SchematicState, Series, View, ViewContent,
};

const POINTS: usize = 2000;

/// The benchmark frame for a `width`×`height` target (1600×1000 is the reference size).
pub fn bench_scene(width: u32, height: u32) -> Frame {
    let w = width.max(4);
    let h = height.max(4);
    let left = PixelRect::new(0, 0, w * 5 / 8, h);
    let right_w = w - left.width;
    let loop_rect = PixelRect::new(left.width, 0, right_w, h / 2);
    let schem_rect = PixelRect::new(left.width, h / 2, right_w, h - h / 2);

    let area = |r: PixelRect| {
        PlotArea::new(
            40.0,
            10.0,
            f64::from(r.width).max(60.0) - 50.0,
            f64::from(r.height).max(60.0) - 40.0,
        )
    };
    let tr = PlotTransform::new(Axis::log10(0.1, 10.0), Axis::linear(0.0, 4.0), area(left));
    let colors = [
        Rgba::from_srgba_u8([31, 119, 180, 255]),
        Rgba::from_srgba_u8([255, 127, 14, 255]),
        Rgba::from_srgba_u8([44, 160, 44, 255]),
        Rgba::from_srgba_u8([214, 39, 40, 200]),
    ];
    let mut plot = Plot::new(tr);
    plot.background = Some(Rgba::WHITE);
    plot.grid = Some(GridStyle::default());
    plot.bands.push(Band {
        x0: 1.5,
        x1: 3.0,
        color: Rgba::new(1.0, 0.8, 0.2, 0.25),
    });
    for (k, &color) in colors.iter().enumerate() {
        let damping = 0.05 + 0.05 * k as f64;
        let pts: Vec<[f64; 2]> = (0..POINTS)
            .map(|i| {
                let x = 0.1 * 100f64.powf(i as f64 / (POINTS - 1) as f64);
                let r = 1.0 - x * x;
                let amp = 1.0 / (r * r + (2.0 * damping * x).powi(2)).sqrt();
                [x, amp.min(3.9)]
            })
            .collect();
        let mut s = if k == 3 {
            Series::dashed(pts, color, 2.0, 8.0, 5.0)
        } else {
            Series::line(pts, color, 2.0)
        };
        if k == 0 {
            s.markers = Some(MarkerStyle { radius: 3.0, color });
        }
        plot.series.push(s);
    }

    let loop_points: Vec<[f64; 2]> = (0..POINTS)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / POINTS as f64;
            let phi = t.cos();
            [phi, 0.8 * (t - 0.4).cos().clamp(-0.9, 0.9)]
        })
        .collect();
    let loop_view = LoopView {
        transform: PlotTransform::new(
            Axis::linear(-1.2, 1.2),
            Axis::linear(-1.2, 1.2),
            area(loop_rect),
        ),
        points: loop_points,
        ms: 0.9,
        color: Rgba::from_srgba_u8([31, 119, 180, 255]),
        width: 2.0,
        ms_color: Rgba::from_srgba_u8([120, 120, 120, 255]),
        grid: Some(GridStyle::default()),
        background: Some(Rgba::WHITE),
    };

    Frame {
        background: Rgba::from_srgba_u8([240, 240, 240, 255]),
        views: vec![
            View {
                rect: left,
                content: ViewContent::Plot(plot),
            },
            View {
                rect: loop_rect,
                content: ViewContent::Loop(loop_view),
            },
            View {
                rect: schem_rect,
                content: ViewContent::Schematic(SchematicState {
                    angles: [0.3, 0.8, 1.7],
                    friction_state: 1.0,
                    oil_shear: 0.6,
                    label_row: 0.0,
                }),
            },
        ],
    }
}

/// Sets up the benchmark frame offscreen; the closure renders one frame (uploading every curve
/// again, as an interactive frame would) and waits for the GPU to finish. No readback.
pub fn bench_frame(
    width: u32,
    height: u32,
) -> Result<impl FnMut() -> Result<(), RenderError>, RenderError> {
    let gpu = Gpu::new()?;
    let mut renderer = OffscreenRenderer::new(&gpu, wgpu::TextureFormat::Rgba8Unorm)?;
    let mut frame = bench_scene(width, height);
    let mut tick = 0u32;
    Ok(move || {
        // Turn the schematic a little each frame, as the animation does.
        tick = tick.wrapping_add(1);
        if let Some(View {
            content: ViewContent::Schematic(s),
            ..
        }) = frame.views.last_mut()
        {
            s.angles[1] = 0.8 + 0.01 * f64::from(tick);
        }
        renderer.render_only(&gpu, &frame, width, height)
    })
}
