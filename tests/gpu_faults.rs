//! GPU errors inside egui's paint callbacks are caught by their error scopes, said in the status
//! line, and never panic: a view's failed upload is retried (the Design view's map too), a failed
//! UI mesh upload hands the UI to egui-wgpu. One test, alone in its binary: the faults are
//! injected through process-wide switches.

use damper_explorer::app::gpu_health::{Fault, arm, armed};
use damper_explorer::app::headless::{Rendering, Window};
use damper_explorer::app::state::AppState;

/// Pixels of the plot area that differ from its background: the curves and the grid.
fn plot_ink(img: &damper_explorer::render::RgbaImage) -> usize {
    let bg = img.pixel(900, 300).unwrap();
    (120..420)
        .flat_map(|y| (700..1150).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.pixel(x, y).unwrap();
            (0..3).any(|k| p[k].abs_diff(bg[k]) > 40)
        })
        .count()
}

/// Pixels of a map's data area in the colour map's greens and blues (not the panel's greys).
fn map_ink(img: &damper_explorer::render::RgbaImage, map: egui::Rect) -> usize {
    let (x0, y0) = (map.left() as u32 + 2, map.top() as u32 + 2);
    let (x1, y1) = (map.right() as u32 - 2, map.bottom() as u32 - 2);
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.pixel(x, y).unwrap();
            let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            hi - lo > 60
        })
        .count()
}

#[test]
fn gpu_errors_in_callbacks_are_caught_and_said() {
    let gpu = damper_explorer::render::Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
    let still = AppState {
        animate: false,
        ..AppState::default()
    };
    let mut w = Window::new(&gpu, still, 1200, 800, Rendering::Predictable).unwrap();
    w.frame(&gpu).unwrap();
    let healthy = plot_ink(&w.image(&gpu).unwrap());
    assert!(healthy > 500, "the plot was drawn ({healthy})");

    // a view's upload fails: said, and drawn again on the next frame
    arm(Fault::View);
    w.frame(&gpu).unwrap();
    assert!(!armed(Fault::View), "no upload ran");
    w.frame(&gpu).unwrap();
    let status = w.explorer.status().unwrap_or_default().to_string();
    assert!(status.contains("the GPU refused a view"), "{status}");
    w.explorer.state.params.p *= 1.01;
    w.frame(&gpu).unwrap();
    w.frame(&gpu).unwrap();
    let again = plot_ink(&w.image(&gpu).unwrap());
    assert!(
        again > healthy / 2,
        "the plot came back ({again} of {healthy})"
    );

    // the Design view's map upload fails: said, and the map drawn again on the next frame
    w.explorer.design.tab = damper_explorer::app::design::CentralTab::Design;
    let t = std::time::Instant::now();
    while !(w.explorer.design.idle() && w.explorer.design.shown().is_some_and(|s| s.complete)) {
        assert!(t.elapsed().as_secs() < 60, "the map never came");
        w.frame(&gpu).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    w.frame(&gpu).unwrap();
    let map = w.explorer.design.map_rect().expect("the map is drawn");
    let drawn = map_ink(&w.image(&gpu).unwrap(), map);
    assert!(drawn > 1000, "the map was drawn ({drawn})");
    arm(Fault::View);
    w.frame(&gpu).unwrap();
    assert!(!armed(Fault::View));
    // the map's was the upload that failed: its view dropped, nothing drawn there this frame
    let gone = map_ink(&w.image(&gpu).unwrap(), map);
    assert!(
        gone < drawn / 10,
        "the map was still drawn ({gone} of {drawn})"
    );
    w.frame(&gpu).unwrap();
    let status = w.explorer.status().unwrap_or_default().to_string();
    assert!(status.contains("the GPU refused a view"), "{status}");
    w.frame(&gpu).unwrap();
    let again = map_ink(&w.image(&gpu).unwrap(), map);
    assert!(again > drawn / 2, "the map came back ({again} of {drawn})");
    w.explorer.design.tab = damper_explorer::app::design::CentralTab::Resonance;

    // the UI's own mesh upload fails: egui-wgpu draws the UI from then on
    #[cfg(feature = "own-ui-meshes")]
    {
        assert!(w.explorer.ui_meshes.is_some());
        arm(Fault::Mesh);
        w.frame(&gpu).unwrap();
        w.frame(&gpu).unwrap();
        assert!(w.explorer.ui_meshes.is_none(), "the take-over stopped");
        let status = w.explorer.status().unwrap_or_default().to_string();
        assert!(status.contains("egui-wgpu draws the UI"), "{status}");
        // the panel's text is there, drawn by egui-wgpu
        w.frame(&gpu).unwrap();
        let img = w.image(&gpu).unwrap();
        let panel_bg = img.pixel(5, 790).unwrap();
        let text = (40..400)
            .flat_map(|y| (10..250).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = img.pixel(x, y).unwrap();
                (0..3).any(|k| p[k].abs_diff(panel_bg[k]) > 60)
            })
            .count();
        assert!(text > 2000, "the panel is drawn ({text} pixels of ink)");
    }
}
