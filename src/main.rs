//! The `clipgraph` command-line tool. Each subcommand lives in its own module
//! under `cli/`; this file only parses arguments and reports errors once.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    default_mocap_dir();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(err.exit_code())
        }
    }
}

/// Gives `CLIPGRAPH_MOCAP_DIR` its default when unset: `../shared/mocap`
/// beside the repository the CLI was built from. The default lives here, in
/// the tool, so that the runtime a game embeds bakes in no path of the
/// machine that built it.
fn default_mocap_dir() {
    let var = clipgraph::machine::paths::MOCAP_DIR_VAR;
    if std::env::var_os(var).is_none() {
        // SAFETY: this runs first in `main`, before any thread exists, so no
        // other thread can be reading the environment.
        unsafe { std::env::set_var(var, clipgraph::testdata::mocap_dir()) };
    }
}
