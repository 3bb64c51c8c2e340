use clap::Parser;
use damper_explorer::cli::{self, Cli};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            eprintln!("{} (see --help)", one_line(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    let Some(command) = cli.command else {
        // no command: the explorer window; a bad link is refused before it opens
        if let Some(link) = &cli.open {
            let checked = damper_explorer::app::link::decode(link, &Default::default())
                .map_err(|e| e.to_string())
                .and_then(|s| s.check_solvable().map_err(|e| e.to_string()));
            if let Err(e) = checked {
                eprintln!("error: --open: {e}");
                return ExitCode::from(2);
            }
        }
        let options = damper_explorer::app::WindowOptions {
            present: cli.present,
            open: cli.open.clone(),
            frame_stats: cli.frame_stats,
        };
        return match damper_explorer::app::run_window_with(options) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("damper-explorer: {e}");
                ExitCode::from(1)
            }
        };
    };
    if cli.present || cli.open.is_some() || cli.frame_stats {
        eprintln!(
            "error: --present, --open and --frame-stats are for the window, not for a command \
             (see --help)"
        );
        return ExitCode::from(2);
    }
    // Offscreen there is no display to rank GPUs by: Mesa's Vulkan device-selection layer
    // would look for one and print libwayland's XDG_RUNTIME_DIR error on every headless run.
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: no other thread has started yet (the signal handler's comes next).
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
    damper_explorer::io::files::remove_temporaries_on_signal();
    match cli::run(&command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(cli::CliError::BrokenPipe) => ExitCode::from(141),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// clap's message up to its usage line, on one line: the first line alone can leave out what
/// it is about ("the following required arguments were not provided:" names them below).
fn one_line(text: &str) -> String {
    let body: Vec<&str> = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:"))
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("tip:") && !l.starts_with("For more information")
        })
        .collect();
    if body.is_empty() {
        "error: bad command line".into()
    } else {
        body.join(" ")
    }
}
