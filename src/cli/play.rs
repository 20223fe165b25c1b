//! `clipgraph play`: steer the character in a window.

use super::CliError;
use clap::Args as ClapArgs;
use clipgraph::viewer::window::{self, PlayOptions};
use std::path::PathBuf;

/// Open a window and steer the character with the keyboard or a gamepad.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The states file, or a baked one; saving (or baking) it again
    /// reloads it.
    #[arg(default_value = "states/locomotion.ron")]
    pub states: PathBuf,
    /// Save the live input as a trace when the window closes.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Drive the characters from a recorded trace instead of the devices.
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// Exit after this many simulation ticks.
    #[arg(long)]
    pub exit_after_ticks: Option<u64>,
    /// Save a picture of the window when exiting after `--exit-after-ticks`.
    #[arg(long, requires = "exit_after_ticks")]
    pub screenshot: Option<PathBuf>,
    /// Number of characters driven by the same input.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub characters: u64,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = super::render::parse_size)]
    pub size: (u32, u32),
    /// MSAA samples per pixel, 1 or 4 (default: 1 on a CPU rasteriser, else 4).
    #[arg(long, value_parser = super::render::parse_msaa)]
    pub msaa: Option<u32>,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            states: PathBuf::from("states/locomotion.ron"),
            record: None,
            replay: None,
            exit_after_ticks: None,
            screenshot: None,
            characters: 1,
            size: (1280, 720),
            msaa: None,
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    window::run(PlayOptions {
        states: args.states,
        record: args.record,
        replay: args.replay,
        exit_after_ticks: args.exit_after_ticks,
        screenshot: args.screenshot,
        characters: args.characters as usize,
        size: args.size,
        msaa: args.msaa,
    })
    .map_err(|e| CliError::Input(e.to_string()))
}
