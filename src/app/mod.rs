//! The interactive explorer: egui panel and views wired to the solver and our wgpu pipelines.
//!
//! eframe runs the window (its wgpu backend, winit underneath): it already handles resize,
//! minimise and lost surfaces, and the same `Explorer::ui` runs under egui_kittest in tests and
//! offscreen for `render`. egui's own triangles of the main layer are drawn by our pipeline too
//! (`mesh`, behind the default feature `own-ui-meshes`: egui-wgpu's shader is slow on software
//! rasterisers). A solve that fits in a frame's budget runs on the UI thread when the inputs
//! change (the closed form takes microseconds, continuation a few milliseconds); a longer one
//! (multi-harmonic balance, large grids) runs on a worker (`worker`) with the last curves on
//! screen meanwhile, and so does the time-domain validation.
//!
//! `Explorer` holds every piece of state; each concern has its own file. Components own their
//! state and the Explorer calls them: the validation (`validate::Validator`), the pins
//! (`pins::Pins`), the first-harmonic overlay (`solve::FirstHarmonicOverlay`), where the state
//! is kept (`persist::Keeper`), the toolbar's file row and its exports (`export::Exporter`,
//! whose `file_ui` returns the action clicked), presentation mode (`present::Tour`, whose
//! methods return the `TourEvent`s the Explorer acts on), the damper and its animation
//! (`damper::DamperPane`), the column beside it (`readouts::InfoColumn`), the resonance plot
//! (`resonance_view::ResonanceView`, which returns the γ a click selects), the curves and their
//! solve cache (`solve::Solves`, which says what is to be solved and solves it in the frame or
//! on the worker), the run-up, orders, Engine and tolerance panels, the Design study (`design`).
//! Where a concern reads or writes several components (the toolbar's actions, the central view's
//! layout, the status line, the panels' keys from the state, the window), its file adds the
//! glue to `Explorer` as an `impl Explorer` block.
//!
//! # What each part does
//!
//! - Left: every parameter of the model as a slider in engineering units (p in 10⁵ N/m², lengths
//!   in mm, G in GPa), logarithmic where the range is wide, with typed entry, a tooltip (symbol,
//!   meaning, the paper's value as written, e.g. "0.60 × 10⁵ N/m²", whether it is an assumption)
//!   and a reset; "Reset to the paper" (the data, family and γ grid; the view is kept); the
//!   coupling and backbone switches; presets (the paper, Figs. 3–6); a family builder (the
//!   parameter to vary and its values, one curve each); the γ range and its points; below them
//!   (scrolled to at 768 px) Run-up (`runup`): a rate in rpm/s (first offered: the plot's range in
//!   20 s), coast down, Run up: the first curve's design run up or coasted down through the
//!   plot's range in the units' engine order, simulated on a worker and order-tracked, drawn in
//!   amber over the curves, its peak against the steady one in the status line; a change of the
//!   design, the range or the order hides it. Beside it the engine-orders switch (`orders`):
//!   the first curve's design under the four-cylinder's orders 2, 4 and 6 at once, over the
//!   plot's speeds, by multi-harmonic balance on a worker: each order's a1, the total twist and
//!   its linear estimate drawn over the curves; it follows the design. Below it Tolerance
//!   (`tolerance`): the ± beside
//!   each slider gives the key a scatter (none, uniform, normal or lognormal, its width in per
//!   cent; saved in the state's `[spread]` table, which also takes absolute widths); Run study
//!   samples the Design view's objective (under its friction law) for the sliders' design on a
//!   worker (64, 256 or 1024 scrambled Sobol' samples, with the Sobol' indices unless
//!   "sensitivity" is off), its percentiles, σ and the share that breaks the Design view's limit
//!   sharpening as samples arrive, drawn as a histogram (5 and 95 % dashed, the median solid, the
//!   nominal value orange, the limit red) and the indices as bars; once the samples are in, the
//!   5–95 % envelope of 16 samples' curves (the curves' own law) is shaded behind the curves,
//!   with a legend row. Robust sweet spot finds the sweet key's value best at the worst
//!   twentieth of the objective over 32 samples (`optimize --spread`) and marks it in purple
//!   under its slider, beside the green nominal one, each at the other's criterion in the text.
//!   A change of the design, the scatter or the objective hides both. What the plot shows is
//!   over the plot.
//! - Over the plot, left of the Resonance / Design switch: the units, a1 and a2, log a (each
//!   choice a fixed width, so nothing moves as the units change). The frequency axis as the
//!   paper's γ = ω/ω0, as the excitation frequency f = γω0/2π in Hz, or as the engine speed in rpm
//!   at which engine order N excites it, 60 γω0/(2πN) (N from 0.5 to 48, 2 by default: a
//!   four-stroke four-cylinder engine); amplitudes as a = A/φst, in µrad or in degrees. Each curve
//!   is converted with its own ω0 and φst (a family of M0 or of the shaft's d changes them), and
//!   the axis title names the conversion and the ω0 of the current parameters. With the paper's
//!   data ω0 = 8181 rad/s (the shaft is short and thick): the peak of a1, at γ = 0.955, lies at
//!   1243 Hz, about 37 300 rpm in order 2.
//! - Centre: the resonance curves, drawn by our own wgpu pipelines (`shaders/`). a2 thick, a1
//!   thinner and in a lighter tone of the same hue, each labelled at its right end; dashed where
//!   the slow flow says unstable, shaded where a solution leaves the microslip range. The legend
//!   names a2 and a1 of every curve. Hover for the curve under the pointer ("a2 of p = 120000
//!   N/m²"), the frequency in γ, Hz and rpm, a1 and a2 in the units shown, the number of
//!   solutions, stability and why a range is shaded; click or drag to choose the γ the lower row
//!   shows. Each curve's resonance (its highest interior maximum: a curve that only rises or
//!   falls over the range has none) is marked with its value and where it lies in the units
//!   shown; a family marks its first four curves' a2, one design against one pinned both.
//! - Design (the tab at the top right of the centre): an objective (`damper-explorer
//!   objectives`, over a γ band or at one γ) mapped over two parameters, each with its range in
//!   the slider's units, its points (up to 512) and its spacing: colour map, colour bar,
//!   contours, ticks in engineering units, flagged cells hatched (gross slip in the microslip
//!   law, a jump region), the current design in orange, the best unflagged cell in blue (the best
//!   flagged one, if better, in ink). Hover reads a cell (values, objective, flags and why); a
//!   click sets both sliders to it (one Undo step; the curves beside the map follow). The map
//!   runs on background threads below the window's priority, a coarse pass first, with progress
//!   and time left; any other change (parameter, objective, solver) cancels it and starts again,
//!   the old map dimmed meanwhile. It uses the Model section's solver and its own friction law
//!   (capped by default; microslip or the panel's on request), and γ in the resonance view's
//!   unit. "Subject to" adds a limit on another figure (`--subject-to` on the command line):
//!   cells that break it are dimmed and never the best. It opens on the friction work at
//!   γ = 0.3 under the capped law, whose best pressure lies inside the range (the microslip
//!   law has none: model docs §8). μ with p, which enter only as their product, gives
//!   the reason instead of a map. The sweet spot of one key, over its axis's range (else its
//!   slider's): a green mark under its slider (tooltip: the value, other local optima, a range
//!   end that cut it short) and the objective plotted against that key.
//! - Engine (the third tab): the design as a torsional-vibration report shows it, under the
//!   illustrative four-cylinder's orders (`engine_view`). Above, the last run-up's time signal
//!   (φ1/φst against time, every sample reduced to its min and max a pixel column on the GPU,
//!   ± the order-tracked a1 over it, the speed over the time axis; Run up there or in the
//!   panel); hover reads the column's range and the tracked row. Below, the Campbell diagram
//!   (each order's line, the resonance band the orders' torques move it through, each crossing
//!   with its speed, frequency and a1, the plot's speeds as the running range) and the order
//!   map (the steady state under all orders at once: speed across, each order's a1 in colour;
//!   the engine-orders solve, made whether or not the overlay is on). Both are solved on
//!   workers when the tab is open and the design has moved on.
//! - "show the first harmonic too" (Model section, with multi-harmonic balance): the paper's
//!   first harmonic of the same inputs, solved in the frame, drawn faded behind the accurate
//!   curves with "first harmonic" labels and a legend row "(the paper's approximation, faded)";
//!   a curve whose first harmonic would need multi-harmonic balance itself (the cap with a mean
//!   torque) is left out. Saved with the state, not carried by links.
//! - Pin keeps the curves shown, faded and labelled "pinned" with what differs from the current
//!   design ("pinned: p = 0.60 × 10⁵ N/m²"; the hover adds the change of a1 and a2 there, in per
//!   cent), behind whatever comes next, until Unpin: before and after. While a design is pinned
//!   the "compare" tab beside the readouts lists the inputs that differ, both designs' peaks and
//!   where they lie, and at the selected γ a1, a2, the heat in the discs and the oil and the
//!   torque against Ms, each with its change from the pinned design. Undo / Redo (Ctrl+Z,
//!   Ctrl+Shift+Z) walk back and forth through every change of the design (parameters, variants,
//!   family, γ grid), a slider drag or a typed value counting as one step; the view (units, theme,
//!   selected γ) is not a step.
//! - Below: the hysteresis loop at that γ with ±Ms and the moving state; the damper, animated
//!   (one period ≈ 1.5 s, twists exaggerated), as a side section after the paper's Fig. 1: the
//!   engine side and the shaft, the plunger (1) filled with oil, the ring (4) floating in it, the
//!   friction discs (2) pressed against the plunger by the springs (3) on a retainer; the model's
//!   three bodies on one axis (I1 the plunger with the engine side, I2 the discs, I3 the ring),
//!   each turning as marks on its rim show, the friction interface coloured stuck / microslip /
//!   gross slip, the oil shaded by its shear rate, every part labelled, and a legend of the
//!   colours. The front view (concentric rings) is the second tab. Beside it, the readouts
//!   (frequency in Hz and rpm, a1 and a2, A1 and A2 in µrad, phase lags, torque against Ms, time
//!   in gross slip, energy per cycle and mean heat in the discs and the oil, each with an SI
//!   prefix) and, in their own tab, the paper's claims evaluated on the curves shown.
//! - The solver (Model section of the panel): multi-harmonic (the default, with H chosen per
//!   point to a tolerance or fixed) or the first harmonic (the paper's approximation: the closed
//!   form where it applies, else first-harmonic balance). A solve that does not fit the frame's
//!   budget (4 ms) runs on a worker: while a slider is dragged the curves follow on a coarser
//!   grid with fewer harmonics, the full answer replaces them as soon as the drag stops, and the
//!   previous curves stay on screen meanwhile. With the multi-harmonic solver the loop view draws
//!   the balance's own loop (inner loops included), the damper animates its multi-harmonic
//!   motion, and the readouts add the harmonics kept, the peak |φ1|, |φ2| over the period and the
//!   ratcheting discs' drift per period.
//! - Toolbar: Validate runs the time-domain simulation over the γ grid (thinned to 40 points) on a
//!   worker thread with progress and cancel (a parameter change cancels it); the results appear as
//!   markers and the status line gives the largest gap to the solver chosen (and names it). Save /
//!   Load a parameter set (TOML); the Export menu: the curves (CSV, JSON as the CLI writes them;
//!   the CSV gains the frequency column of the unit shown), an SVG of the resonance plot (axes,
//!   ticks, labels, legend, dashes, shaded ranges, as the window draws it), or a PNG of the whole
//!   explorer (its tab, the Design view's map and the pinned curves as the window has them) or of
//!   the resonance plot alone, at any size (rendered offscreen on a thread, so the window stays
//!   live); plot pictures say what they show (the inputs that differ from the paper's, the
//!   solver). Every write is atomic. Copy link (or Ctrl+C where no text is selected) puts the
//!   state on the system clipboard (see Links), which eframe's clipboard feature reaches on X11
//!   and Wayland. The last state is restored on the next start
//!   (`$XDG_CONFIG_HOME/damper-explorer/state.toml`, or `$DAMPER_EXPLORER_STATE`); a broken file
//!   is reported and left untouched.
//! - Presentation mode (Present, F11, or `damper-explorer --present`): full screen, type and
//!   lines 1.6× larger, the panel folded to the tour's current step: its caption, the few sliders
//!   it uses and the step buttons. The guided tour (`assets/tour.toml`, data, not code) has nine
//!   steps: the machine; the resonance curve in rpm; pressure (Fig. 3); oil (Fig. 4, and why the
//!   claim fails); friction (Fig. 5); load (Fig. 6, and why the claim fails); the damper in gross
//!   slip; what the simulation says; a run-up on an engine. Each step moves the parameters smoothly from where they are
//!   to where it sets them (a family fans out from the current value). Left / Right move between
//!   steps, Space plays and pauses, Esc or F11 leaves. The presentation animates whatever the
//!   saved state says, and on leaving gives back the state from before it; a step that runs the
//!   simulation starts it once the step's own curves have come. A step about the damper (`focus
//!   = "below"`: the first) gives the loop and the section the larger share of the height. Every
//!   step is tested at 1280 × 720 for what its caption promises (`tests/ui.rs`).
//! - Sliders: a drag puts the value under the pointer; Shift-drag moves it by a tenth of the
//!   pointer's travel. The frequency range (panel) and the Design band are entered in the unit
//!   the plot shows, by the current design's ω0, and held as γ; status lines and tooltips report
//!   frequencies the same way ("35276 rpm (γ = 0.955)"). Where the microslip law's torque passes
//!   Ms, the readouts say what that means and offer the capped law in one click.
//! - `--frame-stats` prints, on closing, the window's frame rate, the explorer's own work a
//!   frame, how often new curves arrived, the time from a parameter's change to its curves on
//!   screen and from the last change to the full answer. On llvmpipe (1366 × 768, two cores):
//!   on 2026-12-21 (load 1.7) 40 frames a second animating with 1.4 ms of layout a frame, and
//!   dragging p with the animation off 57 frames a second and new curves 9.8 times a second; on
//!   2026-12-23 (load 2) 82–87 frames a second animating, 0.7 ms of work a frame, and dragging p
//!   over 15 s (xdotool, animating) its curves on screen 23 ms after each change (median; 36 ms
//!   at the 95th percentile), the full multi-harmonic answer 180–201 ms after the drag's end.
//!   The rasteriser, not the window's pacing, sets the frame rate; the slider's value field is
//!   drawn in the frame of the change, its curves one or two frames later.
//! - The window sleeps when nothing changes and nothing animates; SIGTERM or SIGINT closes it
//!   cleanly (the state is kept). Without a display or a GPU adapter the explorer says so in one
//!   line and exits with status 1.
//! - egui lays out and tessellates the widgets; the triangles of the window's own layer (panels,
//!   text, widget frames) are drawn by our pipeline `shaders/ui_mesh.wgsl` (`mesh`), tooltips and
//!   menus by egui-wgpu. The pictures are the same (a test compares the two; in the window
//!   egui-wgpu also dithers, by one level), but egui-wgpu's shader carries an optional manual
//!   texture filter that a software rasteriser pays for on every pixel even when it is off, which
//!   made the UI frame nearly twice as slow on llvmpipe.
//!
//! # Keyboard
//!
//! | keys | what they do |
//! |---|---|
//! | Tab, Shift+Tab | next, previous slider (past the value fields and reset buttons between) |
//! | Left, Right | small step of the focused slider |
//! | PageUp, PageDown | a tenth of the focused slider's range (on its logarithmic rail, if any) |
//! | Home, End | the ends of the focused slider's range |
//! | mouse wheel | steps the slider under the pointer (the panel does not scroll meanwhile) |
//! | Ctrl+Z; Ctrl+Shift+Z or Ctrl+Y | undo; redo |
//! | Ctrl+S, Ctrl+O | save, load NAME.toml (the toolbar's file name) |
//! | Ctrl+V over the window | open a link (a text field being edited gets its own paste) |
//! | F11 | presentation mode on and off |
//! | Left, Right; Space (presenting) | previous, next step of the tour; play and pause |
//! | ? or F1 | the sheet of these shortcuts |
//! | Esc | close the sheet; leave presentation mode |
//!
//! # Links
//!
//! Copy link writes the whole state (parameters, coupling and backbone, family, γ range, selected
//! γ, units, what the plot shows; not the theme) as one line that names only what differs from the
//! paper's data, e.g. `dx2:c=2;fam=p:8e4,1.2e5,1.5e5;sel=1.2~3f9d4c`: the version after `dx`, then
//! `KEY=VALUE` fields joined by `;` (the parameters by their CLI keys in SI units, `cp` coupling,
//! `bb` backbone, `fam` KEY:V1,V2,…, `gr` γ MIN,MAX,N, `lg` log γ, `sel` selected γ, `x`
//! gamma|hz|rpm, `o` engine order, `au` a|urad|deg, `la`, `s1`, `s2` log a, show a1, show a2 as 0
//! or 1), then `~` and a six-hex-digit check (FNV-1a, 32 bits, of everything before the `~`, low
//! 24 bits). Numbers are written in the shortest form that reads back as the same f64, so a link
//! opens exactly the state it was made from (tested on random states). A link is written in the
//! lowest version that holds its state: version 2 for the first harmonic (a link without `sv`
//! means it, as when it was the default), else version 3 with `sv=m|f` (multi-harmonic or first
//! harmonic), `,hN` for a fixed H and `,tTOL` for a tolerance other than the default; a state
//! with a Tolerance scatter is version 4, with `sp=KEY:SHAPE:WIDTH,…` (`sp=mu:uniform:25%`, the
//! `[spread]` table's entries). Versions 1 (without the unit and plot fields) to 3 are still
//! read. A damaged, foreign or newer link is
//! refused with a message and changes nothing. Paste it over the window (Ctrl+V), open it with
//! `damper-explorer --open LINK`, draw it with `render --state LINK`, or make one on the command
//! line with `link`.
//!
//! # Tested under load
//!
//! CI also runs the window under Xvfb through a torture (`.ci/window-check`): a storm of 65 sizes,
//! 1×1, minimise and restore, unmap and map; about 7 s, and it fails unless frames were drawn at
//! 1×1 and after the restore. The explorer's memory over the offscreen soak: −10.7 MB over 10 000
//! frames (peak 135 MB), +5.2 MB over CI's 1 000; the limit is 20 MB; no GPU error.

mod central;
pub mod damper;
pub mod design;
mod design_gpu;
pub mod design_view;
pub mod engine_view;
pub mod error;
pub mod export;
pub mod figure;
pub mod gpu;
pub mod gpu_health;
pub mod headless;
pub mod history;
pub mod hover;
mod keys;
pub mod link;
#[cfg(feature = "own-ui-meshes")]
pub mod mesh;
pub mod orders;
pub mod panel;
mod persist;
pub mod pins;
pub mod present;
mod readouts;
pub mod resonance;
pub mod resonance_view;
pub mod runup;
mod solve;
pub mod state;
pub mod status;
pub mod sweet_spot;
pub mod task;
pub mod tolerance;
pub mod toolbar;
mod torture;
pub mod validate;
pub mod views;
mod window;
pub mod worker;

pub use error::AppError;
pub use toolbar::Action;
pub use window::{ExplorerApp, WindowOptions, run_window, run_window_with};

use egui::{Color32, Ui};
use std::path::PathBuf;

use crate::model::grid::Curve;
use crate::study::claims;
use state::AppState;
use status::Status;
use validate::Validator;

pub struct Explorer {
    pub state: AppState,
    /// The curves shown, their solve and its worker.
    solves: solve::Solves,
    /// Counts validation results: with the solves', part of the resonance plot's key.
    validations: u64,
    /// The resonance plot and its last build.
    resonance: resonance_view::ResonanceView,
    /// Curves kept for comparison ("Pin"), drawn faded behind the current ones.
    pub pins: pins::Pins,
    /// The paper's first harmonic of the current inputs, drawn faded behind the curves.
    pub first_harmonic: solve::FirstHarmonicOverlay,
    /// Undo and redo of the design.
    history: history::History,
    /// The column beside the damper: readouts, claims, the comparison with a pin.
    info: readouts::InfoColumn,
    /// Presentation mode and its tour.
    tour: present::Tour,
    /// Whether the keyboard shortcut sheet is open.
    pub shortcuts_open: bool,
    /// The panel's sliders in the last frame (Tab moves between them).
    sliders: panel::Sliders,
    /// The damper beside the loop: its animation and the section it drew.
    damper: damper::DamperPane,
    family_text: String,
    status: Option<Status>,
    /// The time-domain check of the first curve and its last result.
    pub validator: Validator,
    /// The run-up overlay's controls, its job and its last result.
    pub runup: runup::RunUpPanel,
    pub orders: orders::OrdersPanel,
    /// The Engine view's Campbell diagram and its cached pictures.
    pub engine: engine_view::EnginePanel,
    /// The Tolerance section's controls, its study and what it shows.
    pub tolerance: tolerance::TolerancePanel,
    /// The toolbar's file row: the file name, the pictures' size, the export under way.
    pub exporter: export::Exporter,
    /// Where the state is kept between sessions.
    keeper: persist::Keeper,
    applied_dark: Option<bool>,
    /// Where set, egui's triangles of the main layer are drawn by our pipeline (see `mesh`);
    /// only where its GPU resources were installed.
    #[cfg(feature = "own-ui-meshes")]
    pub ui_meshes: Option<mesh::UiMeshes>,
    /// Only the resonance plot, filling the window (the plot's PNG export).
    pub plot_only: bool,
    /// The Design view: its settings, its studies on workers and what they found.
    pub design: design::Design,
    /// Every solve in the frame (offscreen pictures, benchmarks): the same picture every time.
    pub synchronous: bool,
    /// A pointer is down: a slider may be moving.
    dragging: bool,
}

impl Explorer {
    /// A new explorer on `state`; `persist` is where the state is saved as it changes.
    pub fn new(state: AppState, persist: Option<PathBuf>) -> Explorer {
        Explorer::with_solving(state, persist, false)
    }

    /// An explorer that solves every change in the frame that asks for it: a picture of a state
    /// is then the same every time (offscreen renders, benchmarks).
    pub fn offscreen(state: AppState) -> Explorer {
        Explorer::with_solving(state, None, true)
    }

    /// As [`Explorer::offscreen`], its first solve telling `progress` (points done, points in
    /// all) as it goes: a long render's progress bar.
    pub fn offscreen_reporting(
        state: AppState,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Explorer {
        let mut app = Explorer::unsolved(state, None, true);
        app.solve_now(progress);
        app.solve_if_needed();
        app
    }

    fn with_solving(state: AppState, persist: Option<PathBuf>, synchronous: bool) -> Explorer {
        let mut app = Explorer::unsolved(state, persist, synchronous);
        app.solve_if_needed();
        app
    }

    fn unsolved(state: AppState, persist: Option<PathBuf>, synchronous: bool) -> Explorer {
        let family_text = panel::family_values_text(&state);
        let history = history::History::new(&state);
        Explorer {
            state,
            solves: solve::Solves::default(),
            validations: 0,
            resonance: resonance_view::ResonanceView::default(),
            pins: Default::default(),
            first_harmonic: Default::default(),
            history,
            info: readouts::InfoColumn::default(),
            tour: present::Tour::default(),
            shortcuts_open: false,
            sliders: panel::Sliders::default(),
            damper: damper::DamperPane::default(),
            family_text,
            status: None,
            validator: Validator::default(),
            runup: runup::RunUpPanel::default(),
            orders: orders::OrdersPanel::default(),
            engine: engine_view::EnginePanel::default(),
            tolerance: tolerance::TolerancePanel::default(),
            exporter: export::Exporter::default(),
            keeper: persist::Keeper::at(persist),
            applied_dark: None,
            #[cfg(feature = "own-ui-meshes")]
            ui_meshes: None,
            plot_only: false,
            design: design::Design::default(),
            synchronous,
            dragging: false,
        }
    }

    /// What the resonance plot draws faded behind the current curves.
    pub fn behind(&self) -> resonance::Behind<'_> {
        resonance::Behind {
            pinned: self.pins.curves(),
            first_harmonic: self.first_harmonic.curves(),
            runup: self.runup_shown(),
            orders: self.orders_shown(),
            envelope: self.envelope_shown(),
        }
    }

    /// The curves shown (the current inputs', or the last good ones where those cannot be
    /// solved).
    pub fn curves(&self) -> &[Curve] {
        self.solves.curves()
    }

    /// Why the current inputs have no curves of their own, if so.
    pub fn solve_error(&self) -> Option<&str> {
        self.solves.error()
    }

    /// How long the last solve took, in seconds.
    pub fn solve_seconds(&self) -> f64 {
        self.solves.seconds()
    }

    /// The paper's claims on the curves shown.
    pub fn claims(&self) -> &[claims::Claim] {
        self.solves.claims()
    }

    /// The curves shown are a preview (a slider is being dragged).
    pub fn preview(&self) -> bool {
        self.solves.preview()
    }

    /// A solve is under way on the worker (the curves shown are older, or a preview).
    pub fn solving(&self) -> bool {
        self.solves.solving()
    }

    /// The curves shown are the full answer to the current inputs (or the inputs cannot be
    /// solved and say why): nothing is left to wait for.
    pub fn settled(&self) -> bool {
        self.solves.settled(&self.state)
    }

    /// The resonance plot last drawn (its data in the units shown).
    pub fn resonance_plot(&self) -> Option<std::sync::Arc<crate::render::Plot>> {
        self.resonance.plot()
    }

    /// Where the side section was drawn in the last frame, in points.
    pub fn section_rect(&self) -> Option<egui::Rect> {
        self.damper.section_rect()
    }

    /// Counts what the plot has been given to show (curves, validations): a change is a new
    /// picture.
    pub fn generation(&self) -> u64 {
        self.validations + self.solves.generation()
    }

    /// Whether a validation (the simulation of the first curve) is under way.
    pub fn validation_running(&self) -> bool {
        self.validator.running().is_some()
    }

    /// What the side section showed in the last frame (none where it was not drawn).
    pub fn section_state(&self) -> Option<crate::render::SchematicState> {
        self.damper.section_state()
    }

    /// The section's frame in the last frame (its rect's size in pixels, its rows of labels).
    pub fn section_frame(
        &self,
        pixels_per_point: f32,
    ) -> Option<crate::render::section::SectionFrame> {
        self.damper.section_frame(pixels_per_point)
    }

    /// The phase of the animated motion (a picture of one instant).
    pub fn set_phase(&mut self, theta: f64) {
        self.damper.set_phase(theta);
    }

    /// The status line's message, if any (solve errors are shown instead of it).
    pub fn status(&self) -> Option<&str> {
        self.status.as_ref().map(Status::text)
    }

    /// The whole UI, for the window, the tests and the offscreen render alike.
    pub fn ui(&mut self, ui: &mut Ui) {
        self.layout(ui);
        self.gpu_health(ui.ctx());
        #[cfg(feature = "own-ui-meshes")]
        if let Some(m) = &mut self.ui_meshes {
            m.take_over(ui.ctx(), ui.layer_id());
        }
    }

    /// Draws egui's triangles of the main layer with our pipeline, where the build has it (the
    /// default feature `own-ui-meshes`); call only once our GPU resources are installed.
    pub fn own_ui_meshes(&mut self) {
        #[cfg(feature = "own-ui-meshes")]
        {
            self.ui_meshes = Some(Default::default());
        }
    }

    /// Shows what the GPU refused in the last frame's callbacks; where our drawing of egui's
    /// triangles failed, egui-wgpu draws them from now on.
    fn gpu_health(&mut self, ctx: &egui::Context) {
        let health = gpu::GpuHealth::of(ctx);
        if let Some(e) = health.take_view_error() {
            self.status = Some(Status::Error(format!(
                "the GPU refused a view's buffers ({e}); it is tried again on the next frame"
            )));
        }
        #[cfg(feature = "own-ui-meshes")]
        if self.ui_meshes.is_some()
            && let Some(e) = health.meshes_error()
        {
            self.ui_meshes = None;
            self.status = Some(Status::Error(format!(
                "the GPU refused the UI's own drawing ({e}); egui-wgpu draws the UI instead"
            )));
        }
    }

    fn layout(&mut self, ui: &mut Ui) {
        if self.applied_dark != Some(self.state.dark) {
            ui.ctx().set_visuals(if self.state.dark {
                egui::Visuals::dark()
            } else {
                egui::Visuals::light()
            });
            self.applied_dark = Some(self.state.dark);
        }
        self.damper
            .advance(ui.input(|i| i.time), self.state.animate);
        // a tour's transition moves the parameters as a drag does: previews until it ends
        self.dragging = ui.input(|i| i.pointer.any_down()) || self.tour.moving();
        self.solves.set_repaint(ui.ctx());
        // Panels draw no fill of their own: the target is cleared to the panel colour already, and
        // on a software rasteriser every full-window fill costs several milliseconds.
        let style = ui.style().clone();
        let side = egui::Frame::side_top_panel(&style).fill(Color32::TRANSPARENT);
        let central = egui::Frame::central_panel(&style).fill(Color32::TRANSPARENT);
        if self.plot_only {
            self.solve_if_needed();
            // the legend first, so the plot gets what its wrapped lines leave
            egui::Panel::bottom("legend").frame(side).show(ui, |ui| {
                let entries =
                    resonance::legend_entries(self.solves.curves(), self.behind(), self.state.dark);
                let note = resonance::legend_note(self.validation_shown().is_some());
                resonance_view::legend_ui(ui, &entries, note);
                // a picture of the plot alone says what it shows
                ui.weak(resonance::annotation(&self.state));
            });
            egui::CentralPanel::default().frame(central).show(ui, |ui| {
                let h = ui.available_height().max(60.0);
                self.resonance_ui(ui, h, false);
            });
            return;
        }
        let ctx = ui.ctx().clone();
        if self.engine.only.is_some() {
            // one pane of the Engine view, filling the picture
            self.solve_if_needed();
            self.poll_orders(&ctx);
            self.poll_engine(&ctx);
            egui::CentralPanel::default()
                .frame(central)
                .show(ui, |ui| self.engine_ui(ui));
            return;
        }
        self.shortcuts(&ctx);
        self.tour_frame(&ctx);
        // the wheel over a slider steps it: the panel must not scroll then
        let wheel = egui::containers::scroll_area::ScrollSource {
            mouse_wheel: !self.sliders.hovered,
            ..Default::default()
        };
        let mut notes = self.sweet_spot_notes();
        for (key, text) in self.robust_notes() {
            match notes.iter_mut().find(|(k, _)| *k == key) {
                Some((_, t)) => *t = format!("{t}\n\n{text}"),
                None => notes.push((key, text)),
            }
        }
        let mut sliders = panel::Sliders {
            notes,
            ..Default::default()
        };
        egui::Panel::left("parameters")
            .frame(side)
            .resizable(true)
            .default_size(if self.tour.is_on() { 300.0 } else { 330.0 })
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .scroll_source(wheel)
                    .show(ui, |ui| {
                        if self.tour.is_on() {
                            self.tour_panel_ui(ui, &mut sliders);
                        } else if let Some(m) = panel::panel_with_ui(
                            ui,
                            &mut self.state,
                            &mut self.family_text,
                            &mut sliders,
                        ) {
                            self.status = Some(Status::Error(m));
                        }
                        if !self.tour.is_on() {
                            self.runup_ui(ui);
                            self.orders_ui(ui);
                            self.tolerance_ui(ui);
                        }
                        self.sweet_spot_marker(ui, &sliders);
                        self.robust_marker(ui, &sliders);
                    });
            });
        self.sliders = sliders;
        self.solve_if_needed();
        self.first_harmonic_if_needed();
        self.design
            .update(&self.state.params, &self.state.solver.spec(), &ctx);
        self.poll_validation();
        self.poll_runup();
        self.poll_orders(&ctx);
        self.poll_engine(&ctx);
        self.poll_tolerance();
        self.poll_robust();
        self.poll_export();
        if !self.tour.is_on() {
            egui::Panel::top("toolbar")
                .frame(side)
                .show(ui, |ui| self.toolbar_ui(ui));
        }
        egui::Panel::bottom("status")
            .frame(side)
            .show(ui, |ui| self.status_line_ui(ui));
        egui::CentralPanel::default()
            .frame(central)
            .show(ui, |ui| self.central_ui(ui));
        if self.shortcuts_open {
            self.shortcut_sheet_ui(&ctx);
        }
        if self.state.animate {
            ui.ctx().request_repaint();
        }
        let dragging = ui.input(|i| i.pointer.any_down());
        // a change is one undo step once it is finished: not mid-drag, not mid-typing, not
        // while the tour moves the parameters
        let moving = self.tour.moving();
        if !dragging && !moving && !ctx.text_edit_focused() {
            self.history.commit(&self.state);
        }
        self.autosave(dragging);
    }
}
