//! The files the program writes and scripts read: the atomic writer every file goes through
//! and the guarded reader ([`files`]), the sweep's CSV and JSON ([`report`]), a map's and an
//! optimisation's ([`study_report`]) and a tolerance study's ([`tolerance_report`]), and a
//! shard's part of either as read back ([`part`]).
//!
//! Imports `model` and `study`; nothing above them.

pub mod files;
pub mod part;
pub mod report;
pub mod study_report;
pub mod tolerance_report;
