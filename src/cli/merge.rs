//! `merge`: joins the partial files of `map --shard K/N` into the whole map; `merge --check`
//! says what a set of parts holds and how to make what is missing.

use clap::Args;
use std::path::PathBuf;

use super::CliError;
use super::map::{MapFormat, prepare_output, write};
use super::map_png::PictureArgs;
use crate::io::part::Part;
use crate::io::study_report::{self, MapPart};
use crate::io::tolerance_report::{self, TolerancePart};
use crate::study::map::Shard;
use crate::study::shards;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The partial files, one per shard, in any order.
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// json, csv or png.
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Write here (atomically) instead of to standard output.
    #[arg(long, conflicts_with = "check")]
    pub out: Option<PathBuf>,
    /// Write nothing: say which shards are there, which are unfinished or missing, and how to
    /// compute those (exit 0 when the set is complete, 2 otherwise).
    #[arg(long)]
    pub check: bool,
    /// Merge parts written by different versions of damper-explorer.
    #[arg(long)]
    pub allow_versions: bool,
    #[command(flatten)]
    pub picture: PictureArgs,
}

pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    if let Some(first) = args.parts.first()
        && let Ok(text) = crate::io::files::read_limited(first, study_report::PART_LIMIT)
        && tolerance_report::is_tolerance(&text)
    {
        return tolerance(args);
    }
    let format = MapFormat::parse(&args.format)?;
    let parts = read_parts(&args.parts, args.allow_versions)?;
    if args.check {
        return check(&parts);
    }
    let maps: Vec<(String, _)> = parts.into_iter().map(|(n, p)| (n, p.body)).collect();
    let merged = shards::merge(&maps).map_err(|e| CliError::Input(e.to_string()))?;
    let mut painter = prepare_output(format, args.out.as_ref(), &args.picture)?;
    write(&merged, format, args.out.as_ref(), painter.as_mut())
}

/// Reads every map part, refusing one that is not a part, parts of different maps (naming the
/// field that differs) and, unless allowed, of different program versions.
fn read_parts(paths: &[PathBuf], allow_versions: bool) -> Result<Vec<(String, MapPart)>, CliError> {
    read_all(
        paths,
        allow_versions,
        "a shard's part",
        study_report::read_part,
        Some("maps"),
    )
}

/// Reads every part with `read` (`what` a part is, for the refusal), refusing, where `differ`
/// names what they are, parts of different ones (naming the field that differs) and, unless
/// allowed, parts of different program versions.
fn read_all<T>(
    paths: &[PathBuf],
    allow_versions: bool,
    what: &str,
    read: impl Fn(&str) -> Result<Part<T>, String>,
    differ: Option<&str>,
) -> Result<Vec<(String, Part<T>)>, CliError> {
    let mut parts: Vec<(String, Part<T>)> = Vec::with_capacity(paths.len());
    for path in paths {
        let name = path.display().to_string();
        let text = crate::io::files::read_limited(path, study_report::PART_LIMIT)
            .map_err(CliError::Input)?;
        let part =
            read(&text).map_err(|e| CliError::Input(format!("{name} is not {what}: {e}")))?;
        if let Some((first, p0)) = parts.first() {
            if let Some(kind) = differ
                && let Some(d) = p0.difference(&part)
            {
                return Err(CliError::Input(format!(
                    "{first} and {name} are shards of different {kind}: {d}"
                )));
            }
            if p0.version != part.version && !allow_versions {
                return Err(CliError::Input(format!(
                    "{first} and {name} were written by damper-explorer {} and {}: compute \
                     them with one version, or merge anyway with --allow-versions",
                    p0.version, part.version
                )));
            }
        }
        parts.push((name, part));
    }
    Ok(parts)
}

/// `merge --check`: what the parts hold, on standard output; exit 2 where shards are missing
/// or unfinished.
fn check(parts: &[(String, MapPart)]) -> Result<(), CliError> {
    let Some((_, p0)) = parts.first() else {
        return Err(CliError::Input("nothing to check".into()));
    };
    let spec = p0.body.spec;
    let n = p0.body.shard.n;
    let by_k = shard_slots(parts.iter().map(|(name, p)| (name.as_str(), p.body.shard)))?;
    let unfinished: Vec<&MapPart> = parts
        .iter()
        .map(|(_, p)| p)
        .filter(|p| !p.body.is_complete())
        .collect();
    let missing: Vec<usize> = (1..=n).filter(|k| by_k[k - 1].is_none()).collect();
    let complete: Vec<usize> = (1..=n)
        .filter(|&k| by_k[k - 1].is_some() && !unfinished.iter().any(|p| p.body.shard.k == k))
        .collect();
    let mut out = format!(
        "map: {} over {} ({} cells) × {} ({} cells), {} shards, definition {}, version {}\n",
        spec.study.objective.name(),
        spec.x.key.name(),
        spec.x.n,
        spec.y.key.name(),
        spec.y.n,
        n,
        p0.definition_digest(),
        p0.version
    );
    out += &format!("complete: {} of {n}: {}\n", complete.len(), list(&complete));
    for p in &unfinished {
        let mine = p.body.shard.tiles(&spec);
        let total: usize = mine.iter().map(|&t| spec.tile_cells(t).len()).sum();
        out += &format!(
            "unfinished: shard {} ({} of {total} cells; rerun it with --resume)\n",
            p.body.shard.k,
            p.body.computed()
        );
    }
    if !missing.is_empty() {
        out += &format!("missing: {}\n", list(&missing));
    }
    let todo: Vec<usize> = {
        let mut t: Vec<usize> = missing
            .iter()
            .copied()
            .chain(unfinished.iter().map(|p| p.body.shard.k))
            .collect();
        t.sort_unstable();
        t
    };
    if todo.is_empty() {
        out += "the set is complete: merge it\n";
        print!("{out}");
        return Ok(());
    }
    let array: Vec<String> = todo.iter().map(usize::to_string).collect();
    out += &format!(
        "to compute them:\n  Slurm:        sbatch --array={} map.sh\n",
        array.join(",")
    );
    if !p0.command.is_empty() {
        let names = parts
            .iter()
            .map(|(name, p)| (name.as_str(), p.body.shard.k));
        out += &format!(
            "  GNU parallel: parallel -q -j 100% env RAYON_NUM_THREADS=1 damper-explorer {} \
             --shard {{}}/{n} --resume --out {} ::: {}\n",
            super::shell_words(&p0.command),
            template(names),
            array.join(" ")
        );
    }
    print!("{out}");
    Err(CliError::Input(format!(
        "{} of {n} shards are missing or unfinished",
        todo.len()
    )))
}

/// Which part is each shard's (`None`: missing), refusing parts that disagree on the number
/// of shards or are the same shard twice.
fn shard_slots<'a>(
    mut parts: impl Iterator<Item = (&'a str, Shard)>,
) -> Result<Vec<Option<&'a str>>, CliError> {
    let Some((first, s0)) = parts.next() else {
        return Ok(Vec::new());
    };
    let n = s0.n;
    let mut by_k: Vec<Option<&str>> = vec![None; n];
    by_k[s0.k - 1] = Some(first);
    for (name, shard) in parts {
        if shard.n != n {
            return Err(CliError::Input(format!(
                "{first} and {name} disagree on the number of shards ({n} and {})",
                shard.n
            )));
        }
        let slot = &mut by_k[shard.k - 1];
        if let Some(other) = slot {
            return Err(CliError::Input(format!(
                "{other} and {name} are both shard {}/{n}",
                shard.k
            )));
        }
        *slot = Some(name);
    }
    Ok(by_k)
}

/// `1-4, 6, 9-12`.
fn list(ks: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ks.len() {
        let mut j = i;
        while j + 1 < ks.len() && ks[j + 1] == ks[j] + 1 {
            j += 1;
        }
        out.push(match j - i {
            0 => ks[i].to_string(),
            _ => format!("{}-{}", ks[i], ks[j]),
        });
        i = j + 1;
    }
    match out.is_empty() {
        true => "none".into(),
        false => out.join(", "),
    }
}

/// The parts' file name with `{}` for the shard number, where every name is one pattern with
/// its own number in it (`part-3.json` → `part-{}.json`); else `part-{}.json`.
fn template<'a>(names: impl Iterator<Item = (&'a str, usize)>) -> String {
    let mut found: Option<String> = None;
    for (name, k) in names {
        let k = k.to_string();
        let Some(at) = name.rfind(&k) else {
            return "part-{}.json".into();
        };
        let t = format!("{}{{}}{}", &name[..at], &name[at + k.len()..]);
        match &found {
            Some(f) if *f != t => return "part-{}.json".into(),
            _ => found = Some(t),
        }
    }
    found.unwrap_or_else(|| "part-{}.json".into())
}

/// `merge` of a tolerance study's parts: the whole study's summary (json) or designs (csv).
fn tolerance(args: &MergeArgs) -> Result<(), CliError> {
    let csv = match args.format.as_str() {
        "json" => false,
        "csv" => true,
        f => {
            return Err(CliError::Input(format!(
                "unknown format '{f}' for a tolerance study (allowed: json, csv)"
            )));
        }
    };
    // the studies' definitions are compared by the merge itself, after every part is read
    let parts = read_all(
        &args.parts,
        args.allow_versions,
        "a tolerance shard's part",
        tolerance_report::read_part,
        None,
    )?;
    if args.check {
        return tolerance_check(&parts);
    }
    let whole = tolerance_report::merge(&parts).map_err(CliError::Input)?;
    let text = match csv {
        true => tolerance_report::tolerance_csv(&whole),
        false => tolerance_report::tolerance_json(&whole, None),
    };
    super::emit(args.out.as_ref(), &text)
}

/// `merge --check` of a tolerance study's parts.
fn tolerance_check(parts: &[(String, TolerancePart)]) -> Result<(), CliError> {
    let Some((first, p0)) = parts.first() else {
        return Err(CliError::Input("nothing to check".into()));
    };
    let n = p0.body.shard.n;
    for (name, p) in parts {
        if let Some(d) = p0.difference(p) {
            return Err(CliError::Input(format!(
                "{first} and {name} are shards of different studies: {d}"
            )));
        }
    }
    let by_k = shard_slots(parts.iter().map(|(name, p)| (name.as_str(), p.body.shard)))?;
    let missing: Vec<usize> = (1..=n).filter(|k| by_k[k - 1].is_none()).collect();
    let present: Vec<usize> = (1..=n).filter(|k| by_k[k - 1].is_some()).collect();
    let spec = &p0.body.spec;
    let mut out = format!(
        "tolerance: {} of {} ({} designs), {n} shards, definition {}, version {}\n",
        spec.objectives
            .iter()
            .map(|s| s.objective.name())
            .collect::<Vec<_>>()
            .join(","),
        spec.spreads
            .iter()
            .map(|s| s.text())
            .collect::<Vec<_>>()
            .join(" "),
        spec.rows(),
        p0.definition_digest(),
        p0.version
    );
    out += &format!("complete: {} of {n}: {}\n", present.len(), list(&present));
    if missing.is_empty() {
        out += "the set is complete: merge it\n";
        print!("{out}");
        return Ok(());
    }
    out += &format!("missing: {}\n", list(&missing));
    if !p0.command.is_empty() {
        let names = parts
            .iter()
            .map(|(name, p)| (name.as_str(), p.body.shard.k));
        let ks: Vec<String> = missing.iter().map(usize::to_string).collect();
        out += &format!(
            "to compute them:\n  GNU parallel: parallel -q -j 100% damper-explorer {} --shard \
             {{}}/{n} --resume --out {} ::: {}\n",
            super::shell_words(&p0.command),
            template(names),
            ks.join(" ")
        );
    }
    print!("{out}");
    Err(CliError::Input(format!(
        "{} of {n} shards are missing",
        missing.len()
    )))
}
