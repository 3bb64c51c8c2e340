//! The files scripts rely on: the sweep's JSON and CSV, and atomic writes.

use serde_json::{Value, json};
use std::fs;
use std::io::Write;
use std::path::Path;

use crate::model::grid::Curve;
use crate::model::steady::SteadyState;

fn solution_json(s: &SteadyState) -> Value {
    json!({
        "a1": s.a1,
        "a2": s.a2,
        "phase1": s.phase1,
        "phase2": s.phase2,
        "torque_amplitude": s.torque_amplitude,
        "within_microslip": s.within_microslip,
        "stable": s.stable,
        "amp1_rad": s.amp1,
        "amp2_rad": s.amp2,
        "ms": s.ms,
        "gross_slip_share": s.gross_slip_share,
        "energy_discs_j": s.energy_discs,
        "energy_oil_j": s.energy_oil,
        "heat_discs_w": s.heat_discs,
        "heat_oil_w": s.heat_oil,
    })
}

/// One curve as the sweep's JSON object.
pub fn curve_json(c: &Curve) -> Value {
    let d = &c.derived;
    json!({
        "label": c.label,
        "solver": c.solver.name(),
        "params": c.params,
        "derived": {
            "eta3": d.eta3, "kappa": d.kappa, "ms": d.ms, "k": d.k, "omega0": d.omega0,
            "phi_st": d.phi_st, "phi_s": d.phi_s, "kappa1": d.kappa1, "nu": d.nu, "iz": d.iz,
            "k1": d.k1, "k2": d.k2, "beta": d.beta, "p1": d.p1, "n": d.n, "z": d.z, "b": d.b,
        },
        "points": c.points.iter().map(|p| json!({
            "gamma": p.gamma,
            "solutions": p.solutions.iter().map(solution_json).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

/// The unit of each number in the sweep's JSON and CSV ("1" where it is a pure number).
pub fn units_json() -> Value {
    json!({
        "gamma": "1 (ω/ω0)", "a1": "1 (A1/φst)", "a2": "1 (A2/φst)",
        "phase1": "rad", "phase2": "rad", "torque_amplitude": "N m", "ms": "N m",
        "amp1_rad": "rad", "amp2_rad": "rad", "gross_slip_share": "1 (of the period)",
        "energy_discs_j": "J per cycle", "energy_oil_j": "J per cycle",
        "heat_discs_w": "W", "heat_oil_w": "W",
        "params": "SI: p N/m², mu 1, c N m s, m0 and mm N m, r h1 h2 l d m, i1 i2 i3 kg m², g Pa",
        "derived": "SI: omega0 rad/s, phi_st and phi_s rad, k N m/rad, ms N m",
    })
}

/// `{"units": {...}, "curves": [...]}`, pretty-printed.
pub fn curves_json(curves: &[Curve]) -> String {
    let v = json!({
        "units": units_json(),
        "curves": curves.iter().map(curve_json).collect::<Vec<_>>(),
    });
    let mut s = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s
}

pub const CSV_HEADER: &str =
    "curve,gamma,branch,a1,a2,phase1,phase2,torque_amplitude,within_microslip,stable";

/// A CSV field, quoted where it must be.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per solution.
pub fn curves_csv(curves: &[Curve]) -> String {
    curves_csv_with_x(curves, None)
}

/// A frequency column for the CSV: its name (with its unit) and, for each curve, the factor
/// from γ to it.
pub type XColumn<'a> = (&'a str, &'a dyn Fn(&Curve) -> f64);

/// [`curves_csv`], with the frequency column `x` after `curve` where given.
pub fn curves_csv_with_x(curves: &[Curve], x: Option<XColumn>) -> String {
    let mut out = match x {
        Some((name, _)) => CSV_HEADER.replacen("curve,", &format!("curve,{name},"), 1),
        None => String::from(CSV_HEADER),
    };
    out.push('\n');
    for c in curves {
        let label = csv_field(&c.label);
        let factor = x.map(|(_, f)| f(c));
        for p in &c.points {
            let xcol = factor.map_or(String::new(), |k| format!(",{}", p.gamma * k));
            for (i, s) in p.solutions.iter().enumerate() {
                let stable = s.stable.map(|b| b.to_string()).unwrap_or_default();
                out.push_str(&format!(
                    "{label}{xcol},{},{i},{},{},{},{},{},{},{stable}\n",
                    p.gamma, s.a1, s.a2, s.phase1, s.phase2, s.torque_amplitude, s.within_microslip
                ));
            }
        }
    }
    out
}

/// Writes through a temporary file in the same folder and a rename, so a reader never sees a
/// half-written file and a failed write leaves the old one intact; the folder is synced after
/// the rename so the new name survives a crash.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"))?;
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.tmp-{}-{n}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)?;
        // best effort: not every platform can open a folder to sync it
        if let Ok(d) = fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
