//! `bench`: the standard workloads and their median times.

use clap::Args;
use serde_json::{Map, Value, json};

use super::{CliError, emit};
use crate::bench::{
    Workload, map_gpu_workload, median_seconds, render_workload, signal_frame_workload,
    ui_frame_design_mapping_workload, ui_frame_design_workload, ui_frame_egui_wgpu_workload,
    ui_frame_workload, workloads,
};

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Only the workloads whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
}

pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let (as_json, only) = (args.json, args.only.as_deref());
    let mut results = Map::new();
    let mut table = String::new();
    let wanted = |name: &str| only.is_none_or(|o| name.contains(o));
    let mut all = workloads()?;
    type Make = fn() -> Result<Workload, String>;
    let gpu_workloads: [(&str, Make); 7] = [
        ("render_frame_1600x1000", render_workload),
        ("ui_frame_1600x1000", ui_frame_workload),
        ("ui_frame_1600x1000_egui_wgpu", ui_frame_egui_wgpu_workload),
        ("ui_frame_design_1600x1000", ui_frame_design_workload),
        (
            "ui_frame_design_mapping_1600x1000",
            ui_frame_design_mapping_workload,
        ),
        ("map_closed_form_256_gpu", map_gpu_workload),
        ("signal_frame_1600x1000", signal_frame_workload),
    ];
    let names: Vec<&str> = all
        .iter()
        .map(|w| w.name)
        .chain(gpu_workloads.iter().map(|(n, _)| *n))
        .collect();
    if !names.iter().any(|n| wanted(n)) {
        return Err(CliError::Input(format!(
            "no workload's name contains '{}' (workloads: {})",
            only.unwrap_or_default(),
            names.join(", ")
        )));
    }
    for (name, make) in gpu_workloads {
        if wanted(name) {
            match make() {
                Ok(w) => all.push(w),
                Err(why) => {
                    results.insert(name.into(), json!({ "skipped": why }));
                    table.push_str(&format!("{name:<38} skipped: {why}\n"));
                }
            }
        }
    }
    for mut w in all {
        if !wanted(w.name) {
            continue;
        }
        let (median, runs) = median_seconds(&mut w.run).map_err(CliError::Run)?;
        results.insert(w.name.into(), json!({"median_s": median, "runs": runs}));
        table.push_str(&format!(
            "{:<38} median {:>12.3} µs  ({runs} runs)\n",
            w.name,
            median * 1e6
        ));
    }
    if as_json {
        emit(None, &format!("{}\n", Value::Object(results)))
    } else {
        emit(None, &table)
    }
}
