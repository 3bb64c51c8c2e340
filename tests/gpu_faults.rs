//! GPU errors inside egui's paint callbacks are caught by their error scopes, said in the status
//! line, and never panic: a view's failed upload is retried, a failed UI mesh upload hands the UI
//! to egui-wgpu. One test, alone in its binary: the faults are injected through process-wide
//! switches.

use damper_explorer::app::headless::{Rendering, Window};
use damper_explorer::app::state::AppState;
use std::sync::atomic::Ordering;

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
    damper_explorer::app::gpu::FAULT.store(true, Ordering::Relaxed);
    w.frame(&gpu).unwrap();
    assert!(
        !damper_explorer::app::gpu::FAULT.load(Ordering::Relaxed),
        "no upload ran"
    );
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

    // the UI's own mesh upload fails: egui-wgpu draws the UI from then on
    #[cfg(feature = "own-ui-meshes")]
    {
        assert!(w.explorer.ui_meshes.is_some());
        damper_explorer::app::mesh::FAULT.store(true, Ordering::Relaxed);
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
