//! `--resume` for the sharded commands (`map`, `tolerance`): the part a stopped shard left at
//! its `--out`, taken up where it is this shard's of this study, refused in words where not.

use std::path::Path;

use super::CliError;
use crate::io::part::Part;
use crate::io::study_report::PART_LIMIT;
use crate::study::map::Shard;

/// The part at `out` read by `read`, where it is `shard` of the study whose empty part `ours`
/// gives (compared as merge compares parts: the definitions as written); `None` where there is
/// no file yet. `kind` names the study in a refusal ("map", "study").
pub(super) fn resume<T>(
    out: &Path,
    read: impl Fn(&str) -> Result<Part<T>, String>,
    ours: impl FnOnce() -> Result<Part<T>, CliError>,
    shard_of: impl Fn(&T) -> Shard,
    shard: Shard,
    kind: &str,
) -> Result<Option<T>, CliError> {
    if !out.exists() {
        return Ok(None);
    }
    let name = out.display();
    let text = crate::io::files::read_limited(out, PART_LIMIT).map_err(CliError::Input)?;
    let part = read(&text).map_err(|e| CliError::Input(format!("--resume: {name}: {e}")))?;
    if part.version != env!("CARGO_PKG_VERSION") {
        return Err(CliError::Input(format!(
            "--resume: {name} was written by damper-explorer {}, this is {}: compute the shard \
             again without --resume",
            part.version,
            env!("CARGO_PKG_VERSION")
        )));
    }
    let what = match ours()?.difference(&part) {
        Some(d) => format!("another {kind}'s part ({d})"),
        None if shard_of(&part.body) != shard => {
            let theirs = shard_of(&part.body);
            format!("shard {}/{}", theirs.k, theirs.n)
        }
        None => return Ok(Some(part.body)),
    };
    Err(CliError::Input(format!(
        "--resume: {name} holds {what}, not this shard {}/{}: give its own --out",
        shard.k, shard.n
    )))
}
