//! The files the program writes and scripts read: the atomic writer every file goes through
//! and the guarded reader ([`files`]), the sweep's CSV and JSON ([`report`]), a map's and an
//! optimisation's ([`study_report`]) and a tolerance study's ([`tolerance_report`]).
//!
//! Imports `format` and `model`; nothing above them.

pub mod files;
pub mod report;
pub mod study_report;
pub mod tolerance_report;
