//! The pose-similarity matrix between two of the project's own clips (walk
//! and run), its best transition pair, and a heatmap PNG of it.
//!
//! ```text
//! cargo run --example similarity_heatmap -- [OUT.png]
//! ```

use clipgraph::heatmap::heatmap_png;
use clipgraph_runtime::bvh;
use clipgraph_runtime::matching::MatchConfig;
use clipgraph_runtime::similarity::SimilarityMatrix;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let walk = bvh::read_file(assets.join("walk.bvh"))?;
    let run = bvh::read_file(assets.join("run.bvh"))?;
    // Every frame of walk against every frame of run, compared as point
    // clouds over a window of 5 frames (Kovar et al.).
    let matrix = SimilarityMatrix::between(
        &walk,
        0..walk.frame_count(),
        &run,
        0..run.frame_count(),
        &MatchConfig::point_cloud(5),
    )?;
    let best = matrix.argmin();
    println!(
        "{} × {} costs; best walk frame {} → run frame {} (cost {:.4})",
        walk.frame_count(),
        run.frame_count(),
        best.i,
        best.j,
        best.cost
    );
    let minima: Vec<_> = matrix
        .distinct_minima(f32::INFINITY, 10)
        .into_iter()
        .take(5)
        .collect();
    let png = heatmap_png(&matrix, best, &minima, "walk.bvh × run.bvh")?;
    let out = std::env::args().nth(1).map_or_else(
        || std::env::temp_dir().join("similarity.png"),
        PathBuf::from,
    );
    std::fs::write(&out, png)?;
    println!("heatmap written to {}", out.display());
    Ok(())
}
