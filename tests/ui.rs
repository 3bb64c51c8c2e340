//! The explorer's UI driven headlessly through egui_kittest, rendered by wgpu on llvmpipe.

use damper_explorer::app::headless::{Rendering, Window};
use damper_explorer::app::state::AppState;
use damper_explorer::app::views::PALETTE;
use damper_explorer::app::{Explorer, ExplorerApp};
use damper_explorer::model::DamperParams;
use damper_explorer::model::grid::Curve;
use damper_explorer::render::RgbaImage;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};

fn harness(state: AppState) -> Harness<'static, ExplorerApp> {
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .wgpu()
        .build_eframe(move |cc| {
            ExplorerApp::new(cc, Explorer::new(state, None)).expect("our pipelines build")
        })
}

/// Animation off, so frames are reproducible and `run` settles.
fn still() -> AppState {
    AppState {
        animate: false,
        ..AppState::default()
    }
}

/// `damper-explorer render ARGS --out OUT`, which must succeed; the PNG it wrote.
fn render_cli(args: &[&str], out: &std::path::Path) -> RgbaImage {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_damper-explorer"))
        .arg("render")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    damper_explorer::render::read_png(out).unwrap()
}

/// Pixels within 30 levels of colour `c` in the columns left of `columns`.
fn pixels_of(img: &RgbaImage, c: [u8; 4], columns: u32) -> usize {
    (0..img.height)
        .flat_map(|y| (0..columns.min(img.width)).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.pixel(x, y).unwrap();
            (0..3).all(|i| p[i].abs_diff(c[i]) < 30)
        })
        .count()
}

/// γ and value of a1's largest interior maximum: the resonance.
fn a1_peak(c: &Curve) -> (f64, f64) {
    let top: Vec<(f64, f64)> = c
        .points
        .iter()
        .map(|p| {
            (
                p.gamma,
                p.solutions.iter().map(|s| s.a1).fold(0.0, f64::max),
            )
        })
        .collect();
    top.windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1)
        .map(|w| w[1])
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a resonance peak")
}

#[test]
fn starts_on_the_papers_data() {
    let mut h = harness(still());
    h.run();
    let e = &h.state().explorer;
    assert_eq!(e.state.params, DamperParams::default());
    assert_eq!(e.curves.len(), 1);
    assert!(e.solve_error.is_none());
    assert_eq!(e.curves[0].points.len(), 500);
    // under eframe too, our pipeline draws egui's triangles of the window's layer
    assert!(e.ui_meshes.as_ref().is_some_and(|m| m.batches() >= 2));
}

#[test]
fn dragging_the_pressure_slider_moves_the_resonance() {
    let mut h = harness(still());
    h.run();
    let (g0, a0) = a1_peak(&h.state().explorer.curves[0]);
    let p0 = h.state().explorer.state.params.p;
    let r = h.get_by_role_and_label(Role::Slider, "p").rect();
    let start = r.center();
    h.drag_at(start);
    h.run();
    for dx in [10.0, 20.0, 30.0] {
        h.hover_at(start + egui::vec2(dx, 0.0));
        h.run();
    }
    h.drop_at(start + egui::vec2(30.0, 0.0));
    h.run();
    let e = &h.state().explorer;
    assert!(
        e.state.params.p > p0,
        "the drag did not raise p ({} → {})",
        p0,
        e.state.params.p
    );
    let (g1, a1) = a1_peak(&e.curves[0]);
    // the paper: a higher pressure lowers the resonance and moves it right
    assert!(g1 > g0, "peak γ {g0} → {g1}");
    assert!(a1 < a0, "peak a1 {a0} → {a1}");
}

#[test]
fn the_fig3_preset_gives_three_curves() {
    let mut h = harness(still());
    h.run();
    h.get_by_label("preset").click();
    h.run();
    h.get_by_label("Fig. 3: unit pressure p").click();
    h.run();
    let e = &h.state().explorer;
    assert_eq!(e.curves.len(), 3);
    let p: Vec<f64> = e.curves.iter().map(|c| c.params.p).collect();
    assert_eq!(p, [0.8e5, 1.2e5, 1.5e5]);
}

#[test]
fn default_view_snapshot() {
    let mut h = harness(still());
    h.run();
    // goldens made on llvmpipe; a small tolerance absorbs rasteriser differences
    h.snapshot_options(
        "default_view",
        &SnapshotOptions::new()
            .threshold(2.0)
            .max_failed_pixels(2000),
    );
}

#[test]
fn a_broken_state_file_is_reported_and_kept() {
    let dir = std::env::temp_dir().join(format!("damper-ui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.toml");
    std::fs::write(&path, "params = \"broken\"").unwrap();
    // SAFETY: the only test in this binary that reads the variable
    unsafe { std::env::set_var("DAMPER_EXPLORER_STATE", &path) };
    let mut e = Explorer::restored();
    assert_eq!(e.state.params, DamperParams::default());
    e.state.params.c = 1.3;
    e.save_now();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "params = \"broken\"",
        "the user's file was overwritten"
    );
    // the session is kept beside it
    let beside = AppState::load(&dir.join("state.recovered.toml")).unwrap();
    assert_eq!(beside.params.c, 1.3);
    // a good file is restored
    let good = AppState {
        params: DamperParams {
            c: 1.7,
            ..Default::default()
        },
        ..AppState::default()
    };
    good.save(&path).unwrap();
    assert_eq!(Explorer::restored().state.params.c, 1.7);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tiny_and_resized_windows_do_not_panic() {
    let mut h = harness(still());
    h.run();
    for (w, hgt) in [
        (2.0, 2.0),
        (40.0, 25.0),
        (3000.0, 180.0),
        (300.0, 2000.0),
        (1400.0, 900.0),
    ] {
        h.set_size(egui::vec2(w, hgt));
        h.run();
        h.render().expect("renders at every size");
    }
    assert!(h.state().explorer.solve_error.is_none());
}

#[test]
fn render_writes_a_png_of_the_requested_size_showing_the_curves() {
    let dir = std::env::temp_dir().join(format!("damper-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("explorer.png");
    let img = render_cli(
        &["--preset", "fig3", "--width", "900", "--height", "560"],
        &out,
    );
    assert_eq!((img.width, img.height), (900, 560));
    // each of the three curves' colours is on the picture
    for c in &PALETTE[..3] {
        let n = pixels_of(&img, *c, img.width);
        assert!(n > 200, "colour {c:?}: {n} pixels");
    }
    let plot = dir.join("plot.png");
    let img = render_cli(&["--plot-only", "--width", "640", "--height", "400"], &plot);
    assert_eq!((img.width, img.height), (640, 400));
    // the curve reaches into the left quarter, where the explorer would have its panel
    let left_blue = pixels_of(&img, PALETTE[0], 160);
    assert!(
        left_blue > 50,
        "{left_blue} pixels of the curve on the left"
    );
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_damper-explorer"))
        .args(["render", "--width", "0", "--out"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_plot_alone_fills_the_picture() {
    use damper_explorer::app::headless::{Picture, render};
    let gpu = damper_explorer::render::Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
    let mut state = still();
    state.apply_preset("fig3").unwrap();
    let (w, h) = (900, 560);
    // pixels of the first curve's colour in the left quarter, where the explorer has its panel
    let left_blue = |picture| {
        let img = render(&gpu, &state, w, h, picture).unwrap();
        assert_eq!((img.width, img.height), (w, h));
        pixels_of(&img, PALETTE[0], w / 4)
    };
    let (plot, explorer) = (left_blue(Picture::Plot), left_blue(Picture::Explorer));
    assert!(
        plot > 100 && explorer < plot / 10,
        "plot {plot}, explorer {explorer}"
    );
}

#[test]
fn values_outside_a_sliders_range_are_kept() {
    // valid for the model, beyond the slider's range (p up to 10 × 10⁵ N/m², M0 up to 2000 N m)
    let params = DamperParams {
        p: 5e6,
        m0: 5000.0,
        ..Default::default()
    };
    let mut h = harness(AppState { params, ..still() });
    h.run();
    let e = &h.state().explorer;
    assert_eq!(e.state.params.p, 5e6);
    assert_eq!(e.state.params.m0, 5000.0);
    assert_eq!(e.curves[0].params.p, 5e6);
}

#[test]
fn validation_marks_the_first_curve_of_a_family() {
    let mut state = still();
    state.apply_preset("fig3").unwrap();
    state.gamma_points = 40;
    let mut h = harness(state);
    h.run();
    h.get_by_label("Validate").click();
    // step, not run: the worker's progress keeps asking for frames until it is done
    for _ in 0..600 {
        h.step();
        if h.state().explorer.validated.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let e = &h.state().explorer;
    let shown = e
        .validation_shown()
        .expect("the validation's points are on the plot");
    assert_eq!(shown.len(), 40);
    assert!(shown.iter().all(|r| r.converged));
    assert_eq!(e.validated.as_ref().unwrap().0, e.curves[0].params);
}

#[test]
fn an_input_error_clears_when_the_inputs_are_mended() {
    let mut e = Explorer::new(still(), None);
    assert!(e.solve_error.is_none());
    e.state.gamma_points = 0;
    e.solve_if_needed();
    assert!(
        e.solve_error
            .as_deref()
            .is_some_and(|m| m.contains("points"))
    );
    assert_eq!(e.curves[0].points.len(), 500, "the last good curves stay");
    e.state.gamma_points = 500;
    e.solve_if_needed();
    assert!(e.solve_error.is_none());
}

/// egui's own triangles of the panels are drawn by our pipeline (`app::mesh`), not egui-wgpu's:
/// the picture must be the one egui-wgpu draws, also after new glyphs enter the font atlas and
/// at a fractional display scale (clip rects must round to the same pixels).
#[test]
fn our_pipeline_draws_egui_s_triangles_as_egui_wgpu_does() {
    let gpu = damper_explorer::render::Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
    let (width, height) = (1200, 800);
    let window = |ppp| {
        let mut w = Window::new(&gpu, still(), width, height, Rendering::Predictable).unwrap();
        w.set_pixels_per_point(ppp);
        w
    };
    let cases: [(&[Option<&str>], f32); 2] = [(&[None, Some("fig5")], 1.0), (&[Some("fig3")], 1.5)];
    for (presets, ppp) in cases {
        let (mut ours, mut theirs) = (window(ppp), window(ppp));
        theirs.explorer.ui_meshes = None;
        let mut versions = Vec::new();
        for preset in presets {
            for w in [&mut ours, &mut theirs] {
                if let Some(p) = preset {
                    w.explorer.state.apply_preset(p).unwrap();
                }
                for _ in 0..3 {
                    w.frame(&gpu).unwrap();
                }
            }
            let meshes = ours.explorer.ui_meshes.as_ref().unwrap();
            assert!(meshes.batches() >= 2, "the panels' shapes were taken over");
            versions.push(meshes.atlas_copies());
            let (a, b) = (ours.image(&gpu).unwrap(), theirs.image(&gpu).unwrap());
            // the status line shows the solve's own time, which differs between the two
            let status_top = height - (30.0 * ppp) as u32;
            let mut differ = 0;
            let mut sum = 0u64;
            for y in 0..status_top {
                for x in 0..width {
                    let (p, q) = (a.pixel(x, y).unwrap(), b.pixel(x, y).unwrap());
                    let d = (0..3).map(|k| p[k].abs_diff(q[k])).max().unwrap();
                    sum += u64::from(d);
                    differ += usize::from(d > 8);
                }
            }
            let mean = sum as f64 / f64::from(width * status_top);
            assert!(
                differ <= 10 && mean < 0.05,
                "{preset:?} at {ppp}: {differ} pixels differ by more than 8 levels, mean {mean}"
            );
        }
        assert!(
            versions.windows(2).all(|v| v[1] > v[0]),
            "each preset's legend brought new glyphs: {versions:?}"
        );
    }
}

#[test]
fn png_export_renders_on_a_thread_and_writes_the_file() {
    let dir = std::env::temp_dir().join(format!("damper-explorer-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = harness(still());
    h.run();
    h.state_mut().explorer.file_path = dir.join("shot").display().to_string();
    h.state_mut().explorer.png_size = [320, 200];
    h.get_by_role_and_label(Role::Button, "PNG").click();
    h.step();
    let status =
        |h: &Harness<'_, ExplorerApp>| h.state().explorer.status().unwrap_or("").to_owned();
    assert!(status(&h).starts_with("writing"), "{}", status(&h));
    for _ in 0..500 {
        h.step();
        if status(&h).starts_with("wrote") {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(status(&h).starts_with("wrote"), "{}", status(&h));
    let img = damper_explorer::render::read_png(&dir.join("shot.png")).unwrap();
    assert_eq!((img.width, img.height), (320, 200));
    std::fs::remove_dir_all(&dir).unwrap();
}
