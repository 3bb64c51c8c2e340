//! Offscreen rendering checks on whatever adapter is present (llvmpipe in CI): shaders validate,
//! curves light the pixels they should and nothing else, dashes have gaps, markers land where
//! placed, the schematic turns, PNGs round-trip, and a missing adapter is an error, not a panic.

use damper_explorer::render::{
    Area, Axis, Frame, Gpu, LoopView, OffscreenRenderer, PixelRect, Plot, PlotArea, PlotTransform,
    RenderError, Rgba, RgbaImage, SchematicState, Series, View, ViewContent, read_png,
    write_png_atomic,
};
use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

const W: u32 = 256;
const H: u32 = 160;
const BG: Rgba = Rgba::new(0.0, 0.0, 0.0, 1.0);
const RED: Rgba = Rgba::new(1.0, 0.0, 0.0, 1.0);

/// One device for the whole test binary; a missing adapter is a real failure here.
fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new().map_err(|e| e.to_string())) {
        Ok(g) => g,
        Err(e) => panic!(
            "no usable GPU adapter for the render tests ({e}); CI provides Mesa llvmpipe \
             (set WGPU_BACKEND=gl and install libegl-mesa0 / mesa-vulkan-drivers)"
        ),
    }
}

fn render(frame: &Frame, format: wgpu::TextureFormat) -> RgbaImage {
    let g = gpu();
    let mut r = OffscreenRenderer::new(g, format).unwrap();
    r.render(g, frame, W, H).unwrap()
}

fn single_view(content: ViewContent) -> Frame {
    Frame {
        background: BG,
        views: vec![View {
            rect: PixelRect::new(0, 0, W, H),
            content,
        }],
    }
}

fn plot_frame(plot: Plot) -> Frame {
    single_view(ViewContent::Plot(plot))
}

fn area() -> PlotArea {
    PlotArea::new(20.0, 10.0, 220.0, 130.0)
}

fn px(img: &RgbaImage, p: [f64; 2]) -> [u8; 4] {
    img.pixel(p[0].floor() as u32, p[1].floor() as u32)
        .unwrap_or_else(|| panic!("pixel {p:?} outside the image"))
}

fn is_red(c: [u8; 4]) -> bool {
    c[0] > 150 && c[1] < 60 && c[2] < 60
}

fn is_bg(c: [u8; 4]) -> bool {
    c == [0, 0, 0, 255]
}

#[test]
fn shaders_parse_and_validate() {
    // each as the renderer loads it: the shared colours before it
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let colour = std::fs::read_to_string(dir.join("colour.wgsl")).unwrap();
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "wgsl") {
            continue;
        }
        let own = std::fs::read_to_string(&path).unwrap();
        let src = match path.ends_with("colour.wgsl") {
            true => own,
            false => format!("{colour}\n{own}"),
        };
        let module = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        n += 1;
    }
    assert!(
        n >= 2,
        "expected curves.wgsl and schematic.wgsl, found {n} shaders"
    );
}

#[test]
fn sine_on_linear_axes_lights_its_pixels_only() {
    let tr = PlotTransform::new(
        Axis::linear(0.0, std::f64::consts::TAU),
        Axis::linear(-1.2, 1.2),
        area(),
    );
    let f = |x: f64| x.sin();
    let pts: Vec<[f64; 2]> = (0..=1000)
        .map(|i| {
            let x = std::f64::consts::TAU * f64::from(i) / 1000.0;
            [x, f(x)]
        })
        .collect();
    let mut plot = Plot::new(tr);
    plot.series.push(Series::line(pts, RED, 3.0));
    let img = render(&plot_frame(plot), wgpu::TextureFormat::Rgba8Unorm);
    for x in [0.3, 1.0, FRAC_PI_2, 2.5, 3.5, 3.0 * FRAC_PI_2, 5.9] {
        let p = tr.to_pixel([x, f(x)]).unwrap();
        assert!(
            is_red(px(&img, p)),
            "curve missing at x={x}: {:?}",
            px(&img, p)
        );
        // 15 px above and below the curve (sin has slope ≤ 1 in data, ≤ ~0.6 in pixels).
        for dy in [-15.0, 15.0] {
            let q = [p[0], p[1] + dy];
            assert!(
                is_bg(px(&img, q)),
                "stray pixel near x={x}, dy={dy}: {:?}",
                px(&img, q)
            );
        }
    }
    // Outside the plot area nothing is drawn.
    assert!(is_bg(img.pixel(5, 80).unwrap()));
    assert!(is_bg(img.pixel(250, 80).unwrap()));
}

#[test]
fn straight_line_on_log_axis() {
    // y = log10(x) is straight on a log x axis and bent on a linear one.
    let tr = PlotTransform::new(Axis::log10(1.0, 1000.0), Axis::linear(0.0, 3.0), area());
    let pts: Vec<[f64; 2]> = (0..=300)
        .map(|i| {
            let x = 10f64.powf(f64::from(i) / 100.0);
            [x, x.log10()]
        })
        .collect();
    let mut plot = Plot::new(tr);
    plot.series.push(Series::line(pts, RED, 3.0));
    let img = render(&plot_frame(plot), wgpu::TextureFormat::Rgba8Unorm);
    for x in [2.0, 10.0, 31.6, 100.0, 500.0] {
        let p = tr.to_pixel([x, x.log10()]).unwrap();
        assert!(is_red(px(&img, p)), "curve missing at x={x}");
        let off = [p[0], p[1] - 20.0];
        if off[1] > 12.0 {
            assert!(is_bg(px(&img, off)), "stray pixel above x={x}");
        }
    }
    // Where a linear x mapping would put x = 100, y = 2: background.
    let a = area();
    let lin = [
        a.left + a.width * (100.0 - 1.0) / 999.0,
        a.top + a.height / 3.0,
    ];
    assert!(is_bg(px(&img, lin)));
}

#[test]
fn non_finite_points_break_the_line() {
    let tr = PlotTransform::new(Axis::linear(0.0, 10.0), Axis::linear(0.0, 10.0), area());
    let mut pts: Vec<[f64; 2]> = (0..=10).map(|i| [f64::from(i), 5.0]).collect();
    pts[5][1] = f64::NAN;
    pts[8][0] = f64::INFINITY;
    let mut plot = Plot::new(tr);
    plot.series.push(Series::line(pts, RED, 3.0));
    let img = render(&plot_frame(plot), wgpu::TextureFormat::Rgba8Unorm);
    assert!(is_red(px(&img, tr.to_pixel([2.0, 5.0]).unwrap())));
    assert!(is_red(px(&img, tr.to_pixel([6.5, 5.0]).unwrap())));
    assert!(is_bg(px(&img, tr.to_pixel([5.0, 5.0]).unwrap())));
    assert!(is_bg(px(&img, tr.to_pixel([8.0, 5.0]).unwrap())));
}

#[test]
fn dashed_series_has_gaps() {
    let tr = PlotTransform::new(Axis::linear(0.0, 1.0), Axis::linear(0.0, 1.0), area());
    let mut plot = Plot::new(tr);
    plot.series.push(Series::dashed(
        vec![[0.0, 0.5], [0.5, 0.5], [1.0, 0.5]],
        RED,
        3.0,
        8.0,
        6.0,
    ));
    let img = render(&plot_frame(plot), wgpu::TextureFormat::Rgba8Unorm);
    let y = tr.y_to_pixel(0.5).unwrap().floor() as u32;
    let (mut on, mut off) = (0, 0);
    for x in 30..230 {
        let c = img.pixel(x, y).unwrap();
        if is_red(c) {
            on += 1;
        } else if is_bg(c) {
            off += 1;
        }
    }
    // 200 px at an 8/6 pattern: roughly 110 on and 80 off, less the one-pixel ramps.
    assert!(
        on > 80 && off > 50,
        "dash pattern missing: {on} lit, {off} background"
    );
}

#[test]
fn an_area_fills_between_its_curves_and_nowhere_else() {
    // between lo = 1 and hi = 1 + x on a log axis, then a vertical step to a flat top
    let tr = PlotTransform::new(Axis::linear(0.0, 10.0), Axis::log10(0.1, 100.0), area());
    let points = vec![
        [1.0, 1.0, 2.0],
        [5.0, 1.0, 6.0],
        [5.0, 1.0, 20.0],
        [9.0, 1.0, 20.0],
    ];
    let mut plot = Plot::new(tr);
    plot.areas.push(Area { points, color: RED });
    let img = render(&plot_frame(plot), wgpu::TextureFormat::Rgba8Unorm);
    let at = |x: f64, y: f64| px(&img, tr.to_pixel([x, y]).unwrap());
    for (x, inside, outside) in [
        (2.0, 1.5, 5.0),
        (3.0, 3.0, 0.5),
        (4.5, 4.0, 8.0),
        (6.0, 10.0, 40.0),
        (8.5, 1.3, 0.6),
    ] {
        assert!(is_red(at(x, inside)), "x = {x}: not filled at {inside}");
        assert!(is_bg(at(x, outside)), "x = {x}: filled at {outside}");
    }
    // left of the first point and right of the last: nothing
    assert!(is_bg(at(0.5, 1.5)));
    assert!(is_bg(at(9.5, 10.0)));
    // the columns abut: no seam inside (every pixel of a row across the area is red)
    let y = tr.y_to_pixel(1.5).unwrap();
    let (x0, x1) = (tr.x_to_pixel(1.2).unwrap(), tr.x_to_pixel(8.8).unwrap());
    for x in (x0.ceil() as u32)..(x1.floor() as u32) {
        assert_eq!(
            img.pixel(x, y as u32).unwrap(),
            [255, 0, 0, 255],
            "seam at x = {x}"
        );
    }
}

#[test]
fn markers_appear_where_placed() {
    let tr = PlotTransform::new(Axis::linear(0.0, 10.0), Axis::log10(0.1, 10.0), area());
    let pts = vec![[1.0, 0.2], [5.0, 1.0], [9.0, 7.0]];
    let mut plot = Plot::new(tr);
    plot.series.push(Series::markers(pts.clone(), RED, 4.0));
    let img = render(&plot_frame(plot), wgpu::TextureFormat::Rgba8Unorm);
    for p in pts {
        let c = tr.to_pixel(p).unwrap();
        assert!(is_red(px(&img, c)), "marker missing at {p:?}");
        assert!(is_red(px(&img, [c[0] + 2.5, c[1]])));
        assert!(
            is_bg(px(&img, [c[0] + 8.0, c[1]])),
            "marker too big at {p:?}"
        );
        assert!(is_bg(px(&img, [c[0], c[1] - 8.0])));
    }
}

#[test]
fn loop_view_draws_loop_and_ms_lines() {
    let tr = PlotTransform::new(Axis::linear(-1.5, 1.5), Axis::linear(-1.5, 1.5), area());
    let pts: Vec<[f64; 2]> = (0..400)
        .map(|i| {
            let t = std::f64::consts::TAU * f64::from(i) / 400.0;
            [t.cos(), 0.8 * t.sin()]
        })
        .collect();
    let lv = LoopView {
        transform: tr,
        points: pts,
        ms: 1.2,
        color: RED,
        width: 3.0,
        ms_color: Rgba::WHITE,
        grid: None,
        background: None,
    };
    let img = render(
        &single_view(ViewContent::Loop(lv)),
        wgpu::TextureFormat::Rgba8Unorm,
    );
    assert!(is_red(px(&img, tr.to_pixel([1.0, 0.0]).unwrap())));
    assert!(is_red(px(&img, tr.to_pixel([0.0, -0.8]).unwrap())));
    assert!(is_bg(px(&img, tr.to_pixel([0.0, 0.0]).unwrap())));
    for ms in [1.2, -1.2] {
        let y = tr.y_to_pixel(ms).unwrap().floor() as u32;
        let lit = (25..235)
            .filter(|&x| img.pixel(x, y).unwrap()[1] > 120)
            .count();
        assert!(lit > 60 && lit < 200, "±Ms line at {ms}: {lit} lit pixels");
    }
}

fn schematic(angles: [f64; 3]) -> RgbaImage {
    render(
        &single_view(ViewContent::Schematic(SchematicState {
            angles,
            friction_state: 1.0,
            oil_shear: 0.5,
            label_row: 0.0,
        })),
        wgpu::TextureFormat::Rgba8Unorm,
    )
}

#[test]
fn schematic_turns_where_a_body_turns() {
    let a = schematic([0.0, 0.0, 0.0]);
    let b = schematic([0.0, 0.7, 0.0]);
    for (x, y) in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1), (5, H / 2)] {
        assert_eq!(
            a.pixel(x, y),
            b.pixel(x, y),
            "background changed at ({x},{y})"
        );
        assert!(is_bg(a.pixel(x, y).unwrap()));
    }
    // Only body 2 turned: every changed pixel lies in its annulus (0.50..0.74 of the radius).
    let big_r = 0.46 * f64::from(W.min(H));
    let mut changed = 0;
    for y in 0..H {
        for x in 0..W {
            if a.pixel(x, y) != b.pixel(x, y) {
                changed += 1;
                let r = (f64::from(x) + 0.5 - f64::from(W) / 2.0)
                    .hypot(f64::from(y) + 0.5 - f64::from(H) / 2.0);
                assert!(
                    r > 0.50 * big_r - 1.0 && r < 0.74 * big_r + 1.0,
                    "pixel ({x},{y}) at r={r:.1} changed outside body 2"
                );
            }
        }
    }
    assert!(changed > 50, "turning body 2 changed only {changed} pixels");
    // The discs are drawn: the centre region of body 2 is not background.
    let c = a.pixel(W / 2 + (0.62 * big_r) as u32, H / 2).unwrap();
    assert!(!is_bg(c));
}

#[test]
fn srgb_and_unorm_targets_agree() {
    let tr = PlotTransform::new(Axis::linear(0.0, 1.0), Axis::linear(0.0, 1.0), area());
    let mut plot = Plot::new(tr);
    plot.background = Some(Rgba::from_srgba_u8([200, 120, 40, 255]));
    plot.series.push(Series::line(
        vec![[0.0, 0.5], [1.0, 0.5]],
        Rgba::from_srgba_u8([30, 90, 220, 255]),
        5.0,
    ));
    let frame = Frame {
        background: Rgba::from_srgba_u8([128, 64, 32, 255]),
        ..plot_frame(plot)
    };
    let unorm = render(&frame, wgpu::TextureFormat::Rgba8Unorm);
    let y = tr.y_to_pixel(0.5).unwrap();
    let probes = [[5.0, 5.0], [100.0, 30.0], [100.0, y]];
    let expect = [[128, 64, 32, 255], [200, 120, 40, 255], [30, 90, 220, 255]];
    for format in [
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Bgra8Unorm,
        wgpu::TextureFormat::Bgra8UnormSrgb,
    ] {
        let other = render(&frame, format);
        for (p, e) in probes.iter().zip(expect) {
            for (img, name) in [(&unorm, "Rgba8Unorm"), (&other, "other")] {
                let c = px(img, *p);
                let close = c.iter().zip(e).all(|(a, b)| a.abs_diff(b) <= 2);
                assert!(
                    close,
                    "{format:?} vs {name}: {c:?} at {p:?}, expected {e:?}"
                );
            }
        }
    }
}

#[test]
fn two_views_keep_their_own_buffers() {
    let tr = PlotTransform::new(
        Axis::linear(0.0, 1.0),
        Axis::linear(0.0, 1.0),
        PlotArea::new(0.0, 0.0, 128.0, 160.0),
    );
    let green = Rgba::new(0.0, 1.0, 0.0, 1.0);
    let mut left = Plot::new(tr);
    left.series
        .push(Series::line(vec![[0.0, 0.25], [1.0, 0.25]], RED, 3.0));
    let mut right = Plot::new(tr);
    right
        .series
        .push(Series::line(vec![[0.0, 0.75], [1.0, 0.75]], green, 3.0));
    let frame = Frame {
        background: BG,
        views: vec![
            View {
                rect: PixelRect::new(0, 0, 128, H),
                content: ViewContent::Plot(left),
            },
            View {
                rect: PixelRect::new(128, 0, 128, H),
                content: ViewContent::Plot(right),
            },
        ],
    };
    let img = render(&frame, wgpu::TextureFormat::Rgba8Unorm);
    assert!(is_red(img.pixel(60, 120).unwrap()));
    assert!(is_bg(img.pixel(60, 40).unwrap()));
    let g = img.pixel(190, 40).unwrap();
    assert!(g[1] > 150 && g[0] < 60, "right view missing: {g:?}");
    assert!(is_bg(img.pixel(190, 120).unwrap()));
}

#[test]
fn png_round_trip() {
    let img = schematic([0.1, 0.2, 0.3]);
    let dir = std::env::temp_dir().join(format!("damper-render-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("schematic.png");
    write_png_atomic(&path, &img).unwrap();
    let back = read_png(&path).unwrap();
    assert_eq!((back.width, back.height), (W, H));
    assert!(back == img, "pixels differ after the PNG round trip");
    // No temporary file left beside it.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_view_rect_is_an_error() {
    let mut frame = single_view(ViewContent::Schematic(SchematicState::default()));
    frame.views[0].rect = PixelRect::new(200, 0, 100, 50);
    let g = gpu();
    let mut r = OffscreenRenderer::new(g, wgpu::TextureFormat::Rgba8Unorm).unwrap();
    let err = r.render(g, &frame, W, H).unwrap_err();
    assert!(matches!(err, RenderError::ViewOutside(..)), "{err}");
    assert!(matches!(
        r.render(g, &frame, 0, H),
        Err(RenderError::InvalidSize { .. })
    ));
}

#[test]
fn no_adapter_is_a_clear_error() {
    match Gpu::with_backends(wgpu::Backends::empty()) {
        Err(e @ RenderError::NoAdapter { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("no GPU adapter"), "unclear message: {msg}");
        }
        Err(e) => panic!("expected NoAdapter, got {e}"),
        Ok(g) => panic!(
            "an adapter came back from an empty backend set: {}",
            g.describe()
        ),
    }
}

/// Where the benchmark frame's time goes, part by part (medians in ms):
/// `cargo test --release --test render profile_bench_frame_parts -- --ignored --nocapture`
/// (the whole frame's median is `bench --only render_frame_1600x1000`).
#[test]
#[ignore = "a profile, not a check: it prints each part's median and asserts nothing"]
fn profile_bench_frame_parts() {
    use damper_explorer::render::LineStyle;
    let g = gpu();
    let (w, h) = (1600, 1000);
    let mut r = OffscreenRenderer::new(g, wgpu::TextureFormat::Rgba8Unorm).unwrap();
    let mut med = |f: &Frame| {
        r.render_only(g, f, w, h).unwrap();
        let mut t: Vec<f64> = (0..25)
            .map(|_| {
                let s = std::time::Instant::now();
                r.render_only(g, f, w, h).unwrap();
                s.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let full = damper_explorer::bench::scene::bench_scene(w, h);
    println!("full frame        {:6.2}", med(&full));
    let only = |views: Vec<View>| Frame {
        background: full.background,
        views,
    };
    println!("clear only        {:6.2}", med(&only(vec![])));
    for (i, name) in ["plot", "loop", "schematic"].iter().enumerate() {
        println!("{name:<18}{:6.2}", med(&only(vec![full.views[i].clone()])));
    }
    let ViewContent::Plot(p) = &full.views[0].content else {
        panic!("first view is the plot")
    };
    let rect = full.views[0].rect;
    let renderer =
        damper_explorer::render::Renderer::new(&g.device, wgpu::TextureFormat::Rgba8Unorm).unwrap();
    let mut cv = damper_explorer::render::CurvesView::new(&g.device, &renderer.curves);
    let t = std::time::Instant::now();
    cv.prepare(
        &g.device,
        &g.queue,
        &renderer.curves,
        p,
        [rect.width, rect.height],
    );
    println!(
        "plot primitives drawn: {} (first prepare, buffers included: {:.2} ms)",
        cv.instance_count(),
        t.elapsed().as_secs_f64() * 1e3
    );
    let plot = |edit: &dyn Fn(&mut Plot)| {
        let mut q = p.clone();
        edit(&mut q);
        only(vec![View {
            rect,
            content: ViewContent::Plot(q),
        }])
    };
    let bare = |q: &mut Plot| {
        q.background = None;
        q.grid = None;
        q.bands.clear();
    };
    type Edit<'a> = &'a dyn Fn(&mut Plot);
    let parts: [(&str, Edit); 5] = [
        ("plot background", &|q| {
            q.series.clear();
            q.grid = None;
            q.bands.clear();
        }),
        ("  + grid, band", &|q| q.series.clear()),
        ("plot lines", &|q| {
            bare(q);
            q.series.iter_mut().for_each(|s| s.markers = None);
        }),
        ("plot lines w=0.01", &|q| {
            bare(q);
            q.series.iter_mut().for_each(|s| {
                s.markers = None;
                s.line = Some(LineStyle::Solid { width: 0.01 });
            });
        }),
        ("plot markers", &|q| {
            bare(q);
            q.series.iter_mut().for_each(|s| s.line = None);
        }),
    ];
    for (name, edit) in parts {
        println!("{name:<18}{:6.2}", med(&plot(edit)));
    }
}

/// The least and largest value of the piecewise-linear signal `s` over [ta, tb], by a plain
/// scan: what the GPU's per-column reduction must give.
fn envelope(s: &[(f64, f64)], ta: f64, tb: f64) -> Option<(f64, f64)> {
    let at = |t: f64| {
        let i = s.partition_point(|p| p.0 < t);
        (i > 0 && i < s.len()).then(|| {
            let (a, b) = (s[i - 1], s[i]);
            a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
        })
    };
    let inside = s.iter().filter(|p| p.0 >= ta && p.0 <= tb).map(|p| p.1);
    let vals: Vec<f64> = inside.chain(at(ta)).chain(at(tb)).collect();
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo <= hi).then_some((lo, hi))
}

/// Renders `samples` as a signal over times `x` and values −1…1 in [`area`]; for each column of
/// the area, its lit rows (top, bottom) against those its envelope puts there; the columns
/// drawn.
fn check_signal(samples: &[(f64, f64)], x: (f64, f64)) -> usize {
    use damper_explorer::render::{SignalBuilder, SignalPlot};
    let mut b = SignalBuilder::new(samples.len());
    for &(t, v) in samples {
        b.push(t, v);
    }
    let a = area();
    let plot = Plot::new(PlotTransform::new(
        Axis::linear(x.0, x.1),
        Axis::linear(-1.0, 1.0),
        a,
    ));
    let img = render(
        &single_view(ViewContent::Signal(SignalPlot {
            plot,
            signal: std::sync::Arc::new(b.finish()),
            color: RED,
        })),
        wgpu::TextureFormat::Rgba8Unorm,
    );
    let y_px = |v: f64| a.top + (1.0 - v) / 2.0 * a.height;
    let dt = (x.1 - x.0) / a.width;
    let mut drawn = 0;
    for px in 0..W {
        let lit: Vec<u32> = (0..H)
            .filter(|&y| is_red(img.pixel(px, y).unwrap()))
            .collect();
        let col = f64::from(px) - a.left;
        if !(0.0..a.width).contains(&col) {
            assert!(
                lit.is_empty(),
                "column {px} is outside the area but lit: {lit:?}"
            );
            continue;
        }
        let ta = x.0 + col * dt;
        let Some((lo, hi)) = envelope(samples, ta, ta + dt) else {
            assert!(
                lit.is_empty(),
                "column {px} has no signal but is lit: {lit:?}"
            );
            continue;
        };
        let (top, bottom) = (*lit.first().unwrap_or(&0), *lit.last().unwrap_or(&0));
        assert!(
            !lit.is_empty()
                && (f64::from(top) - y_px(hi)).abs() <= 1.5
                && (f64::from(bottom) + 1.0 - y_px(lo)).abs() <= 1.5,
            "column {px} ({ta:.4}…{:.4}): lit rows {top}…{bottom}, the envelope {lo:.4}…{hi:.4} \
             puts them at {:.1}…{:.1}",
            ta + dt,
            y_px(hi),
            y_px(lo)
        );
        drawn += 1;
    }
    drawn
}

/// A chirp of 300 000 samples over 30 s with one sample spiking to 0.95.
fn chirp() -> Vec<(f64, f64)> {
    let n = 300_000;
    (0..n)
        .map(|i| {
            let t = 30.0 * i as f64 / (n - 1) as f64;
            let v = if i == 123_457 {
                0.95
            } else {
                (0.3 + 0.2 * t / 30.0) * (std::f64::consts::TAU * 7.0 * t * t / 30.0).sin()
            };
            (t, v)
        })
        .collect()
}

#[test]
fn a_long_signal_draws_each_columns_min_and_max_and_keeps_a_one_sample_spike() {
    let s = chirp();
    assert_eq!(check_signal(&s, (0.0, 30.0)), 220);
    // the spike is drawn in its column (a stride of 1 364 samples a column would miss it)
    assert!(envelope(&s, 12.34, 12.35).unwrap().1 > 0.9);
}

#[test]
fn a_signal_zoomed_in_between_its_samples_is_drawn_as_its_line() {
    // 0.01 s across 220 columns: about half a sample a column
    assert_eq!(check_signal(&chirp(), (10.0, 10.01)), 220);
    // and a window reaching past both ends of the signal draws only where it has samples
    // (0.1…0.2 s, 22 of the 220 columns)
    let drawn = check_signal(&chirp()[1000..2000], (-0.5, 0.5));
    assert!((21..=23).contains(&drawn), "{drawn} columns drawn");
}

fn section(friction_state: f32) -> RgbaImage {
    render(
        &single_view(ViewContent::Section(SchematicState {
            friction_state,
            label_row: 24.0,
            ..SchematicState::default()
        })),
        wgpu::TextureFormat::Rgba8Unorm,
    )
}

/// Pixels for which `hue` holds.
fn count(img: &RgbaImage, hue: impl Fn([u8; 4]) -> bool) -> usize {
    (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .filter(|&(x, y)| hue(img.pixel(x, y).unwrap()))
        .count()
}

fn greenish(p: [u8; 4]) -> bool {
    p[1] > p[0].saturating_add(50) && p[1] > p[2].saturating_add(50)
}

fn reddish(p: [u8; 4]) -> bool {
    p[0] > p[1].saturating_add(100) && p[0] > p[2].saturating_add(100)
}

#[test]
fn the_side_section_draws_offscreen_with_the_interface_coloured_by_its_state() {
    // the explorer's section view through the same painter as every offscreen view
    let stuck = section(0.0);
    let slipping = section(2.0);
    let drawn = count(&stuck, |p| !is_bg(p));
    // the damper in the middle, the rows of labels (drawn by egui) left free above and below
    let all = (W * H) as usize;
    assert!(
        drawn > all / 25 && drawn < all / 2,
        "{drawn} of {all} pixels drawn"
    );
    // the interface in the legend's colours: stuck green, gross slip red
    let (green, red) = (count(&stuck, greenish), count(&stuck, reddish));
    assert!(
        green > 8 && red == 0,
        "stuck: {green} green, {red} red pixels"
    );
    let (green, red) = (count(&slipping, greenish), count(&slipping, reddish));
    assert!(
        red > 8 && green == 0,
        "slipping: {green} green, {red} red pixels"
    );
}
