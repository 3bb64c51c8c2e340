//! Tolerance studies as the files scripts read: the summary as JSON, the designs as CSV, and a
//! shard's part (its rows, digested) that `merge` joins into the same JSON, bit for bit.

use serde_json::{Map, Value, json};

use crate::io::part::{Part, check_digest, seal};
use crate::io::report::csv_field;
use crate::io::study_report::{
    band_json, mhb_json, objective_json, opt_f64, solver_name, study_of, uint,
};
use crate::model::grid::Solver;
use crate::study::limits::Limit;
use crate::study::map::{MAX_REASONS, Shard};
use crate::study::tolerance::{
    Block, Envelope, Row, Sampling, Spread, ToleranceResult, ToleranceSpec, stats,
};

/// The fields that define a study: equal in every part of one.
pub fn definition(spec: &ToleranceSpec) -> Map<String, Value> {
    let first = &spec.objectives[0];
    let mut m = Map::new();
    m.insert("kind".into(), json!("tolerance"));
    m.insert(
        "objectives".into(),
        spec.objectives
            .iter()
            .map(|s| objective_json(s.objective))
            .collect::<Vec<_>>()
            .into(),
    );
    m.insert("band".into(), band_json(&first.band));
    m.insert("solver".into(), json!(solver_name(first, &spec.base)));
    if first.solver.resolve(&spec.base) == Solver::MultiHarmonic {
        m.insert("mhb".into(), mhb_json(&first.solver.mhb));
    }
    m.insert("params".into(), json!(spec.base));
    m.insert(
        "spreads".into(),
        json!(spec.spreads.iter().map(Spread::text).collect::<Vec<_>>()),
    );
    m.insert(
        "limits".into(),
        json!(spec.limits.iter().map(Limit::text).collect::<Vec<_>>()),
    );
    m.insert("samples".into(), json!(spec.samples));
    m.insert("sampling".into(), json!(spec.sampling.name()));
    m.insert("seed".into(), json!(spec.seed));
    m.insert("indices".into(), json!(spec.indices));
    m
}

/// The study a definition names, checked as the command line's is.
pub fn spec_of(v: &Value) -> Result<ToleranceSpec, String> {
    if v["kind"].as_str() != Some("tolerance") {
        return Err("it is not a tolerance study".into());
    }
    let objectives = v["objectives"]
        .as_array()
        .filter(|a| !a.is_empty())
        .ok_or("objectives is not a list")?;
    let mut studies = Vec::with_capacity(objectives.len());
    let mut base = None;
    for o in objectives {
        let mut one = v.clone();
        one["objective"] = o.clone();
        let (s, b) = study_of(&one)?;
        studies.push(s);
        base = Some(b);
    }
    let base = base.ok_or("no objective")?;
    let texts = |name: &str| -> Result<Vec<String>, String> {
        v[name]
            .as_array()
            .and_then(|a| {
                a.iter()
                    .map(|s| s.as_str().map(str::to_string))
                    .collect::<Option<Vec<_>>>()
            })
            .ok_or(format!("{name} is not a list of texts"))
    };
    let spreads = Spread::parse_all(&texts("spreads")?).map_err(|e| e.to_string())?;
    let limits = texts("limits")?
        .iter()
        .map(|t| Limit::parse(t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    let sampling = Sampling::parse(v["sampling"].as_str().ok_or("sampling is missing")?)
        .map_err(|e| e.to_string())?;
    let seed = u32::try_from(uint(&v["seed"], "seed")?).map_err(|_| "seed is too large")?;
    let indices = v["indices"].as_bool().ok_or("indices is missing")?;
    ToleranceSpec::new(
        base,
        spreads,
        studies,
        limits,
        uint(&v["samples"], "samples")?,
        sampling,
        seed,
        indices,
    )
    .map_err(|e| e.to_string())
}

fn interval((lo, hi): (f64, f64)) -> Value {
    json!([lo, hi])
}

/// The summary of a study (complete, or the rows done so far), with the envelope if asked.
pub fn tolerance_json(r: &ToleranceResult, envelope: Option<&Envelope>) -> String {
    let spec = &r.spec;
    let mut m = definition(spec);
    m.insert("designs".into(), json!(spec.rows()));
    m.insert("solved".into(), json!(r.computed()));
    let figures: Vec<Value> = (0..spec.figures().len())
        .map(|f| {
            let s = r.figure(f);
            let mut o = objective_json(s.study.objective);
            let role = match f < spec.objectives.len() {
                true => "objective",
                false => "limit",
            };
            o["role"] = json!(role);
            o["nominal"] = json!(s.nominal);
            o["solved"] = json!(s.solved);
            o["no_answer"] = json!(s.no_answer);
            let mut flagged = Map::new();
            for (name, n) in r.flag_counts(f) {
                flagged.insert(name.into(), json!(n));
            }
            o["flagged"] = Value::Object(flagged);
            if let Some(sum) = &s.summary {
                o["answered"] = json!(sum.answered);
                o["mean"] = json!(sum.mean);
                o["std"] = json!(sum.std);
                o["min"] = json!(sum.min);
                o["max"] = json!(sum.max);
                let mut p = Map::new();
                for &(q, v) in &sum.percentiles {
                    p.insert(format!("{q}"), json!(v));
                }
                o["percentiles"] = Value::Object(p);
                o["histogram"] = json!({
                    "lo": sum.histogram.lo, "hi": sum.histogram.hi, "counts": sum.histogram.counts,
                });
            } else {
                o["answered"] = json!(0);
            }
            if spec.indices {
                o["indices"] = spec
                    .spreads
                    .iter()
                    .zip(&s.indices)
                    .map(|(sp, i)| match i {
                        Some(i) => json!({
                            "key": sp.key.name(), "first": i.first, "first_ci": interval(i.first_ci),
                            "total": i.total, "total_ci": interval(i.total_ci), "rows": i.rows,
                        }),
                        None => json!({"key": sp.key.name(), "first": null, "total": null}),
                    })
                    .collect::<Vec<_>>()
                    .into();
            }
            o
        })
        .collect();
    m.insert("figures".into(), figures.into());
    let limits: Vec<Value> = r
        .limits()
        .iter()
        .map(|(l, p)| {
            json!({
                "limit": l.text(), "broken": p.p.is_finite().then_some(p.p),
                "broken_ci": [p.lo, p.hi], "broken_count": p.hits, "of": p.of,
            })
        })
        .collect();
    m.insert("limit_probabilities".into(), limits.into());
    if let Some(e) = envelope {
        m.insert("envelope".into(), envelope_json(e));
    }
    m.insert("reasons".into(), reasons_json(r));
    let mut s = Value::Object(m).to_string();
    s.push('\n');
    s
}

fn reasons_json(r: &ToleranceResult) -> Value {
    r.reasons(MAX_REASONS)
        .into_iter()
        .map(|(row, why)| json!({"row": row, "why": why}))
        .collect::<Vec<_>>()
        .into()
}

fn envelope_json(e: &Envelope) -> Value {
    let by_q = |v: &[Vec<Option<f64>>]| -> Value {
        let mut m = Map::new();
        for (q, col) in stats::PERCENTILES.iter().zip(v) {
            m.insert(format!("{q}"), json!(col));
        }
        Value::Object(m)
    };
    json!({"curves": e.curves, "gamma": e.gamma, "a1": by_q(&e.a1), "a2": by_q(&e.a2)})
}

/// Every solved design as CSV: its row, block and sample, the spread keys' values and each
/// figure's value and flags.
pub fn tolerance_csv(r: &ToleranceResult) -> String {
    let spec = &r.spec;
    let figures = spec.figures();
    let mut out = String::from("row,block,sample");
    for s in &spec.spreads {
        out += &format!(",{}", s.key.name());
    }
    for f in &figures {
        out += &format!(",{0},{0}_flags", f.objective.name());
    }
    out.push('\n');
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for (i, row) in r.rows.iter().enumerate() {
        let Some(row) = row else { continue };
        let (block, j) = spec.block(i);
        let block = match block {
            Block::A => "A".to_string(),
            Block::B => "B".to_string(),
            Block::Ab(q) => format!("AB_{}", spec.spreads[q].key.name()),
        };
        out += &format!("{i},{block},{j}");
        let params = spec.params(i).ok();
        for s in &spec.spreads {
            out += &format!(",{}", opt(params.map(|p| p.get(s.key))));
        }
        for (v, fl) in row.values.iter().zip(&row.flags) {
            let names = crate::study::objective::Flags(*fl).names().join("|");
            out += &format!(",{},{}", opt(*v), csv_field(&names));
        }
        out.push('\n');
    }
    out
}

/// A shard's part: the definition, the shard, the program version, the command that makes it,
/// the nominal values, its rows and reasons, and a digest of all of it.
pub fn part_json(r: &ToleranceResult, command: &[String]) -> String {
    let mut m = definition(&r.spec);
    m.insert("shard".into(), json!({"k": r.shard.k, "n": r.shard.n}));
    m.insert("version".into(), json!(env!("CARGO_PKG_VERSION")));
    m.insert("command".into(), json!(command));
    m.insert("nominal".into(), json!(r.nominal));
    let rows: Vec<Value> = r
        .rows
        .iter()
        .enumerate()
        .filter_map(|(i, row)| row.as_ref().map(|row| json!([i, row.values, row.flags])))
        .collect();
    m.insert("rows".into(), rows.into());
    m.insert(
        "reasons".into(),
        r.reasons(MAX_REASONS)
            .into_iter()
            .map(|(row, why)| json!([row, why]))
            .collect::<Vec<_>>()
            .into(),
    );
    seal(&mut m);
    let mut s = Value::Object(m).to_string();
    s.push('\n');
    s
}

/// A tolerance study's part as read back.
pub type TolerancePart = Part<ToleranceResult>;

/// Whether a file's JSON is a tolerance study's (a part or a summary).
pub fn is_tolerance(text: &str) -> bool {
    serde_json::from_str::<Value>(text).is_ok_and(|v| v["kind"].as_str() == Some("tolerance"))
}

/// Reads a part written by [`part_json`], refusing a damaged one.
pub fn read_part(text: &str) -> Result<TolerancePart, String> {
    let mut v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    if v.get("shard").is_none() {
        return Err("it is a whole study, not a shard of one".into());
    }
    check_digest(&mut v, "a shard's part has no digest")?;
    let spec = spec_of(&v)?;
    let shard = Shard::new(
        uint(&v["shard"]["k"], "shard.k")?,
        uint(&v["shard"]["n"], "shard.n")?,
    )
    .map_err(|e| e.to_string())?;
    let figures = spec.figures().len();
    let mut result = ToleranceResult::empty(spec, shard);
    result.nominal = v["nominal"]
        .as_array()
        .filter(|a| a.len() == figures)
        .ok_or(format!("nominal is not {figures} values"))?
        .iter()
        .map(|x| opt_f64(x, "nominal"))
        .collect::<Result<_, _>>()?;
    let n = result.rows.len();
    for row in v["rows"].as_array().ok_or("rows is missing")? {
        let a = row
            .as_array()
            .filter(|a| a.len() == 3)
            .ok_or("a row is not [index, values, flags]")?;
        let i = uint(&a[0], "row index")?;
        if i >= n || !crate::study::tolerance::holds(shard, i) {
            return Err(format!("row {i} is not one of this shard's"));
        }
        if result.rows[i].is_some() {
            return Err(format!("row {i} appears twice"));
        }
        let values = a[1]
            .as_array()
            .filter(|x| x.len() == figures)
            .ok_or(format!("row {i} has not {figures} values"))?
            .iter()
            .map(|x| opt_f64(x, "value"))
            .collect::<Result<Vec<_>, _>>()?;
        let flags = a[2]
            .as_array()
            .filter(|x| x.len() == figures)
            .ok_or(format!("row {i} has not {figures} flags"))?
            .iter()
            .map(|x| u8::try_from(uint(x, "flags")?).map_err(|_| "bad flags".to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        result.rows[i] = Some(Row {
            values,
            flags,
            why: None,
        });
    }
    for reason in v["reasons"].as_array().ok_or("reasons is missing")? {
        let i = uint(&reason[0], "reason's row")?;
        let why = reason[1].as_str().ok_or("a reason has no text")?;
        match result.rows.get_mut(i) {
            Some(Some(row)) => row.why = Some(why.to_string()),
            _ => {
                return Err(format!(
                    "a reason for row {i}, which the part does not hold"
                ));
            }
        }
    }
    let version = v["version"]
        .as_str()
        .ok_or("version is missing")?
        .to_string();
    let keys: Vec<String> = definition(&result.spec).keys().cloned().collect();
    Part::take(result, version, &mut v, keys)
}

/// Joins the parts of one study (checked to be one: same definition, every shard once, each
/// complete, one nominal answer) into the whole.
pub fn merge(parts: &[(String, TolerancePart)]) -> Result<ToleranceResult, String> {
    let (name0, first) = parts.first().ok_or("nothing to merge")?;
    let n = first.body.shard.n;
    let mut by_k: Vec<Option<&str>> = vec![None; n];
    let mut whole = ToleranceResult::empty(first.body.spec.clone(), Shard::WHOLE);
    whole.nominal = first.body.nominal.clone();
    for (name, p) in parts {
        if let Some(d) = first.difference(p) {
            return Err(format!(
                "{name0} and {name} are shards of different studies: {d}"
            ));
        }
        if p.body.shard.n != n {
            return Err(format!(
                "{name0} and {name} disagree on the number of shards ({n} and {})",
                p.body.shard.n
            ));
        }
        let slot = &mut by_k[p.body.shard.k - 1];
        if let Some(other) = slot {
            return Err(format!(
                "{other} and {name} are both shard {}/{n}",
                p.body.shard.k
            ));
        }
        *slot = Some(name);
        if p.body.nominal != whole.nominal {
            return Err(format!(
                "{name0} and {name} disagree on the nominal design's answer"
            ));
        }
        for (i, row) in p.body.rows.iter().enumerate() {
            if let Some(row) = row {
                whole.rows[i] = Some(row.clone());
            } else if crate::study::tolerance::holds(p.body.shard, i) {
                return Err(format!(
                    "{name} is unfinished: row {i} of its shard is missing"
                ));
            }
        }
    }
    if let Some(k) = by_k.iter().position(Option::is_none) {
        return Err(format!("shard {}/{n} is missing", k + 1));
    }
    Ok(whole)
}
