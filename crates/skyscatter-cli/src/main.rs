//! `skyscatter`: render skies, sample radiance, list presets, benchmark.

mod bench;
mod cli;
mod radiance;
mod render;
mod validate;
mod view;

use clap::Parser;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C; long loops check it and stop cleanly (no partial output file is left).
pub static CANCEL: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line: clap's first line names the flag, the value and what is valid.
            let text = e.render().to_string();
            let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("invalid arguments");
            eprintln!("skyscatter: {}", first.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    let _ = ctrlc::set_handler(|| CANCEL.store(true, Ordering::SeqCst));
    let result = match args.command {
        cli::Command::Render(a) => render::run(a),
        cli::Command::Radiance(a) => radiance::run(a),
        cli::Command::Presets(a) => cli::presets(a),
        cli::Command::Bench(a) => bench::run(a),
        cli::Command::Validate(a) => validate::run(a),
        cli::Command::View(a) => view::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("skyscatter: {e}");
            match e {
                skyscatter::Error::Interrupted => ExitCode::from(130),
                _ => ExitCode::from(2),
            }
        }
    }
}
