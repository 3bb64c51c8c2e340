//! `objectives`: the named design figures, with unit, direction and meaning.

use clap::Args;
use serde_json::json;

use super::{CliError, emit};
use crate::study::objective::{Flags, OBJECTIVES};

#[derive(Args, Debug)]
pub struct ObjectivesArgs {
    /// One JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ObjectivesArgs) -> Result<(), CliError> {
    if args.json {
        let list: Vec<_> = OBJECTIVES
            .iter()
            .map(|o| {
                json!({"name": o.name, "unit": o.unit, "direction": o.direction.name(),
                       "meaning": o.meaning})
            })
            .collect();
        let flags: Vec<_> = Flags::ALL
            .iter()
            .map(|(f, name, meaning)| json!({"name": name, "bit": f.0, "meaning": meaning}))
            .collect();
        return emit(
            None,
            &format!("{}\n", json!({"objectives": list, "flags": flags})),
        );
    }
    let mut text = String::new();
    for o in &OBJECTIVES {
        text.push_str(&format!(
            "{:<18} {:<6} {:<9} {}\n",
            o.name,
            o.unit,
            o.direction.name(),
            o.meaning
        ));
    }
    text.push_str("\nA map marks its cells with flags (bits of the JSON's \"flags\"):\n");
    for (f, name, meaning) in Flags::ALL {
        text.push_str(&format!("{:<18} {:<6} {meaning}\n", name, f.0));
    }
    emit(None, &text)
}
