//! `clipgraph similarity`: the pose-similarity matrix between two clips, its
//! best pair and next-best local minima, as text, a heatmap PNG and CSV.

use super::{CliError, SearchArgs, read_clip_metres};
use clipgraph::heatmap::heatmap_png;
use clipgraph::matching::MatchConfig;
use clipgraph::similarity::SimilarityMatrix;
use clipgraph::transition::conform;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Compare every frame of A (in a window) with every frame of B: prints the
/// best `i j cost`, then the five next-best local minima (each at least
/// 0.1 s from a better one), one per line.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Clip A (the one to leave).
    a: PathBuf,
    /// Clip B (the one to enter); remapped to A's joints by name and
    /// resampled to A's frame rate, so its frames count at A's rate.
    b: PathBuf,
    #[command(flatten)]
    search: SearchArgs,
    /// Write a heatmap PNG here.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Write the matrix as CSV here (A's frames down, B's across).
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// How many local minima to print after the best pair.
const NEXT_BEST: usize = 5;

/// Runs `similarity`.
pub fn run(args: Args) -> Result<(), CliError> {
    let metric =
        MatchConfig::named(&args.search.metric).map_err(|e| CliError::Usage(e.to_string()))?;
    let (a, _) = read_clip_metres(&args.a)?;
    let (b, _) = read_clip_metres(&args.b)?;
    let b = conform(&a, &b).map_err(|e| CliError::Input(e.to_string()))?;
    let window_a = args.search.window_a.resolve(a.frame_count())?;
    let window_b = args.search.window_b.resolve(b.frame_count())?;
    let matrix = SimilarityMatrix::between(&a, window_a, &b, window_b, &metric)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let best = matrix.argmin();
    // Minima closer than 0.1 s to a better one are ripples of its valley.
    let separation = ((0.1 * a.fps()).round() as usize).max(2);
    let minima = matrix.distinct_minima(f32::INFINITY, separation);
    let next: Vec<_> = minima
        .iter()
        .filter(|m| (m.i, m.j) != (best.i, best.j))
        .take(NEXT_BEST)
        .copied()
        .collect();
    for m in std::iter::once(&best).chain(&next) {
        println!("{} {} {}", m.i, m.j, m.cost);
    }
    if let Some(path) = &args.output {
        let title = format!(
            "{} × {} ({})",
            file_name(&args.a),
            file_name(&args.b),
            args.search.metric
        );
        let png = heatmap_png(&matrix, best, &next, &title)
            .map_err(|e| CliError::Input(e.to_string()))?;
        write(path, png.as_slice())?;
    }
    if let Some(path) = &args.csv {
        write(path, csv(&matrix).as_bytes())?;
    }
    Ok(())
}

fn file_name(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn write(path: &std::path::Path, bytes: &[u8]) -> Result<(), CliError> {
    std::fs::write(path, bytes).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// The matrix as CSV: a header of B's frame numbers, then one line per A
/// frame starting with its number.
fn csv(matrix: &SimilarityMatrix) -> String {
    let mut out = String::from("a\\b");
    for j in matrix.cols() {
        let _ = write!(out, ",{j}");
    }
    out.push('\n');
    for i in matrix.rows() {
        let _ = write!(out, "{i}");
        for c in matrix.row(i).unwrap_or_default() {
            let _ = write!(out, ",{c}");
        }
        out.push('\n');
    }
    out
}
