//! damper-explorer: Z. Skup's frictional torsion damper, solved and drawn.
//!
//! `model` is the physics (pure f64), `report` turns results into the files scripts read, `cli`
//! is the headless command line, `units` the engineering units the explorer and the CLI show.

pub mod app;
pub mod bench;
pub mod cli;
pub mod files;
pub mod gpu_map;
pub mod model;
pub mod render;
pub mod report;
pub mod study_report;
pub mod tolerance_report;
pub mod units;
