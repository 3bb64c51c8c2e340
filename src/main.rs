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
            // one line: clap's first, which names the problem
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: bad command line");
            eprintln!("{first} (see --help)");
            return ExitCode::from(2);
        }
    };
    let Some(command) = cli.command else {
        // no command: the explorer window; a bad link is refused before it opens
        if let Some(link) = &cli.open
            && let Err(e) = damper_explorer::app::link::decode(link, &Default::default())
        {
            eprintln!("error: --open: {e}");
            return ExitCode::from(2);
        }
        let options = damper_explorer::app::WindowOptions {
            present: cli.present,
            open: cli.open.clone(),
        };
        return match damper_explorer::app::run_window_with(options) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("damper-explorer: {e}");
                ExitCode::from(1)
            }
        };
    };
    if cli.present || cli.open.is_some() {
        eprintln!("error: --present and --open are for the window, not for a command (see --help)");
        return ExitCode::from(2);
    }
    match cli::run(&command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
