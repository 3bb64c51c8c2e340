//! The explorer's UI driven headlessly through egui_kittest, rendered by wgpu on llvmpipe.

use damper_explorer::app::state::AppState;
use damper_explorer::app::views::PALETTE;
use damper_explorer::app::{Explorer, ExplorerApp};
use damper_explorer::model::DamperParams;
use damper_explorer::model::grid::Curve;
use damper_explorer::numerics::control::Control;
use damper_explorer::render::RgbaImage;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};

fn harness(state: AppState) -> Harness<'static, ExplorerApp> {
    harness_at(state, egui::vec2(1400.0, 900.0), false)
}

/// The explorer on `state` in a window of `size`, presenting from the first frame where asked
/// (as `--present` does).
fn harness_at(state: AppState, size: egui::Vec2, present: bool) -> Harness<'static, ExplorerApp> {
    Harness::builder()
        .with_size(size)
        .wgpu()
        .build_eframe(move |cc| {
            let mut app =
                ExplorerApp::new(cc, Explorer::new(state, None)).expect("our pipelines build");
            if present {
                app.explorer.set_presenting(&cc.egui_ctx, true);
            }
            app
        })
}

/// Frames until the worker's solve (multi-harmonic balance, the default) has arrived, then until
/// the UI is still.
fn settle(h: &mut Harness<'static, ExplorerApp>) {
    wait_for_solve(h);
    h.run();
}

/// Frames until the worker's solve of the current inputs has arrived.
fn wait_for_solve(h: &mut Harness<'static, ExplorerApp>) {
    let t = std::time::Instant::now();
    loop {
        h.step();
        if h.state().explorer.settled() {
            break;
        }
        assert!(t.elapsed().as_secs() < 60, "the solve never arrived");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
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
    amp_peak(c, |s| s.a1).expect("a resonance peak")
}

/// γ and value of an amplitude's largest interior maximum (written here, not the plot's).
fn amp_peak(
    c: &Curve,
    amp: fn(&damper_explorer::model::steady::SteadyState) -> f64,
) -> Option<(f64, f64)> {
    let top: Vec<(f64, f64)> = c
        .points
        .iter()
        .map(|p| (p.gamma, p.solutions.iter().map(amp).fold(0.0, f64::max)))
        .collect();
    top.windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1)
        .map(|w| w[1])
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

#[test]
fn starts_on_the_papers_data() {
    let mut h = harness(still());
    settle(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.state.params, DamperParams::default());
    assert_eq!(e.curves().len(), 1);
    assert!(e.solve_error().is_none());
    assert_eq!(e.curves()[0].points.len(), 500);
    // under eframe too, our pipeline draws egui's triangles of the window's layer
    #[cfg(feature = "own-ui-meshes")]
    assert!(e.ui_meshes.as_ref().is_some_and(|m| m.batches() >= 2));
}

#[test]
fn dragging_the_pressure_slider_moves_the_resonance() {
    let mut h = harness(still());
    settle(&mut h);
    let (g0, a0) = a1_peak(&h.state().explorer.curves()[0]);
    let p0 = h.state().explorer.state.params.p;
    let r = h.get_by_role_and_label(Role::Slider, "p").rect();
    let start = r.center();
    // while it is dragged the worker keeps previewing
    h.drag_at(start);
    h.run_steps(3);
    for dx in [10.0, 20.0, 30.0] {
        h.hover_at(start + egui::vec2(dx, 0.0));
        h.run_steps(3);
    }
    h.drop_at(start + egui::vec2(30.0, 0.0));
    settle(&mut h);
    let e = &h.state().explorer;
    assert!(
        e.state.params.p > p0,
        "the drag did not raise p ({} → {})",
        p0,
        e.state.params.p
    );
    let (g1, a1) = a1_peak(&e.curves()[0]);
    // the paper: a higher pressure lowers the resonance and moves it right
    assert!(g1 > g0, "peak γ {g0} → {g1}");
    assert!(a1 < a0, "peak a1 {a0} → {a1}");
}

#[test]
fn a_shift_drag_moves_a_slider_a_tenth_as_far() {
    use damper_explorer::app::panel::{FINE_DRAG, rail_fraction};
    use damper_explorer::model::Key;
    let sc = Key::P.ui();
    let moved = |shift: bool| {
        let mut h = harness(still());
        settle(&mut h);
        let p0 = h.state().explorer.state.params.p;
        if shift {
            h.event(egui::Event::ModifiersChanged(egui::Modifiers::SHIFT));
        }
        drag_slider(&mut h, "p", 30.0);
        let p1 = h.state().explorer.state.params.p;
        rail_fraction(&sc, p1 * sc.factor) - rail_fraction(&sc, p0 * sc.factor)
    };
    let (plain, fine) = (moved(false), moved(true));
    assert!(
        plain > 0.1,
        "a plain drag of 30 points moved {plain} of the rail"
    );
    let ratio = fine / plain;
    assert!(
        (0.5 * FINE_DRAG..2.0 * FINE_DRAG).contains(&ratio),
        "Shift-drag {fine}, plain {plain} of the rail"
    );
}

#[test]
fn the_fig3_preset_gives_three_curves() {
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_label("preset").click();
    settle(&mut h);
    h.get_by_label("Fig. 3: unit pressure p").click();
    settle(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.curves().len(), 3);
    let p: Vec<f64> = e.curves().iter().map(|c| c.params.p).collect();
    assert_eq!(p, [0.8e5, 1.2e5, 1.5e5]);
}

#[test]
fn default_view_snapshot() {
    let mut h = harness(still());
    settle(&mut h);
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
    settle(&mut h);
    for (w, hgt) in [
        (2.0, 2.0),
        (40.0, 25.0),
        (3000.0, 180.0),
        (300.0, 2000.0),
        (1400.0, 900.0),
    ] {
        h.set_size(egui::vec2(w, hgt));
        settle(&mut h);
        h.render().expect("renders at every size");
    }
    assert!(h.state().explorer.solve_error().is_none());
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
fn an_exported_picture_keeps_the_pinned_curves() {
    use damper_explorer::app::headless::{Picture, render, render_with};
    let gpu = damper_explorer::render::Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
    let state = still();
    // the design pinned before p was halved: its curves lie elsewhere
    let mut before = Explorer::offscreen(AppState {
        params: DamperParams {
            p: 0.3e5,
            ..Default::default()
        },
        ..still()
    });
    before.solve_if_needed();
    let (w, h) = (700, 420);
    let plain = render(&gpu, &state, w, h, Picture::Plot).unwrap();
    let pinned = render_with(
        &gpu,
        &state,
        damper_explorer::app::headless::Scene {
            pinned: before.curves().to_vec(),
            design: None,
            runup: None,
            orders: None,
            progress: None,
        },
        w,
        h,
        Picture::Plot,
    )
    .unwrap();
    let changed = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (a, b) = (plain.pixel(x, y).unwrap(), pinned.pixel(x, y).unwrap());
            (0..3).any(|i| a[i].abs_diff(b[i]) > 40)
        })
        .count();
    assert!(changed > 500, "{changed} pixels differ");
}

#[test]
fn the_toolbar_stays_in_place_as_its_buttons_change() {
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), false);
    settle(&mut h);
    let at = |h: &Harness<'static, ExplorerApp>| {
        h.get_by_role_and_label(Role::Button, "Copy link").rect()
    };
    let first = at(&h);
    // one row at 1280 points: the toolbar's last button on the first one's line
    let dark = h.get_by_label("dark").rect();
    assert!(
        (first.center().y - dark.center().y).abs() < 4.0,
        "{first:?} {dark:?}"
    );
    h.get_by_label("Pin").click();
    h.run_steps(2);
    assert_eq!(at(&h), first, "Pin → Unpin moved the toolbar");
    h.get_by_label("Validate").click();
    h.run_steps(2);
    assert!(h.state().explorer.validation_running());
    assert_eq!(at(&h), first, "the validation's progress moved the toolbar");
    h.get_by_label("Cancel").click();
    h.run_steps(2);
}

/// The panel's fields keep their places as the frequency unit changes (the range's fields and
/// the unit's name change their widths).
#[test]
fn the_panel_stays_in_place_as_the_units_change() {
    use damper_explorer::format::units::XUnit;
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), false);
    settle(&mut h);
    let field = |h: &Harness<'static, ExplorerApp>, prefix: &str| {
        h.get_by(|n| {
            n.role() == Role::SpinButton && n.value().is_some_and(|v| v.starts_with(prefix))
        })
        .rect()
    };
    let places =
        |h: &Harness<'static, ExplorerApp>| ["to ", "points ", "order "].map(|p| (p, field(h, p)));
    let first = places(&h);
    for unit in [XUnit::Hz, XUnit::Rpm, XUnit::Gamma] {
        h.state_mut().explorer.state.x_unit = unit;
        h.run_steps(3);
        assert_eq!(places(&h), first, "in {unit:?}");
    }
}

/// Presenting at 1280 × 720 the legend stays one row: its note is cut short (the whole in its
/// tooltip) rather than wrapped onto a second row that pushes the lower row down.
#[test]
fn presenting_at_1280_the_legend_stays_one_row() {
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), false);
    settle(&mut h);
    let ctx = h.ctx.clone();
    h.state_mut().explorer.set_presenting(&ctx, true);
    // presenting animates: frames, not `run`
    let t = std::time::Instant::now();
    h.run_steps(3);
    while !h.state().explorer.settled() {
        h.step();
        assert!(t.elapsed() < std::time::Duration::from_secs(60));
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    h.run_steps(3);
    let entry = h.get_by_label_contains("multi-harmonic").rect();
    let note = h.get_by_label_contains("dashed: unstable").rect();
    assert!(
        (note.center().y - entry.center().y).abs() < 4.0 && note.left() > entry.right(),
        "entry {entry:?}, note {note:?}"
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
    settle(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.state.params.p, 5e6);
    assert_eq!(e.state.params.m0, 5000.0);
    assert_eq!(e.curves()[0].params.p, 5e6);
}

#[test]
fn validation_marks_the_first_curve_of_a_family() {
    let mut state = still();
    state.apply_preset("fig3").unwrap();
    state.gamma_points = 40;
    let mut h = harness(state);
    settle(&mut h);
    h.get_by_label("Validate").click();
    // step, not run: the worker's progress keeps asking for frames until it is done
    for _ in 0..600 {
        h.step();
        if h.state().explorer.validator.validated.is_some() {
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
    assert_eq!(
        e.validator.validated.as_ref().unwrap().0,
        e.curves()[0].params
    );
}

#[test]
fn an_input_error_clears_when_the_inputs_are_mended() {
    // solving in the call, so the curves are there at once
    let mut e = Explorer::offscreen(still());
    assert!(e.solve_error().is_none());
    e.state.gamma_points = 0;
    e.solve_if_needed();
    assert!(e.solve_error().is_some_and(|m| m.contains("points")));
    assert_eq!(e.curves()[0].points.len(), 500, "the last good curves stay");
    e.state.gamma_points = 500;
    e.solve_if_needed();
    assert!(e.solve_error().is_none());
}

/// egui's own triangles of the panels are drawn by our pipeline (`app::mesh`), not egui-wgpu's:
/// the picture must be the one egui-wgpu draws, also after new glyphs enter the font atlas and
/// at a fractional display scale (clip rects must round to the same pixels).
#[cfg(feature = "own-ui-meshes")]
#[test]
fn our_pipeline_draws_egui_s_triangles_as_egui_wgpu_does() {
    use damper_explorer::app::headless::{Rendering, Window};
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
    settle(&mut h);
    h.state_mut().explorer.exporter.file_path = dir.join("shot").display().to_string();
    h.state_mut().explorer.exporter.png_size = [320, 200];
    h.get_by_role_and_label(Role::Button, "Export").click();
    h.run_steps(2);
    let item = format!("PNG ({})", dir.join("shot.png").display());
    h.get_by_role_and_label(Role::Button, &item).click();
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

/// A file written under a relative name is reported with its folder: "wrote damper.csv" did not
/// say where.
#[test]
fn the_status_names_the_folder_a_file_was_written_to() {
    let rel = format!("target/ui-rel-export-{}", std::process::id());
    std::fs::create_dir_all(&rel).unwrap();
    let mut h = harness(still());
    settle(&mut h);
    h.state_mut().explorer.exporter.file_path = format!("{rel}/damper");
    h.get_by_role_and_label(Role::Button, "Export").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, &format!("CSV ({rel}/damper.csv)"))
        .click();
    h.run_steps(2);
    let status = h.state().explorer.status().unwrap_or("").to_owned();
    let folder = std::fs::canonicalize(&rel).unwrap();
    assert!(
        status.starts_with("wrote") && status.contains(&folder.display().to_string()),
        "{status}"
    );
    std::fs::remove_dir_all(&rel).unwrap();
}

/// Drags the slider labelled `label` by `dx` points in several moves (one user gesture).
fn drag_slider(h: &mut Harness<'static, ExplorerApp>, label: &str, dx: f32) {
    let start = h.get_by_role_and_label(Role::Slider, label).rect().center();
    // a few frames a move: while it is dragged the worker keeps previewing
    h.drag_at(start);
    h.run_steps(3);
    for k in 1..=3 {
        h.hover_at(start + egui::vec2(dx * k as f32 / 3.0, 0.0));
        h.run_steps(3);
    }
    h.drop_at(start + egui::vec2(dx, 0.0));
    settle(h);
}

/// The interior local maximum with the largest value among the plot's points of `color`.
fn plot_peak(
    plot: &damper_explorer::render::Plot,
    color: damper_explorer::render::Rgba,
) -> [f64; 2] {
    plot.series
        .iter()
        .filter(|s| s.color == color && s.line.is_some())
        .flat_map(|s| {
            s.points
                .windows(3)
                .filter(|w| w[1][1] > w[0][1] && w[1][1] >= w[2][1])
                .map(|w| w[1])
                .collect::<Vec<_>>()
        })
        .max_by(|a, b| a[1].total_cmp(&b[1]))
        .expect("a peak on the plot")
}

#[test]
fn the_rpm_axis_of_order_two_puts_the_resonance_at_the_speed_the_model_predicts() {
    use damper_explorer::app::resonance::curve_colors;
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_label("x axis").click();
    settle(&mut h);
    h.get_by_label("rpm (engine order)").click();
    settle(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.state.x_unit, damper_explorer::format::units::XUnit::Rpm);
    assert_eq!(e.state.order, 2.0);
    // the model: ω = γ ω0, and order 2 excites ω at the engine speed ω/2 rad/s = 60 ω/(2π·2) rpm
    let omega0 = DamperParams::default().derived().unwrap().omega0;
    let (gamma, a1) = a1_peak(&e.curves()[0]);
    let predicted = 60.0 * gamma * omega0 / (2.0 * std::f64::consts::PI * 2.0);
    let a1_color = curve_colors(0, false).1;
    let plot = e.resonance_plot().expect("the plot was drawn");
    let [rpm, peak] = plot_peak(&plot, a1_color);
    assert!(
        (rpm / predicted - 1.0).abs() < 1e-9,
        "peak at {rpm} rpm, model {predicted}"
    );
    assert!((peak - a1).abs() < 1e-12);
    // the axis spans the γ range in rpm
    let top = 60.0 * 5.0 * omega0 / (4.0 * std::f64::consts::PI);
    assert!((plot.transform.x.max / top - 1.0).abs() < 1e-9);
    // order 4: the same resonance at half the speed
    h.state_mut().explorer.state.order = 4.0;
    settle(&mut h);
    let plot = h.state().explorer.resonance_plot().unwrap();
    let [rpm4, _] = plot_peak(&plot, a1_color);
    assert!((rpm4 / (predicted / 2.0) - 1.0).abs() < 1e-9, "{rpm4}");
}

#[test]
fn a_pinned_curve_stays_through_a_slider_change() {
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_label("Pin").click();
    settle(&mut h);
    drag_slider(&mut h, "p", 24.0);
    let e = &h.state().explorer;
    assert!(e.state.params.p > 0.6e5, "the drag moved p");
    assert_eq!(e.pins.curves().len(), 1);
    assert_eq!(e.pins.curves()[0].params, DamperParams::default());
    assert_eq!(e.curves()[0].params.p, e.state.params.p);
    // the plot draws the pinned curve's points, as solved before the change
    let plot = e.resonance_plot().unwrap();
    let pinned_a2: Vec<[f64; 2]> = e.pins.curves()[0]
        .points
        .iter()
        .map(|p| [p.gamma, p.solutions[0].a2])
        .collect();
    assert!(
        plot.series.iter().any(|s| s.points == pinned_a2),
        "no series with the pinned a2"
    );
    // named by what differs from the current design
    h.get_by_label_contains("pinned: p = 0.60 × 10⁵ N/m²");
    // the compare tab: p's change, and both designs' peaks
    h.get_by_label("compare").click();
    settle(&mut h);
    let p_now = h.state().explorer.state.params.p;
    let dp = format!("{:+.1} %", 100.0 * (p_now - 0.6e5) / 0.6e5);
    h.get_by_label(&dp);
    h.get_by_label("peak a1");
    let peak = a1_peak(&h.state().explorer.curves()[0]).1;
    let pinned_peak = a1_peak(&h.state().explorer.pins.curves()[0]).1;
    h.get_by_label(&format!(
        "{:+.1} %",
        100.0 * (peak - pinned_peak) / pinned_peak
    ));
    // unpinned, it is gone
    h.get_by_label("Unpin").click();
    settle(&mut h);
    assert!(h.state().explorer.pins.is_empty());
    assert!(h.query_by_label_contains("pinned: p =").is_none());
}

#[test]
fn undo_restores_the_exact_parameter_set_and_a_drag_is_one_step() {
    let mut h = harness(still());
    settle(&mut h);
    let paper = h.state().explorer.state.params;
    drag_slider(&mut h, "p", 30.0);
    let after_p = h.state().explorer.state.params;
    assert!(after_p.p != paper.p);
    drag_slider(&mut h, "μ", -25.0);
    let after_mu = h.state().explorer.state.params;
    assert!(after_mu.mu != paper.mu);
    let ctrl = egui::Modifiers::COMMAND;
    h.key_press_modifiers(ctrl, egui::Key::Z);
    settle(&mut h);
    assert_eq!(
        h.state().explorer.state.params,
        after_p,
        "one undo, one drag"
    );
    h.key_press_modifiers(ctrl, egui::Key::Z);
    settle(&mut h);
    assert_eq!(h.state().explorer.state.params, paper);
    assert_eq!(h.state().explorer.curves()[0].params, paper, "re-solved");
    // redo with Ctrl+Shift+Z, then the button
    h.key_press_modifiers(ctrl | egui::Modifiers::SHIFT, egui::Key::Z);
    settle(&mut h);
    assert_eq!(h.state().explorer.state.params, after_p);
    h.get_by_label("Redo").click();
    settle(&mut h);
    assert_eq!(h.state().explorer.state.params, after_mu);
    h.get_by_label("Undo").click();
    settle(&mut h);
    assert_eq!(h.state().explorer.state.params, after_p);
}

#[test]
fn the_question_mark_opens_the_shortcut_sheet() {
    let mut h = harness(still());
    settle(&mut h);
    assert!(h.query_by_label("Keyboard shortcuts").is_none());
    h.key_press(egui::Key::Questionmark);
    settle(&mut h);
    h.get_by_label("Keyboard shortcuts");
    h.get_by_label("undo the last change of the design");
    h.key_press(egui::Key::Escape);
    settle(&mut h);
    assert!(h.query_by_label("Keyboard shortcuts").is_none());
    h.key_press(egui::Key::F1);
    settle(&mut h);
    h.get_by_label("Keyboard shortcuts");
}

/// A tour step as the file gives it.
struct TourStep {
    /// The paper's data with the step's `set` and variants.
    params: DamperParams,
    family: Option<(String, Vec<f64>)>,
    gamma: Option<f64>,
    raw: toml::Value,
}

fn tour_step(i: usize) -> TourStep {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/tour.toml")).unwrap();
    let file: toml::Value = toml::from_str(&text).unwrap();
    let step = file["step"][i].clone();
    let mut p = DamperParams::default();
    if let Some(set) = step.get("set").and_then(|s| s.as_table()) {
        for (k, v) in set {
            let v = v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
            p.apply_assignment(&format!("{k}={v}")).unwrap();
        }
    }
    if let Some(b) = step.get("backbone").and_then(|b| b.as_str()) {
        p.backbone = b.parse().unwrap();
    }
    if let Some(c) = step.get("coupling").and_then(|c| c.as_str()) {
        p.coupling = c.parse().unwrap();
    }
    let family = step.get("family").map(|f| {
        let values = f["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap())
            .collect();
        (f["key"].as_str().unwrap().to_string(), values)
    });
    TourStep {
        params: p,
        family,
        gamma: step.get("gamma").and_then(|g| g.as_float()),
        raw: step,
    }
}

#[test]
fn the_arrow_advances_the_tour_and_sets_the_steps_parameters() {
    let mut h = harness(still());
    settle(&mut h);
    h.key_press(egui::Key::F11);
    h.step();
    assert_eq!(h.state().explorer.presenting().map(|p| p.index), Some(0));
    // step 2 fans out a family: the values move smoothly from the current one
    for _ in 0..2 {
        h.key_press(egui::Key::ArrowRight);
        h.step();
    }
    let TourStep {
        family, raw: step, ..
    } = tour_step(2);
    let (key, values) = family.expect("step 3 of the tour is a family");
    h.step();
    let mid: Vec<f64> = h
        .state()
        .explorer
        .state
        .family
        .as_ref()
        .unwrap()
        .values
        .clone();
    assert_eq!(h.state().explorer.state.family.as_ref().unwrap().key, key);
    assert!(
        mid.iter().zip(&values).any(|(m, v)| m != v),
        "{mid:?} jumped to {values:?}"
    );
    let seconds = step["seconds"].as_float().unwrap();
    // kittest's frames are 0.25 s apart
    for _ in 0..((seconds / 0.25) as usize + 2) {
        h.step();
    }
    // previews while it moved; the full answer comes from the worker once it stops
    wait_for_solve(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.presenting().map(|p| p.index), Some(2));
    assert_eq!(e.state.family.as_ref().unwrap().values, values);
    assert_eq!(e.curves().len(), values.len());
    // the panel is folded to the step's sliders, and the caption is the step's
    let sliders: Vec<&str> = step["sliders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k.as_str().unwrap())
        .collect();
    assert_eq!(sliders, ["mu"]);
    h.get_by_role_and_label(Role::Slider, "μ");
    assert!(h.query_by_role_and_label(Role::Slider, "C").is_none());
    h.get_by_label(step["title"].as_str().unwrap());
    // the gross-slip step sets parameters and a backbone: → until there
    let TourStep {
        params,
        gamma,
        raw: step,
        ..
    } = tour_step(6);
    for _ in 0..4 {
        h.key_press(egui::Key::ArrowRight);
        h.step();
    }
    let seconds = step["seconds"].as_float().unwrap();
    for _ in 0..((seconds / 0.25) as usize + 2) {
        h.step();
    }
    wait_for_solve(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.presenting().map(|p| p.index), Some(6));
    assert_eq!(e.state.params, params);
    assert_eq!(e.state.family, None);
    assert_eq!(Some(e.state.selected_gamma), gamma);
    assert_eq!(e.curves()[0].params, params);
    // ← goes back, Esc leaves
    h.key_press(egui::Key::ArrowLeft);
    h.step();
    assert_eq!(h.state().explorer.presenting().map(|p| p.index), Some(5));
    h.key_press(egui::Key::Escape);
    h.step();
    assert!(h.state().explorer.presenting().is_none());
}

#[test]
fn the_pressure_tooltip_shows_the_papers_value_as_written() {
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "p").hover();
    settle(&mut h);
    h.get_by_label_contains("paper value 0.60 × 10⁵ N/m²");
    assert!(h.query_by_label_contains("0.6000000000000001").is_none());
}

#[test]
fn the_claims_are_reachable_at_the_default_size() {
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_label("The paper's claims").click();
    settle(&mut h);
    let claims = h.state().explorer.claims().to_vec();
    assert!(claims.len() >= 4);
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1400.0, 900.0));
    for c in &claims {
        let node = h.get_by_label(c.text);
        node.scroll_to_me();
        settle(&mut h);
        let r = h.get_by_label(c.text).rect();
        assert!(screen.contains_rect(r), "'{}' at {r:?}", c.text);
    }
}

#[test]
fn energy_readouts_use_one_unit_style() {
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_label("energy: discs");
    h.get_by_label("energy: oil");
    let values: Vec<String> = h
        .get_all_by_label_contains(" per cycle, ")
        .map(|n| {
            use egui_kittest::kittest::NodeT;
            let n = n.accesskit_node();
            n.label().or(n.value()).unwrap_or_default()
        })
        .collect();
    assert_eq!(values.len(), 2, "{values:?}");
    for v in &values {
        assert!(!v.contains("e-") && !v.contains("e+"), "{v}");
        assert!(v.contains("J per cycle, ") && v.ends_with('W'), "{v}");
        // three significant digits on both: "577 µJ", "0.753 W" or "753 mW"
        for part in v.split(", ") {
            let num: String = part
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '-')
                .collect();
            let digits = num.chars().filter(char::is_ascii_digit).collect::<String>();
            assert_eq!(digits.trim_start_matches('0').len(), 3, "{part}");
        }
    }
}

/// The harness's picture.
fn rendered(h: &mut Harness<'static, ExplorerApp>) -> RgbaImage {
    let img = h.render().unwrap();
    RgbaImage {
        width: img.width(),
        height: img.height(),
        pixels: img.into_raw(),
    }
}

/// Pixels of `img` within `tol` levels of `c` in the 5×5 block around `at`.
fn near_color(img: &RgbaImage, at: [f32; 2], c: [f32; 3], tol: u8) -> usize {
    let want = c.map(|v| (v * 255.0).round() as u8);
    let (cx, cy) = (at[0].round() as i64, at[1].round() as i64);
    let mut n = 0;
    for y in cy - 2..=cy + 2 {
        for x in cx - 2..=cx + 2 {
            if let Some(p) = img
                .pixel(x.max(0) as u32, y.max(0) as u32)
                .filter(|_| x >= 0 && y >= 0)
            {
                n += usize::from((0..3).all(|k| p[k].abs_diff(want[k]) <= tol));
            }
        }
    }
    n
}

/// Mean row of the bright index mark in column `x` above the axis, in the section's picture.
fn index_mark_row(img: &RgbaImage, x: f32, top: f32, axis: f32) -> f64 {
    let rows: Vec<u32> = (top.max(0.0) as u32..axis as u32)
        .filter(|&y| {
            img.pixel(x.round() as u32, y)
                .is_some_and(|p| p[0] > 235 && p[1] > 225 && p[2] > 190)
        })
        .collect();
    assert!(!rows.is_empty(), "no index mark in column {x}");
    rows.iter().map(|&y| f64::from(y)).sum::<f64>() / rows.len() as f64
}

#[test]
fn the_section_s_labels_stay_apart_at_common_window_sizes() {
    use damper_explorer::render::section::LABELS;
    for (w, h) in [(1280.0, 720.0), (1366.0, 768.0), (1920.0, 1080.0)] {
        for present in [false, true] {
            let mut hs = harness_at(still(), egui::vec2(w, h), present);
            // presenting animates: frames, not a still UI
            wait_for_solve(&mut hs);
            hs.run_steps(3);
            let section = hs
                .state()
                .explorer
                .section_rect()
                .unwrap_or_else(|| panic!("no section at {w} × {h} (presenting: {present})"));
            // the drawing keeps a size that shows its parts
            let frame = hs
                .state()
                .explorer
                .section_frame(hs.ctx.pixels_per_point())
                .unwrap();
            assert!(
                frame.radius >= 40.0,
                "the section is drawn {} pixels high at {w} × {h} (presenting: {present})",
                2.0 * frame.radius
            );
            let rects: Vec<(&str, egui::Rect)> = LABELS
                .iter()
                .map(|l| (l.text, hs.get_by_label(l.text).rect()))
                .collect();
            for (i, (a, ra)) in rects.iter().enumerate() {
                assert!(
                    section.expand(2.0).contains_rect(*ra),
                    "'{a}' {ra:?} leaves the section {section:?} at {w} × {h}"
                );
                for (b, rb) in &rects[i + 1..] {
                    assert!(
                        !ra.shrink(0.5).intersects(rb.shrink(0.5)),
                        "'{a}' {ra:?} and '{b}' {rb:?} overlap at {w} × {h} (presenting: {present})"
                    );
                }
            }
        }
    }
}

#[test]
fn the_section_draws_its_labelled_parts_where_the_layout_puts_them_and_the_disc_turns() {
    use damper_explorer::render::section::{self, LABELS, Part, SectionFrame};
    let mut h = harness(still());
    settle(&mut h);
    let rect = h
        .state()
        .explorer
        .section_rect()
        .expect("the section is shown");
    // the harness draws one pixel a point
    let frame: SectionFrame = h.state().explorer.section_frame(1.0).unwrap();
    let at = |p: [f32; 2]| [rect.min.x + p[0], rect.min.y + p[1]];
    let img = rendered(&mut h);
    for l in &LABELS {
        // the label is the widget the layout places, and the part is drawn where it points
        let label = h.get_by_label(l.text).rect().center();
        let want = at(frame.label_pos(l));
        assert!(
            (label.x - want[0]).abs() < 2.0 && (label.y - want[1]).abs() < 2.0,
            "'{}' at {label:?}, the layout says {want:?}",
            l.text
        );
        let anchor = at(frame.anchor(l));
        match l.part {
            // coloured by the state: not the plunger around it
            Part::Oil => assert!(
                near_color(&img, anchor, section::color(Part::Plunger), 40) < 5,
                "the oil at {anchor:?} looks like the plunger"
            ),
            part => {
                // a spring's wire is two pixels wide, crossing the block
                let least = if part == Part::Springs { 5 } else { 13 };
                let n = near_color(&img, anchor, section::color(part), 40);
                assert!(n >= least, "'{}' at {anchor:?}: {n} of 25 pixels", l.text);
            }
        }
    }
    // two instants: the discs' index mark moves against the plunger's
    let disc_x = at(frame.to_px(0.6575, 0.0))[0];
    let plunger_x = at(frame.to_px(0.30, 0.0))[0];
    let top = at(frame.to_px(0.0, 1.0))[1];
    let axis = at(frame.to_px(0.0, 0.0))[1];
    let mut rows = Vec::new();
    for theta in [0.0, std::f64::consts::FRAC_PI_2] {
        h.state_mut().explorer.set_phase(theta);
        settle(&mut h);
        let img = rendered(&mut h);
        rows.push((
            index_mark_row(&img, disc_x, top, axis),
            index_mark_row(&img, plunger_x, top, axis),
        ));
    }
    let (a, b) = (rows[0].0 - rows[0].1, rows[1].0 - rows[1].1);
    assert!(
        (a - b).abs() > 4.0,
        "the disc did not turn against the plunger: {rows:?}"
    );
    assert!(
        (rows[0].1 - rows[1].1).abs() < 1.0,
        "the section turns with the plunger: {rows:?}"
    );
    // the front view is the other tab
    h.get_by_label("front view").click();
    settle(&mut h);
    assert!(h.state().explorer.section_rect().is_none());
    assert!(h.query_by_label("2 friction discs").is_none());
}

#[test]
fn the_keyboard_and_the_wheel_step_the_sliders_and_a_pasted_link_opens() {
    use damper_explorer::model::Key;
    let mut h = harness(still());
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "p").focus();
    settle(&mut h);
    // End: the rail's end (10 × 10⁵ N/m²); PageDown: a tenth of the (log) rail back
    h.key_press(egui::Key::End);
    settle(&mut h);
    let sc = Key::P.ui();
    assert_eq!(h.state().explorer.state.params.p, sc.max / sc.factor);
    h.key_press(egui::Key::PageDown);
    settle(&mut h);
    let want = sc.max / sc.factor * (sc.min / sc.max).powf(0.1);
    let p = h.state().explorer.state.params.p;
    assert!((p / want - 1.0).abs() < 1e-9, "{p} vs {want}");
    h.key_press(egui::Key::Home);
    settle(&mut h);
    assert_eq!(h.state().explorer.state.params.p, sc.min / sc.factor);
    // Tab goes to the next slider, μ, past the value field and the reset button
    h.key_press(egui::Key::Tab);
    settle(&mut h);
    assert!(h.get_by_role_and_label(Role::Slider, "μ").is_focused());
    // the wheel over C steps it, without scrolling the panel
    let c0 = h.state().explorer.state.params.c;
    let at = h.get_by_role_and_label(Role::Slider, "C").rect().center();
    h.hover_at(at);
    h.run_steps(3);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, 1.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: egui::Modifiers::NONE,
    });
    // the hover tooltip keeps asking for frames: step, not run
    h.run_steps(3);
    let c1 = h.state().explorer.state.params.c;
    assert!(c1 > c0, "the wheel did not step C: {c0} → {c1}");
    assert_eq!(
        h.get_by_role_and_label(Role::Slider, "C").rect().center(),
        at
    );
    // Ctrl+V over the window opens a link; a broken one is refused and changes nothing
    let link = damper_explorer::app::link::encode(&AppState {
        params: DamperParams {
            mu: 0.33,
            ..DamperParams::default()
        },
        ..still()
    });
    h.state_mut().explorer.state.params.p = 0.6e5;
    settle(&mut h);
    h.event(egui::Event::Paste(link));
    settle(&mut h);
    assert_eq!(
        h.state().explorer.state.params,
        DamperParams {
            mu: 0.33,
            ..Default::default()
        }
    );
    h.event(egui::Event::Paste("dx2:mu=0.5~000000".into()));
    settle(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.state.params.mu, 0.33);
    assert!(
        e.status().is_some_and(|s| s.contains("damaged")),
        "{:?}",
        e.status()
    );
    // Ctrl+C (egui's copy event) hands the state's link to the platform's clipboard
    h.event(egui::Event::Copy);
    h.step();
    let want = damper_explorer::app::link::encode(&h.state().explorer.state);
    let copied: Vec<&egui::OutputCommand> = h.output().platform_output.commands.iter().collect();
    assert!(
        copied
            .iter()
            .any(|c| matches!(c, egui::OutputCommand::CopyText(t) if *t == want)),
        "{copied:?}"
    );
}

#[test]
fn the_window_can_open_presenting() {
    // as `damper-explorer --present` does: presentation mode set up before the first frame
    let mut h = harness_at(still(), egui::vec2(1400.0, 900.0), true);
    h.run_steps(4);
    let e = &h.state().explorer;
    assert_eq!(e.presenting().map(|p| p.index), Some(0));
    assert!(h.ctx.zoom_factor() > 1.5, "type and lines are larger");
    h.get_by_label("The machine");
}

#[test]
fn switching_to_multi_harmonic_balance_moves_the_curve_to_the_simulation() {
    use damper_explorer::model::grid::Solver;
    use damper_explorer::model::time_domain::{SimOptions, simulate};
    // γ = 0.5: the superharmonic resonance, where the first harmonic is a quarter low
    let start = AppState {
        gamma_min: 0.3,
        gamma_max: 0.7,
        gamma_points: 21,
        selected_gamma: 0.5,
        // as a state file written before multi-harmonic balance became the default opens
        solver: damper_explorer::app::state::SolverChoice::legacy(),
        ..still()
    };
    let mut h = harness(start);
    settle(&mut h);
    let a1_at = |c: &Curve| {
        let p = c
            .points
            .iter()
            .find(|p| (p.gamma - 0.5).abs() < 1e-9)
            .expect("γ = 0.5 on the grid");
        p.solutions[0].a1
    };
    let sim = simulate(
        &DamperParams::default(),
        0.5,
        &SimOptions::default(),
        &Control::default(),
    )
    .unwrap()
    .a1;
    let first = a1_at(&h.state().explorer.curves()[0]);
    assert!(
        (first / sim - 1.0).abs() > 0.1,
        "first harmonic {first} vs {sim}"
    );
    h.get_by_label("multi-harmonic (accurate)").click();
    // the worker solves; frames go on meanwhile
    let mut frames = 0;
    loop {
        h.step();
        frames += 1;
        let e = &h.state().explorer;
        if !e.solving() && e.curves()[0].solver == Solver::MultiHarmonic {
            break;
        }
        assert!(frames < 3000, "the multi-harmonic solve never arrived");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let e = &h.state().explorer;
    let multi = a1_at(&e.curves()[0]);
    assert!(
        (multi / sim - 1.0).abs() < 0.01,
        "multi-harmonic {multi} vs {sim}"
    );
    // the loop and the damper follow the whole motion
    let s = damper_explorer::app::views::selected_solution(e.curves(), 0.5).unwrap();
    assert!(
        s.motion
            .as_ref()
            .is_some_and(|m| m.harmonics > 1 && !m.loop_points.is_empty())
    );
    settle(&mut h);
}

#[test]
fn the_readouts_say_which_solver_made_the_numbers_and_how_sure_it_is() {
    // multi-harmonic balance: its error estimate beside the amplitudes, from the state shown
    let mut h = harness(still());
    settle(&mut h);
    let e = &h.state().explorer;
    let s = e.curves()[0]
        .points
        .iter()
        .min_by(|a, b| {
            (a.gamma - e.state.selected_gamma)
                .abs()
                .total_cmp(&(b.gamma - e.state.selected_gamma).abs())
        })
        .and_then(|p| p.solutions.first())
        .unwrap()
        .clone();
    let est = s.error_estimate.expect("multi-harmonic states carry one");
    let shown = damper_explorer::app::design::plus_minus(Some(est));
    h.get_by_label_contains(&format!("(A/φst){shown}"));
    h.get_by_label_contains("multi-harmonic (± from the change in H)");
    // the first harmonic's, from its multi-harmonic check
    let mut h = harness(AppState {
        solver: damper_explorer::app::state::SolverChoice::legacy(),
        ..still()
    });
    settle(&mut h);
    h.get_by_label_contains("(± from H = 7)");
    assert!(h.query_by_label_contains("no estimate").is_none());
    assert!(h.query_by_label_contains("(A/φst) ±").is_some());
}

#[test]
fn the_paper_s_first_harmonic_can_be_shown_faded_beside_the_accurate_curves() {
    let mut h = harness(still());
    settle(&mut h);
    assert!(h.state().explorer.first_harmonic.curves().is_empty());
    h.get_by_label("show the first harmonic too (faded)")
        .click();
    settle(&mut h);
    let e = &h.state().explorer;
    assert_eq!(e.first_harmonic.curves().len(), 1);
    // the paper's closed form for the paper's data, solved apart from the accurate curves
    let fh = &e.first_harmonic.curves()[0];
    assert_eq!(fh.solver, damper_explorer::model::grid::Solver::ClosedForm);
    assert_eq!(
        e.curves()[0].solver,
        damper_explorer::model::grid::Solver::MultiHarmonic
    );
    let a2: Vec<[f64; 2]> = fh
        .points
        .iter()
        .filter(|p| p.solutions.len() == 1)
        .map(|p| [p.gamma, p.solutions[0].a2])
        .collect();
    let plot = e.resonance_plot().unwrap();
    assert!(
        plot.series
            .iter()
            .any(|s| s.points.len() > 100 && s.points.iter().all(|q| a2.contains(q))),
        "no series of the first harmonic's a2"
    );
    h.get_by_label_contains("(the paper's approximation, faded)");
    // with the first harmonic chosen as the solver there is nothing to set beside it
    h.get_by_label("first harmonic — the paper's approximation")
        .click();
    settle(&mut h);
    assert!(h.state().explorer.first_harmonic.curves().is_empty());
    assert!(
        h.query_by_label_contains("(the paper's approximation, faded)")
            .is_none()
    );
}

/// Goes to tour step `index` and runs frames until its transition is over and its curves have
/// come.
fn go_to_settled_step(h: &mut Harness<'static, ExplorerApp>, index: usize) {
    let ctx = h.ctx.clone();
    h.state_mut().explorer.go_to_step(&ctx, index);
    let t = std::time::Instant::now();
    while h.state().explorer.presenting().unwrap().moving() || !h.state().explorer.settled() {
        h.step();
        assert!(
            t.elapsed().as_secs() < 120,
            "step {} never settled",
            index + 1
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// Presenting at 1280 × 720 from a still saved state, tour step `index` settled: what the section
/// shows over the next `frames` frames (the animation runs, as presenting turns it on).
fn section_over_a_step(
    index: usize,
    frames: usize,
) -> Vec<damper_explorer::render::SchematicState> {
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), true);
    h.run_steps(2);
    go_to_settled_step(&mut h, index);
    (0..frames)
        .map(|_| {
            h.step();
            h.state()
                .explorer
                .section_state()
                .unwrap_or_else(|| panic!("step {}: no section on screen", index + 1))
        })
        .collect()
}

#[test]
fn tour_steps_1_and_7_show_the_section_moving_and_its_interface_changing_colour() {
    use damper_explorer::render::schematic::GROSS_SLIP;
    // a period takes 1.5 s on screen: 120 frames of 1/60 s see all of it; step 7 is about the
    // discs slipping as a whole (red), step 1 about the section's motion
    for (index, wanted) in [(0, None), (6, Some(GROSS_SLIP))] {
        let seen = section_over_a_step(index, 120);
        let plunger: Vec<f64> = seen.iter().map(|s| s.angles[1] - s.angles[0]).collect();
        let spread = plunger.iter().cloned().fold(f64::MIN, f64::max)
            - plunger.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            spread > 1e-3,
            "step {}: the discs stand still ({spread})",
            index + 1
        );
        let states: Vec<f32> = seen.iter().map(|s| s.friction_state).collect();
        let changes = states.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(
            changes >= 2,
            "step {}: the interface keeps one colour: {states:?}",
            index + 1
        );
        if let Some(w) = wanted {
            assert!(
                states.contains(&w),
                "step {}: never {w}: {states:?}",
                index + 1
            );
        }
    }
}

/// Tour steps 2 to 6, each at 1280 × 720 once its transition is over: the curves on screen do
/// what the caption says (one resonance at tens of thousands of rpm, the shaded range; the peak
/// falling and moving right with p and with μ; C barely moving it; M0 raising it and moving it
/// left). Read off the curves the step shows, by this file's own peak search.
#[test]
fn tour_steps_2_to_6_show_what_their_captions_say() {
    use damper_explorer::format::units::XUnit;
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), true);
    h.run_steps(2);
    for index in 1..=5 {
        go_to_settled_step(&mut h, index);
        let e = &h.state().explorer;
        let title = e.presenting().unwrap().step().unwrap().title.clone();
        // each curve's marked peak of a2: (γ, a2)
        let peaks: Vec<(f64, f64)> = e
            .curves()
            .iter()
            .map(|c| {
                amp_peak(c, |s| s.a2).unwrap_or_else(|| panic!("{title}: {} has no peak", c.label))
            })
            .collect();
        let values: Vec<String> = e.curves().iter().map(|c| c.label.clone()).collect();
        let said = format!("{title}: {values:?} peak at {peaks:?}");
        eprintln!("{said}");
        let falls_and_moves_right = peaks.windows(2).all(|w| w[1].1 < w[0].1 && w[1].0 > w[0].0);
        match index {
            1 => {
                assert_eq!(e.state.x_unit, XUnit::Rpm, "{said}");
                let c = &e.curves()[0];
                let rpm = peaks[0].0 * c.derived.omega0 * 60.0
                    / (2.0 * std::f64::consts::PI * e.state.order);
                assert!((1e4..1e5).contains(&rpm), "{said}: {rpm} rpm");
                let shaded = c
                    .points
                    .iter()
                    .flat_map(|p| &p.solutions)
                    .any(|s| !s.within_microslip);
                assert!(shaded, "{said}: nothing beyond the microslip law");
            }
            2 | 4 => {
                assert!(e.curves().len() >= 3, "{said}");
                assert!(falls_and_moves_right, "{said}");
            }
            3 => {
                // the curves barely move; a1's peak rises a little
                let (lo, hi) = peaks.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                    (lo.min(p.1), hi.max(p.1))
                });
                assert!(hi / lo - 1.0 < 0.05, "{said}");
                let a1: Vec<f64> = e
                    .curves()
                    .iter()
                    .map(|c| amp_peak(c, |s| s.a1).unwrap().1)
                    .collect();
                assert!(
                    a1.windows(2).all(|w| w[1] >= w[0]),
                    "{title}: a1 peaks {a1:?}"
                );
            }
            5 => {
                assert!(
                    peaks.windows(2).all(|w| w[1].1 > w[0].1 && w[1].0 < w[0].0),
                    "{said}"
                );
            }
            _ => unreachable!(),
        }
    }
}

/// The tour's first step is about the damper: presenting at 1280 × 720 the section gets the
/// larger share of the height there (focus = "below"), and the curves get it back on the next.
#[test]
fn the_first_tour_step_gives_the_section_the_room() {
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), true);
    h.run_steps(2);
    let height = |h: &mut Harness<'static, ExplorerApp>, index: usize| {
        go_to_settled_step(h, index);
        h.run_steps(2);
        h.state()
            .explorer
            .section_rect()
            .unwrap_or_else(|| panic!("step {}: no section", index + 1))
            .height()
    };
    let (first, second) = (height(&mut h, 0), height(&mut h, 1));
    assert!(first > 1.2 * second, "step 1: {first}, step 2: {second}");
}

#[test]
fn tour_step_8_shows_the_simulation_and_its_gap_without_any_input() {
    // from step 7 (the capped backbone) to step 8: its validation must wait for the curves of
    // its own parameters, not start on the last step's and be cancelled by their arrival
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), true);
    h.run_steps(2);
    let ctx = h.ctx.clone();
    h.state_mut().explorer.go_to_step(&ctx, 6);
    let t = std::time::Instant::now();
    while h.state().explorer.presenting().unwrap().moving() || !h.state().explorer.settled() {
        h.step();
        assert!(t.elapsed().as_secs() < 60, "step 7 never settled");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    h.state_mut().explorer.go_to_step(&ctx, 7);
    assert_eq!(
        h.state()
            .explorer
            .presenting()
            .unwrap()
            .step()
            .unwrap()
            .title,
        "What the simulation says"
    );
    let t = std::time::Instant::now();
    while h.state().explorer.validator.validated.is_none() {
        h.step();
        let status = format!("{:?}", h.state().explorer.status());
        assert!(!status.contains("validation cancelled"), "{status}");
        assert!(t.elapsed().as_secs() < 240, "no simulation markers came");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let e = &h.state().explorer;
    let (params, results) = e.validator.validated.as_ref().unwrap();
    assert_eq!(
        *params,
        e.curves()[0].params,
        "the simulation is of the curves shown"
    );
    assert!(!results.is_empty());
    let status = format!("{:?}", e.status());
    assert!(status.contains("gap"), "{status}");
}

#[test]
fn a_presentation_animates_and_gives_the_designer_s_own_state_back_at_the_end() {
    let mine = AppState {
        params: DamperParams {
            p: 0.8e5,
            ..DamperParams::default()
        },
        x_unit: damper_explorer::format::units::XUnit::Hz,
        ..still()
    };
    let mut h = harness(mine.clone());
    settle(&mut h);
    let ctx = h.ctx.clone();
    h.state_mut().explorer.set_presenting(&ctx, true);
    h.run_steps(2);
    assert!(h.state().explorer.state.animate, "the tour animates");
    // a step that moves the parameters and sets a family of its own
    let steps = h.state().explorer.presenting().unwrap().steps.clone();
    let with_family = steps.iter().position(|s| s.family.is_some()).unwrap();
    h.state_mut().explorer.go_to_step(&ctx, with_family);
    for _ in 0..400 {
        h.step();
        if !h.state().explorer.presenting().unwrap().moving() {
            break;
        }
    }
    assert_ne!(h.state().explorer.state, mine);
    h.state_mut().explorer.set_presenting(&ctx, false);
    h.run_steps(2);
    let e = &h.state().explorer;
    assert!(e.presenting().is_none());
    assert_eq!(e.state, mine);
}

#[test]
fn reset_to_the_paper_resets_the_design_and_keeps_the_view() {
    let mut h = harness(AppState {
        params: DamperParams {
            p: 1.5e5,
            mu: 0.3,
            ..DamperParams::default()
        },
        gamma_max: 3.0,
        x_unit: damper_explorer::format::units::XUnit::Rpm,
        order: 3.0,
        amp_unit: damper_explorer::format::units::AmpUnit::Degree,
        log_amplitude: false,
        first_harmonic_overlay: true,
        ..still()
    });
    settle(&mut h);
    let before = h.state().explorer.state.clone();
    h.get_by_label("Reset to the paper").click();
    settle(&mut h);
    let s = &h.state().explorer.state;
    let paper = AppState::default();
    assert_eq!(s.params, paper.params);
    assert_eq!(
        (s.gamma_min, s.gamma_max),
        (paper.gamma_min, paper.gamma_max)
    );
    assert_eq!(
        (s.x_unit, s.order, s.amp_unit, s.log_amplitude),
        (
            before.x_unit,
            before.order,
            before.amp_unit,
            before.log_amplitude
        )
    );
    assert!(s.first_harmonic_overlay && !s.animate && s.dark == before.dark);
}

/// A status longer than the bar is cut with "…" before the solve's time, not written over it
/// (a link's note ran into "solved in … ms" at 1400 px).
#[test]
fn a_long_status_stops_short_of_the_solve_time() {
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), false);
    settle(&mut h);
    let state = AppState {
        solver: damper_explorer::app::state::SolverChoice::legacy(),
        ..still()
    };
    let link = damper_explorer::app::link::encode(&state);
    assert!(h.state_mut().explorer.open_link(&link));
    settle(&mut h);
    let status = h.get_by_label_contains("opened the link").rect();
    let time = h.get_by_label_contains("solved in").rect();
    assert!(status.width() > 100.0, "{status:?}");
    assert!(
        status.right() <= time.left() && status.left() < time.left(),
        "status {status:?}, time {time:?}"
    );
    assert!(time.right() <= 1280.0, "{time:?}");
}

/// A render whose solve is long says so before it starts (the picture comes only at its end);
/// a quick one says nothing.
#[test]
fn a_long_render_says_first_that_it_solves() {
    use damper_explorer::app::state::Family;
    let mut long = AppState {
        family: Some(Family {
            key: "p".into(),
            values: vec![6e4, 8e4],
        }),
        gamma_points: 8000,
        ..AppState::default()
    };
    long.params.backbone = damper_explorer::model::Backbone::Capped;
    let dir = std::env::temp_dir().join(format!("de-long-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stderr = |state: Option<&AppState>| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_damper-explorer"));
        c.arg("render").arg("--out").arg(dir.join("r.png"));
        if let Some(s) = state {
            c.arg("--state").arg(damper_explorer::app::link::encode(s));
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let t = std::time::Instant::now();
    let said = stderr(Some(&long));
    assert!(
        said.contains("render: solving 2 curve(s) of 8000 points first"),
        "{said}"
    );
    // its progress, which a log (not a terminal) gets from 3 s on (4.6 s here)
    if t.elapsed().as_secs_f64() > 4.0 {
        assert!(
            said.contains("render: solving: 100% (16000/16000)"),
            "{said}"
        );
    }
    assert!(!stderr(None).contains("render: solving"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The explorer on the engine preset over γ from `gamma_min` to `gamma_max` (60 points),
/// settled.
fn engine_harness(gamma_min: f64, gamma_max: f64) -> Harness<'static, ExplorerApp> {
    let mut state = still();
    state.apply_preset("engine").unwrap();
    state.gamma_min = gamma_min;
    state.gamma_max = gamma_max;
    state.gamma_points = 60;
    let mut h = harness_at(state, egui::vec2(1400.0, 1000.0), false);
    settle(&mut h);
    h
}

/// How many series the resonance plot draws.
fn plot_series(h: &Harness<'static, ExplorerApp>) -> usize {
    h.state()
        .explorer
        .resonance_plot()
        .map_or(0, |p| p.series.len())
}

/// Run up (the panel's button) simulates the first curve's design through the plot's range in
/// the units' engine order and draws it over the curves, with its legend entry and its peak
/// against the steady one in the status line; a change of the design hides it.
#[test]
fn a_run_up_is_drawn_over_the_curves_until_the_design_changes() {
    let mut h = engine_harness(0.5, 1.5);
    let before = plot_series(&h);
    h.get_by_label("Run up").click();
    for _ in 0..1000 {
        h.step();
        if h.state().explorer.runup_shown().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.run();
    let e = &h.state().explorer;
    let shown = e.runup_shown().expect("the run-up is on the plot");
    let spec = shown.key.spec;
    assert_eq!(spec.order, e.state.order);
    assert!(spec.from_rpm < spec.to_rpm);
    assert!(shown.rows.len() > 100, "{} rows", shown.rows.len());
    assert!(
        shown
            .rows
            .iter()
            .all(|r| r.gamma >= 0.5 * (1.0 - 1e-9) && r.gamma <= 1.5 * (1.0 + 1e-9))
    );
    // both amplitudes shown: two lines more
    assert_eq!(plot_series(&h), before + 2);
    let entries =
        damper_explorer::app::resonance::legend_entries(e.curves(), e.behind(), e.state.dark);
    assert!(
        entries.iter().any(|x| x.text.starts_with("run-up at ")),
        "{entries:?}"
    );
    let status = e.status().unwrap_or_default().to_string();
    assert!(
        status.starts_with("run-up at ") && status.contains("% of the steady peak"),
        "{status}"
    );
    // an exported picture of the window draws it too
    {
        use damper_explorer::app::headless::{Picture, Scene, render, render_with};
        let gpu = damper_explorer::render::Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
        let (w, hgt) = (700, 420);
        let plain = render(&gpu, &e.state, w, hgt, Picture::Plot).unwrap();
        let scene = Scene {
            runup: Some(shown.clone()),
            orders: None,
            ..Scene::default()
        };
        let drawn = render_with(&gpu, &e.state, scene, w, hgt, Picture::Plot).unwrap();
        let changed = (0..hgt)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let (a, b) = (plain.pixel(x, y).unwrap(), drawn.pixel(x, y).unwrap());
                (0..3).any(|i| a[i].abs_diff(b[i]) > 40)
            })
            .count();
        assert!(changed > 300, "{changed} pixels changed");
    }
    // the coast-down of the same range at the same rate holds as many rows: it is drawn too
    let up_series = h.state().explorer.resonance_plot().unwrap().series.clone();
    let up_rows = shown.rows.len();
    h.state_mut().explorer.runup.down = true;
    h.get_by_label("Run up").click();
    let t = std::time::Instant::now();
    while h
        .state()
        .explorer
        .runup_shown()
        .is_none_or(|r| r.key.spec.to_rpm > r.key.spec.from_rpm)
    {
        h.step();
        assert!(t.elapsed().as_secs() < 60, "no coast-down came");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.run();
    let e = &h.state().explorer;
    assert_eq!(e.runup_shown().unwrap().rows.len(), up_rows);
    assert!(
        e.resonance_plot().unwrap().series != up_series,
        "the plot still shows the run-up"
    );
    h.state_mut().explorer.state.params.p *= 1.2;
    settle(&mut h);
    assert!(h.state().explorer.runup_shown().is_none());
    assert_eq!(plot_series(&h), before);
}

/// The engine-orders switch solves the first curve's design under the four-cylinder's orders at
/// once over the plot's speeds and draws each order's a1, the total and its linear estimate over
/// the curves, with a legend entry; it follows a change of the design (solved again, the old
/// answer not drawn meanwhile) and is gone when switched off.
#[test]
fn the_engine_orders_follow_the_design_over_the_curves() {
    let mut h = engine_harness(0.3, 2.0);
    let before = plot_series(&h);
    let wait = |h: &mut Harness<'static, ExplorerApp>| {
        let t = std::time::Instant::now();
        while h.state().explorer.orders_shown().is_none() {
            h.step();
            assert!(t.elapsed().as_secs() < 60, "no engine orders came");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        h.run();
    };
    h.get_by_label("engine orders").click();
    wait(&mut h);
    let e = &h.state().explorer;
    let shown = e.orders_shown().unwrap().clone();
    assert_eq!(shown.orders, [2.0, 4.0, 6.0]);
    assert_eq!(shown.key.params, e.curves()[0].params);
    // the speeds span the plot's range in the units' order
    let omega0 = e.curves()[0].derived.omega0;
    let (lo, hi) = (
        shown.gamma(shown.key.speeds.min, omega0),
        shown.gamma(shown.key.speeds.max, omega0),
    );
    assert!(
        (lo - 0.3).abs() < 1e-9 && (hi - 2.0).abs() < 1e-9,
        "{lo} {hi}"
    );
    assert!(shown.speeds.iter().all(|s| s.state.is_some()));
    // three orders, the total and its linear estimate
    assert_eq!(plot_series(&h), before + 5);
    let entries =
        damper_explorer::app::resonance::legend_entries(e.curves(), e.behind(), e.state.dark);
    assert!(
        entries
            .iter()
            .any(|x| x.text.starts_with("Four-stroke four-cylinder")),
        "{entries:?}"
    );
    // a new design: the overlay drawn is always of the curves drawn, and the new one comes
    h.state_mut().explorer.state.params.p *= 1.2;
    let t0 = std::time::Instant::now();
    let again = loop {
        h.step();
        let e = &h.state().explorer;
        if let Some(s) = e.orders_shown() {
            assert_eq!(s.key.params, e.curves()[0].params);
            if s.key.params.p != shown.key.params.p {
                break s.clone();
            }
        }
        assert!(t0.elapsed().as_secs() < 60, "no new engine orders came");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert_eq!(again.key.params.p, shown.key.params.p * 1.2);
    assert_ne!(again.speeds, shown.speeds);
    h.run();
    h.get_by_label("engine orders").click();
    h.run();
    assert!(h.state().explorer.orders_shown().is_none());
    assert_eq!(plot_series(&h), before);
}

/// The Engine tab: the Campbell diagram and the order map of the current design come on their
/// own, and follow a change of it; Run up there fills the time signal with every sample of the
/// run, whose extremes agree with the order tracking of the same run.
#[test]
fn the_engine_tab_shows_the_campbell_diagram_the_order_map_and_the_run_up_s_signal() {
    let mut h = engine_harness(0.5, 1.5);
    h.get_by_label("Engine").click();
    let wait =
        |h: &mut Harness<'static, ExplorerApp>, what: &str, done: &dyn Fn(&Explorer) -> bool| {
            let t = std::time::Instant::now();
            while !done(&h.state().explorer) {
                h.step();
                assert!(t.elapsed().as_secs() < 90, "no {what} came");
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            h.run();
        };
    wait(&mut h, "Campbell diagram and order map", &|e| {
        e.campbell_shown().is_some() && e.orders_solved().is_some()
    });
    let e = &h.state().explorer;
    let c = e.campbell_shown().unwrap().clone();
    assert_eq!(c.key.params, e.curves()[0].params);
    let orders: Vec<f64> = c.orders.iter().map(|o| o.0).collect();
    assert_eq!(orders, [2.0, 4.0, 6.0]);
    // order 2 drives at the curve's own torque: its crossing is the curve's resonance, in rpm
    let two = c.orders[0]
        .1
        .as_ref()
        .expect("order 2 crosses the resonance");
    let (g, _) = damper_explorer::study::claims::interior_peak(&e.curves()[0], |s| s.a1).unwrap();
    let rpm =
        damper_explorer::format::units::XUnit::Rpm.factor(e.curves()[0].derived.omega0, 2.0) * g;
    assert!(
        (two.rpm / rpm - 1.0).abs() < 1e-9,
        "{} against {rpm}",
        two.rpm
    );
    assert!(h.query_by_label_contains("order 2: ").is_some());
    // the order map's solve is the overlay's, drawn whether or not the overlay is on
    assert!(e.orders_shown().is_none());
    let o = e.orders_solved().unwrap();
    assert!(o.speeds.iter().all(|s| s.state.is_some()));
    // Run up in the pane (the panel has its own button)
    h.get_all_by_label("Run up").next().unwrap().click();
    wait(&mut h, "run-up", &|e| e.runup_shown().is_some());
    let r = h.state().explorer.runup_shown().unwrap().clone();
    let spec = r.key.spec;
    let expected = spec.revolutions() * spec.samples_per_rev as f64;
    assert!(
        (r.signal.len() as f64 / expected - 1.0).abs() < 0.01,
        "{} samples, {expected} expected",
        r.signal.len()
    );
    let (t0, t1) = r.signal.time_range().unwrap();
    let (lo, hi) = r.signal.range_between(t0, t1).unwrap();
    let peak = r.summary.peak.unwrap().a1;
    let reach = lo.abs().max(hi);
    assert!(
        reach > 0.95 * peak && reach < 1.3 * peak,
        "{reach} against a1 {peak}"
    );
    assert!(h.query_by_label_contains("samples (simulation)").is_some());
    // a new design: a new Campbell diagram
    let p = c.key.params.p * 1.2;
    h.state_mut().explorer.state.params.p = p;
    wait(&mut h, "new Campbell diagram and order map", &|e| {
        e.campbell_shown().is_some_and(|c| c.key.params.p == p)
            && e.orders_solved().is_some_and(|o| o.key.params.p == p)
    });
}

/// The tour's last step scales the damper to engine speeds and runs it up at its end: the
/// order-tracked run appears over the curves, of the step's own design and speed range, and the
/// status line compares its peak with the steady one.
#[test]
fn the_tours_last_step_runs_the_engine_up() {
    let mut h = harness_at(still(), egui::vec2(1280.0, 720.0), true);
    h.run_steps(2);
    let last = h.state().explorer.presenting().unwrap().steps.len() - 1;
    go_to_settled_step(&mut h, last);
    let t = std::time::Instant::now();
    while h.state().explorer.runup_shown().is_none() {
        h.step();
        assert!(t.elapsed().as_secs() < 120, "no run-up came");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let e = &h.state().explorer;
    let step = e.presenting().unwrap().step().unwrap();
    assert_eq!(step.title, "A run-up on an engine");
    let shown = e.runup_shown().unwrap();
    assert_eq!(shown.key.params, e.curves()[0].params);
    assert_eq!(shown.key.params.g, 5e8);
    assert_eq!(shown.key.spec.rate, 10_000.0);
    assert!(shown.key.spec.to_rpm > shown.key.spec.from_rpm);
    let status = format!("{:?}", e.status());
    assert!(status.contains("of the steady peak"), "{status}");
}

/// The Tolerance section samples the Design view's objective over the scatter the ± buttons
/// set, shows its percentiles, histogram and indices, shades the curves' envelope behind them
/// (with a legend entry) and finds the robust sweet spot; a change of the design hides both.
#[test]
fn a_tolerance_study_shades_the_envelope_and_finds_the_robust_sweet_spot() {
    let mut state = still();
    state.solver = damper_explorer::app::state::SolverChoice::legacy();
    state.gamma_points = 80;
    state.spread.insert("mu".into(), "uniform:25%".into());
    state.spread.insert("p".into(), "normal:5%".into());
    let mut h = harness_at(state, egui::vec2(1400.0, 1000.0), false);
    settle(&mut h);
    let areas = |h: &Harness<'static, ExplorerApp>| {
        h.state()
            .explorer
            .resonance_plot()
            .map_or(0, |p| p.areas.len())
    };
    assert_eq!(areas(&h), 0);
    h.get_by_label("Run study").click();
    let t = std::time::Instant::now();
    while h
        .state()
        .explorer
        .tolerance_shown()
        .is_none_or(|s| s.envelope.is_none())
    {
        h.step();
        assert!(t.elapsed().as_secs() < 120, "no tolerance study came");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.run();
    let e = &h.state().explorer;
    let shown = e.tolerance_shown().unwrap();
    assert_eq!(shown.figure.solved, 64);
    let sum = shown.figure.summary.as_ref().unwrap();
    assert!(sum.at(5.0).unwrap() <= sum.at(50.0).unwrap());
    assert!(sum.at(50.0).unwrap() <= sum.at(95.0).unwrap());
    assert_eq!(shown.figure.indices.len(), 2);
    // a2 and a1: two shaded areas, named in the legend
    assert_eq!(areas(&h), 2);
    let entries =
        damper_explorer::app::resonance::legend_entries(e.curves(), e.behind(), e.state.dark);
    assert!(
        entries.iter().any(|x| x.text.starts_with("shaded: 5–95 %")),
        "{entries:?}"
    );
    let status = e.status().unwrap_or_default().to_string();
    assert!(
        status.starts_with("tolerance: work-discs over 64 samples"),
        "{status}"
    );
    // the robust sweet spot: better at its own criterion than the nominal one
    h.get_by_label("Robust sweet spot").click();
    let t = std::time::Instant::now();
    while h.state().explorer.robust_shown().is_none() {
        h.step();
        assert!(t.elapsed().as_secs() < 120, "no robust sweet spot came");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let r = h.state().explorer.robust_shown().unwrap().clone();
    let nominal = r.nominal.expect("the nominal optimum beside it");
    assert!(r.robust.1.unwrap() >= nominal.1.unwrap(), "{r:?}");
    assert!(nominal.2.unwrap() >= r.robust.2.unwrap(), "{r:?}");
    assert_ne!(r.robust.0, nominal.0);
    // a change of the design hides the study
    h.state_mut().explorer.state.params.i1 *= 1.2;
    settle(&mut h);
    assert!(h.state().explorer.tolerance_shown().is_none());
    assert_eq!(areas(&h), 0);
}
