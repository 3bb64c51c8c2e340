//! `render`: the explorer, or its resonance plot, drawn offscreen to a PNG.

use clap::Args;
use std::path::PathBuf;

use super::{CliError, ParamArgs};
use crate::model::sweep;

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The PNG to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1600)]
    pub width: u32,
    #[arg(long, default_value_t = 1000)]
    pub height: u32,
    /// The γ the loop and the schematic show.
    #[arg(long)]
    pub gamma: Option<f64>,
    /// Light theme instead of dark.
    #[arg(long)]
    pub light: bool,
    /// Only the resonance plot (axes, labels, legend), not the whole explorer.
    #[arg(long)]
    pub plot_only: bool,
}

pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    use crate::app::state::{AppState, Family};
    // 8192² RGBA is the most a WebGL2-level device reads back in one buffer (256 MiB)
    if !(1..=8192).contains(&args.width) || !(1..=8192).contains(&args.height) {
        return Err(CliError::Input(format!(
            "image size {}×{} must be between 1 and 8192 each way",
            args.width, args.height
        )));
    }
    let curves = args.params.curves()?;
    let preset = sweep::preset(args.params.preset.as_deref().unwrap_or("paper"))?;
    // a path that cannot be written is refused before the picture is drawn (the probe's
    // temporary file is removed as it is dropped)
    drop(crate::files::AtomicFile::create(&args.out).map_err(|e| CliError::Input(e.to_string()))?);
    // the panel shows the base parameters; the family varies one of them
    let base = ParamArgs {
        preset: None,
        ..args.params.clone()
    }
    .single()?;
    let mut state = AppState {
        params: base,
        dark: !args.light,
        ..AppState::default()
    };
    if let Some(key) = preset.vary {
        // each curve's value of the varied key, after --set
        let k = crate::model::Key::parse(&key)?;
        state.family = Some(Family {
            key,
            values: curves.iter().map(|c| c.params.get(k)).collect(),
        });
    }
    if let Some(g) = args.gamma {
        if !(g.is_finite() && g >= state.gamma_min && g <= state.gamma_max) {
            return Err(CliError::Input(format!(
                "γ = {g} is outside the plotted range {}..{}",
                state.gamma_min, state.gamma_max
            )));
        }
        state.selected_gamma = g;
    }
    let picture = if args.plot_only {
        crate::app::headless::Picture::Plot
    } else {
        crate::app::headless::Picture::Explorer
    };
    crate::app::headless::render_png(&state, args.width, args.height, picture, &args.out)
        .map_err(CliError::Run)
}
