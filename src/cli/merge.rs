//! `merge`: joins the partial files of `map --shard K/N` into the whole map.

use clap::Args;
use std::path::PathBuf;

use super::CliError;
use super::map::{MapFormat, prepare_output, write};
use super::map_png::PictureArgs;
use crate::model::shards;
use crate::study_report;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The partial files, one per shard, in any order.
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// json, csv or png.
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub picture: PictureArgs,
}

/// The largest part file read: a shard of the largest map (512 × 512 cells of about 80 bytes
/// each) fits several times over.
const PART_LIMIT: u64 = 64 << 20;

pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let format = MapFormat::parse(&args.format)?;
    let mut parts = Vec::with_capacity(args.parts.len());
    for path in &args.parts {
        let name = path.display().to_string();
        let text = crate::files::read_limited(path, PART_LIMIT).map_err(CliError::Input)?;
        let part = study_report::read_map(&text)
            .map_err(|e| CliError::Input(format!("{name} is not a map file: {e}")))?;
        if part.shard.is_whole() {
            return Err(CliError::Input(format!(
                "{name} is a whole map, not a shard of one"
            )));
        }
        parts.push((name, part));
    }
    let merged = shards::merge(&parts).map_err(|e| CliError::Input(e.to_string()))?;
    let mut painter = prepare_output(format, args.out.as_ref(), &args.picture)?;
    write(&merged, format, args.out.as_ref(), painter.as_mut())
}
