//! damper-explorer: Z. Skup's frictional torsion damper, solved and drawn.
//!
//! # The layers
//!
//! Each layer imports only those listed before it, and no two files import each other.
//!
//! - [`format`](mod@format): every number written for a person, and the engineering units the
//!   explorer and the command line show them in (`format::units`; a leaf).
//! - [`numerics`]: generic methods that know nothing of the damper (eigenvalues, the ODE step,
//!   Brent's search, continuation, the one damped Newton (`numerics::newton`), harmonics of an
//!   angle, a cancellable parallel loop, the control (cancel, progress) a long computation
//!   shares with its caller; a leaf).
//! - [`model`]: the physics in plain f64: parameters (`model::params`), friction and its loop
//!   (`friction`, `hysteresis`), the solvers (the closed form, first-harmonic and multi-harmonic
//!   balance in `closed_form`, `harmonic`, `mhb/`, the simulation and the run-up in
//!   `time_domain/`, all behind `solver_api::SteadySolver` and picked by `solver`), the engine's
//!   orders and their steady state (`engine`, `engine_steady`). It imports nothing of the crate
//!   but [`format`](mod@format) and [`numerics`].
//! - [`study`]: the design studies on the model's solvers: the design figures (`figures`,
//!   `objective`, `band_scan`, `limits`), maps and their shards, optimisation, tolerance studies,
//!   the paper's claims, the presets and Campbell diagrams; `study::gpu_map` computes a
//!   closed-form map on the GPU (a wgpu compute shader, the CPU's map its reference).
//! - [`io`]: the atomic writer every file goes through (`io::files`), then the files scripts
//!   read (CSV, JSON): `io::report`, `io::study_report`, `io::tolerance_report`, and a shard's
//!   part of either as read back (`io::part`).
//! - [`render`]: our wgpu pipelines and their WGSL (`shaders/`), offscreen or in a window.
//! - [`app`]: the explorer (egui, winit); [`bench`](mod@bench): the timed workloads
//!   (`bench::scene`, the renderer's reference frame); [`cli`]: the command line, headless.
//!
//! # Where a change goes
//!
//! - **An objective**: its variant and its row in `study/figures.rs` (`Objective`,
//!   `OBJECTIVES`: name, unit, direction, and `of_state`, its value for one steady state);
//!   every study, the CLI's `--objective` and the explorer's lists read that table.
//! - **A parameter**: its field of `model::DamperParams` with its arms in `get` and
//!   `field_mut`, its `Key`, and its row in `model::params::KEYS` (name, symbol, SI unit,
//!   accepted range, and the panel's unit, scale and slider range) and in `GROUPS` (the panel's
//!   order); the CLI, state files, links, the panel and the map labels read those tables.
//! - **A solver**: a module in `model/` implementing `model::solver_api::SteadySolver`, its
//!   variant of `model::grid::Solver`, and its arm in `model::solver::solver_for`.
//! - **A view**: a pipeline in `render/` (its module and its shader in `shaders/`), its arms in
//!   `render::view` (`ViewRef` and `Painter`: new, prepare, paint, which the offscreen
//!   renderer and the window's egui callbacks both draw through), in `render::ViewContent`
//!   (what an offscreen frame holds) and `app::gpu::Content` (what a window's callback holds),
//!   and what it draws computed in `app/views.rs` (the Engine tab's in `app/engine_view.rs`).
//! - **A background job in the explorer**: `app::task::Task` (a thread, its
//!   `numerics::control::Control` of cancel flag, progress count and the window to wake, its
//!   result taken once), held by `app::task::Latest` where newer inputs replace it on a shared
//!   pool; the curves' solves, the Design view's maps and every other long job run as one, and
//!   every long function of the model and the studies takes that `&Control`.
//! - **A picture on the command line**: a `cli/*_png.rs` beside the others, drawing the
//!   explorer's own plot of it (`app::design_view::result_plot`, `app::engine_view`, …) and its
//!   labels with `cli::map_png::write_picture`, which draws egui offscreen as the explorer's
//!   `app::headless` does.
//! - **A command-line flag**: the command's arguments in `cli/<command>.rs` (flags that `map`
//!   and `optimize` share in `cli/study_args.rs`, parameter flags in `cli/mod.rs`), and the
//!   command's section of the `cli` module docs.

pub mod app;
pub mod bench;
pub mod cli;
pub mod format;
pub mod io;
pub mod model;
pub mod numerics;
pub mod render;
pub mod study;
