//! The files scripts rely on: the sweep's JSON and CSV, written point by point.
//!
//! The JSON is the pretty-printed `{"curves": [...]}` that `serde_json` writes for the whole
//! value (keys in alphabetical order), produced one point at a time so that memory does not grow
//! with the grid: each point is pretty-printed alone and indented to its depth, which gives the
//! same bytes (a test compares the two).

use serde_json::{Value, json};
use std::io::{self, Write};
use std::path::Path;

use crate::model::grid::{Curve, Point};
use crate::model::params::{DamperParams, Derived};
use crate::model::steady::SteadyState;

fn solution_json(s: &SteadyState) -> Value {
    let (h1, h2) = s.harmonics();
    let (a1_max, a2_max, drift, kept) = match &s.motion {
        Some(m) => (m.a1_max(), m.a2_max(), m.drift_per_period(), m.harmonics),
        None => (s.a1, s.a2, 0.0, 1),
    };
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
        "residual": s.residual,
        "error_estimate": s.error_estimate,
        "harmonics": {"a1": h1, "a2": h2},
        "harmonics_kept": kept,
        "a1_max": a1_max,
        "a2_max": a2_max,
        "drift_per_period": drift,
    })
}

/// One point as the sweep's JSON object: its solutions, and why where there is none.
pub fn point_json(p: &Point) -> Value {
    let mut v = json!({
        "gamma": p.gamma,
        "solutions": p.solutions.iter().map(solution_json).collect::<Vec<_>>(),
    });
    if let (Some(why), Some(map)) = (&p.why, v.as_object_mut()) {
        map.insert("why".into(), json!(why));
    }
    v
}

fn derived_json(d: &Derived) -> Value {
    json!({
        "eta3": d.eta3, "kappa": d.kappa, "ms": d.ms, "k": d.k, "omega0": d.omega0,
        "phi_st": d.phi_st, "phi_s": d.phi_s, "kappa1": d.kappa1, "nu": d.nu, "iz": d.iz,
        "k1": d.k1, "k2": d.k2, "beta": d.beta, "p1": d.p1, "n": d.n, "z": d.z, "b": d.b,
    })
}

/// One curve as the sweep's JSON object.
pub fn curve_json(c: &Curve) -> Value {
    json!({
        "label": c.label,
        "solver": c.solver.name(),
        "params": c.params,
        "derived": derived_json(&c.derived),
        "points": c.points.iter().map(point_json).collect::<Vec<_>>(),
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
        "residual": "1 (‖F‖ of the balance, over the excitation)",
        "error_estimate": "1 (relative error of a1 and a2 the solver estimates; null: none made)",
        "harmonics": "1 (amplitude of harmonic k over φst, at index k)",
        "harmonics_kept": "1 (the highest harmonic solved)",
        "a1_max": "1 (largest |φ1| over φst)", "a2_max": "1 (largest |φ2| over φst)",
        "drift_per_period": "1 (φ1's net slip per period over φst)",
        "params": "SI: p N/m², mu 1, c N m s, m0 and mm N m, r h1 h2 l d m, i1 i2 i3 kg m², g Pa",
        "derived": "SI: omega0 rad/s, phi_st and phi_s rad, k N m/rad, ms N m",
    })
}

/// `value` pretty-printed, every line after the first indented by `indent` spaces.
fn pretty_at(value: &Value, indent: usize) -> String {
    let text = serde_json::to_string_pretty(value).unwrap_or_else(|_| "null".into());
    let pad = format!("\n{}", " ".repeat(indent));
    text.replace('\n', &pad)
}

/// What a curve's JSON holds besides its points.
pub struct CurveHeader<'a> {
    pub label: &'a str,
    pub params: &'a DamperParams,
    pub derived: &'a Derived,
    pub solver: &'a str,
}

/// The sweep's JSON, written as it is computed: `begin_curve`, `point`…, `end_curve` per curve,
/// then `finish`.
pub struct JsonWriter<W: Write> {
    w: W,
    curves: usize,
    points: usize,
    solver: String,
}

impl<W: Write> JsonWriter<W> {
    pub fn new(mut w: W) -> io::Result<JsonWriter<W>> {
        w.write_all(b"{\n  \"curves\": [")?;
        Ok(JsonWriter {
            w,
            curves: 0,
            points: 0,
            solver: String::new(),
        })
    }

    pub fn begin_curve(&mut self, h: &CurveHeader) -> io::Result<()> {
        let sep = if self.curves > 0 { "," } else { "" };
        let params = serde_json::to_value(h.params).unwrap_or(Value::Null);
        write!(
            self.w,
            "{sep}\n    {{\n      \"derived\": {},\n      \"label\": {},\n      \"params\": {},\n      \"points\": [",
            pretty_at(&derived_json(h.derived), 6),
            Value::from(h.label),
            pretty_at(&params, 6),
        )?;
        self.curves += 1;
        self.points = 0;
        self.solver = h.solver.to_string();
        Ok(())
    }

    pub fn point(&mut self, p: &Point) -> io::Result<()> {
        let sep = if self.points > 0 { "," } else { "" };
        write!(self.w, "{sep}\n        {}", pretty_at(&point_json(p), 8))?;
        self.points += 1;
        Ok(())
    }

    pub fn end_curve(&mut self) -> io::Result<()> {
        let close = if self.points > 0 { "\n      ]" } else { "]" };
        write!(
            self.w,
            "{close},\n      \"solver\": {}\n    }}",
            Value::from(self.solver.as_str())
        )
    }

    /// Hands what is written so far on (a streamed sweep's reader sees it).
    pub fn flush(&mut self) -> io::Result<()> {
        self.w.flush()
    }

    /// Closes the document (the units come last, as `serde_json` orders the keys) and hands
    /// the writer back.
    pub fn finish(mut self) -> io::Result<W> {
        let close = if self.curves > 0 { "\n  ]" } else { "]" };
        write!(
            self.w,
            "{close},\n  \"units\": {}\n}}\n",
            pretty_at(&units_json(), 2)
        )?;
        Ok(self.w)
    }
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

/// The CSV header, with the frequency column `x` (its name, with its unit) after `curve`.
pub fn csv_header(x: Option<&str>) -> String {
    match x {
        Some(name) => CSV_HEADER.replacen("curve,", &format!("curve,{name},"), 1),
        None => String::from(CSV_HEADER),
    }
}

/// The CSV rows of one point (one per solution) of the curve labelled `label`; `x` is the
/// factor from γ to the frequency column, where there is one.
pub fn csv_rows(out: &mut impl Write, label: &str, x: Option<f64>, p: &Point) -> io::Result<()> {
    let label = csv_field(label);
    let xcol = x.map_or(String::new(), |k| format!(",{}", p.gamma * k));
    for (i, s) in p.solutions.iter().enumerate() {
        let stable = s.stable.map(|b| b.to_string()).unwrap_or_default();
        writeln!(
            out,
            "{label}{xcol},{},{i},{},{},{},{},{},{},{stable}",
            p.gamma, s.a1, s.a2, s.phase1, s.phase2, s.torque_amplitude, s.within_microslip
        )?;
    }
    Ok(())
}

/// A frequency column for the CSV: its name (with its unit) and, for each curve, the factor
/// from γ to it.
pub type XColumn<'a> = (&'a str, &'a dyn Fn(&Curve) -> f64);

/// `{"curves": [...]}`, pretty-printed, for curves already computed.
pub fn curves_json(curves: &[Curve]) -> String {
    let write = || -> io::Result<Vec<u8>> {
        let mut w = JsonWriter::new(Vec::new())?;
        for c in curves {
            w.begin_curve(&CurveHeader {
                label: &c.label,
                params: &c.params,
                derived: &c.derived,
                solver: c.solver.name(),
            })?;
            for p in &c.points {
                w.point(p)?;
            }
            w.end_curve()?;
        }
        w.finish()
    };
    // writing to memory cannot fail
    String::from_utf8(write().unwrap_or_default()).unwrap_or_default()
}

/// One row per solution.
pub fn curves_csv(curves: &[Curve]) -> String {
    curves_csv_with_x(curves, None)
}

/// [`curves_csv`], with the frequency column `x` after `curve` where given.
pub fn curves_csv_with_x(curves: &[Curve], x: Option<XColumn>) -> String {
    let mut out = Vec::new();
    let _ = writeln!(out, "{}", csv_header(x.map(|(name, _)| name)));
    for c in curves {
        let factor = x.map(|(_, f)| f(c));
        for p in &c.points {
            let _ = csv_rows(&mut out, &c.label, factor, p);
        }
    }
    String::from_utf8(out).unwrap_or_default()
}

/// Writes `bytes` to `path` atomically (see [`crate::io::files`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    crate::io::files::write_atomic(path, bytes).map_err(Into::into)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::grid::{CurveSpec, GammaGrid};
    use crate::model::solver::{SolverSpec, solve_curve};
    use crate::study::sweep;

    fn curves() -> Vec<Curve> {
        let grid = GammaGrid::new(0.3, 2.0, 7, false).unwrap();
        let mut specs = sweep::preset("fig4")
            .unwrap()
            .curves(&DamperParams::default(), &[])
            .unwrap();
        specs.push(CurveSpec {
            label: "a \"quoted\", label".into(),
            params: DamperParams {
                mm: 30.0,
                backbone: crate::model::Backbone::Capped,
                ..Default::default()
            },
        });
        specs.push(CurveSpec {
            label: "p = 1.2e5, \"quoted\"".into(),
            params: DamperParams {
                p: 1.2e5,
                ..Default::default()
            },
        });
        // first-harmonic balance refuses the points where that capped loop ratchets
        let hb = SolverSpec::from(Some(crate::model::grid::Solver::HarmonicBalance));
        specs
            .iter()
            .map(|s| solve_curve(s, &grid, &hb).unwrap())
            .collect()
    }

    #[test]
    fn streamed_json_is_serde_json_s_pretty_print_of_the_whole() {
        let cs = curves();
        // the capped curve with a mean torque has points without a solution, and says why
        assert!(cs[3].points.iter().any(|p| p.why.is_some()));
        let whole = json!({
            "units": units_json(),
            "curves": cs.iter().map(curve_json).collect::<Vec<_>>(),
        });
        let want = serde_json::to_string_pretty(&whole).unwrap() + "\n";
        assert_eq!(curves_json(&cs), want);
        let none = json!({ "units": units_json(), "curves": [] });
        let none = serde_json::to_string_pretty(&none).unwrap() + "\n";
        assert_eq!(curves_json(&[]), none);
        // a curve without points closes its list as serde_json does: "[]"
        let empty = vec![Curve {
            points: Vec::new(),
            ..cs[0].clone()
        }];
        let whole = json!({ "units": units_json(), "curves": [curve_json(&empty[0])] });
        let want = serde_json::to_string_pretty(&whole).unwrap() + "\n";
        assert_eq!(curves_json(&empty), want);
    }

    /// The fields of one CSV record (RFC 4180: quoted fields, doubled quotes), read here
    /// without the writer's code.
    fn csv_record(line: &str) -> Vec<String> {
        let mut out = vec![String::new()];
        let (mut quoted, mut chars) = (false, line.chars().peekable());
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    chars.next();
                    out.last_mut().unwrap().push('"');
                }
                ('"', _) => quoted = !quoted,
                (',', false) => out.push(String::new()),
                _ => out.last_mut().unwrap().push(c),
            }
        }
        out
    }

    /// Every CSV value is the JSON's, read by its column's name: a column swapped in the rows
    /// or in the header is caught.
    #[test]
    fn csv_rows_carry_the_json_values() {
        let cs = curves();
        let csv = curves_csv(&cs);
        let json: Value = serde_json::from_str(&curves_json(&cs)).unwrap();
        let mut rows = csv.lines();
        let header = csv_record(rows.next().unwrap());
        // the README's documented header, word for word
        assert_eq!(
            header.join(","),
            "curve,gamma,branch,a1,a2,phase1,phase2,torque_amplitude,within_microslip,stable"
        );
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let mut n = 0;
        for c in json["curves"].as_array().unwrap() {
            for p in c["points"].as_array().unwrap() {
                for (i, s) in p["solutions"].as_array().unwrap().iter().enumerate() {
                    let row = csv_record(rows.next().unwrap());
                    assert_eq!(row.len(), header.len(), "{row:?}");
                    assert_eq!(row[col("curve")], c["label"].as_str().unwrap());
                    assert_eq!(row[col("branch")], i.to_string());
                    let num = |name: &str| row[col(name)].parse::<f64>().unwrap();
                    // serde_json reads floats to within an ulp, not exactly
                    let same = |a: f64, b: &Value| {
                        let b = b.as_f64().unwrap();
                        (a - b).abs() <= 4.0 * f64::EPSILON * b.abs()
                    };
                    assert!(same(num("gamma"), &p["gamma"]), "{row:?}");
                    // a1 and a2 differ, so a swap cannot go unseen
                    assert_ne!(s["a1"], s["a2"]);
                    for name in ["a1", "a2", "phase1", "phase2", "torque_amplitude"] {
                        assert!(same(num(name), &s[name]), "{name}: {row:?} vs {s}");
                    }
                    assert_eq!(
                        row[col("within_microslip")],
                        s["within_microslip"].to_string()
                    );
                    let stable = s["stable"].as_bool().map(|b| b.to_string());
                    assert_eq!(row[col("stable")], stable.unwrap_or_default());
                    n += 1;
                }
            }
        }
        assert_eq!(rows.next(), None);
        assert!(
            n >= 28 && csv.contains("\"p = 1.2e5, \"\"quoted\"\"\""),
            "{n} rows"
        );
    }
}
