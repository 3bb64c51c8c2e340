//! The eframe glue: the window around the explorer, its signals and its start-up errors.

use egui::Ui;

use super::{Explorer, gpu};

/// The eframe application around the explorer.
pub struct ExplorerApp {
    pub explorer: Explorer,
    /// Set when SIGTERM or SIGINT arrives: the window closes cleanly and the state is kept.
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl ExplorerApp {
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        explorer: Explorer,
    ) -> Result<ExplorerApp, String> {
        let rs = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("the window has no wgpu renderer")?;
        gpu::install(&rs.device, rs.target_format, &mut rs.renderer.write())?;
        let mut explorer = explorer;
        explorer.own_ui_meshes();
        Ok(ExplorerApp {
            explorer,
            stop: Default::default(),
        })
    }

    /// Closes the window when the process is asked to stop, instead of dying mid-frame.
    #[cfg(unix)]
    fn watch_signals(&self, ctx: egui::Context) -> Result<(), String> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let mut signals =
            signal_hook::iterator::Signals::new([SIGTERM, SIGINT]).map_err(|e| e.to_string())?;
        let stop = self.stop.clone();
        std::thread::spawn(move || {
            if signals.forever().next().is_some() {
                stop.store(true, std::sync::atomic::Ordering::Relaxed);
                ctx.request_repaint();
            }
        });
        Ok(())
    }

    #[cfg(not(unix))]
    fn watch_signals(&self, _ctx: egui::Context) -> Result<(), String> {
        Ok(())
    }
}

impl eframe::App for ExplorerApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if self.stop.load(std::sync::atomic::Ordering::Relaxed) {
            self.explorer.save_now();
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.explorer.ui(ui);
    }

    /// The panels leave their fill to the clear (see `Explorer::ui`).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn on_exit(&mut self) {
        self.explorer.save_now();
    }
}

/// How the window opens.
#[derive(Clone, Debug, Default)]
pub struct WindowOptions {
    /// In presentation mode (full screen, the tour).
    pub present: bool,
    /// On the state of this link, over the restored one.
    pub open: Option<String>,
}

/// Opens the window; `Err` is one line saying what is missing and what to do.
pub fn run_window() -> Result<(), String> {
    run_window_with(WindowOptions::default())
}

/// [`run_window`] with options.
pub fn run_window_with(opts: WindowOptions) -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("damper-explorer")
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([640.0, 420.0])
            .with_fullscreen(opts.present),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let mut explorer = Explorer::restored();
    if let Some(link) = &opts.open {
        explorer.open_link(link);
    }
    eframe::run_native(
        "damper-explorer",
        options,
        Box::new(move |cc| {
            let mut app = ExplorerApp::new(cc, explorer)?;
            if opts.present {
                app.explorer.set_presenting(&cc.egui_ctx, true);
            }
            app.watch_signals(cc.egui_ctx.clone())?;
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(describe_start_error)
}

/// One line for each way the window can fail to start.
fn describe_start_error(e: eframe::Error) -> String {
    let headless = "the headless commands work without one: damper-explorer sweep | simulate | render --out FILE.png";
    match e {
        eframe::Error::WinitEventLoop(err) => match err {
            winit::error::EventLoopError::NotSupported(_) | winit::error::EventLoopError::Os(_) => {
                format!(
                    "no display to open a window on ({err}); set DISPLAY or WAYLAND_DISPLAY, or \
                     run under xvfb-run; {headless}"
                )
            }
            other => format!("the window system failed: {other}; {headless}"),
        },
        eframe::Error::Winit(err) => format!("the window could not be created ({err}); {headless}"),
        eframe::Error::Wgpu(err) => format!(
            "no usable GPU adapter for the window ({err}); install Mesa's GL or Vulkan drivers \
             (Debian: libegl-mesa0, mesa-vulkan-drivers) or pick a backend with \
             WGPU_BACKEND=gl|vulkan; {headless}"
        ),
        other => format!("the window could not start: {other}; {headless}"),
    }
}
