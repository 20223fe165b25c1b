//! `clipgraph features`: print a clip's motion features.

use super::CliError;
use clipgraph::Skeleton;
use clipgraph::features::{ClipFeatures, FeatureConfig, FuturePoint, compute};
use clipgraph::sampling::Wrap;
use std::io::Write;
use std::path::PathBuf;

/// Compute a clip's motion features: joint velocities, angular velocities,
/// root speed and turning, predicted future root, foot contacts.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The input BVH file.
    input: PathBuf,
    /// Print one CSV row per frame instead of a summary.
    #[arg(long)]
    csv: bool,
    /// Treat the clip as a loop (derivatives across the seam).
    #[arg(long = "loop")]
    looping: bool,
    /// How far ahead to predict the root, in seconds.
    #[arg(long, default_value_t = 0.5)]
    horizon: f64,
    /// Foot joints, comma-separated (default: found by name).
    #[arg(long, value_delimiter = ',')]
    feet: Option<Vec<String>>,
}

/// Runs `features`.
pub fn run(args: Args) -> Result<(), CliError> {
    if !(args.horizon.is_finite() && args.horizon >= 0.0) {
        return Err(CliError::Usage(format!(
            "--horizon must be zero or more, found {}",
            args.horizon
        )));
    }
    let clip = super::read_clip(&args.input)?;
    let config = FeatureConfig {
        wrap: if args.looping {
            Wrap::Loop
        } else {
            Wrap::Clamp
        },
        horizon: args.horizon,
        feet: args.feet,
        ..FeatureConfig::default()
    };
    let features = compute(&clip, &config).map_err(|e| CliError::Input(e.to_string()))?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let written = if args.csv {
        write_csv(&features, clip.skeleton(), &mut out)
    } else {
        write_summary(&features, clip.skeleton(), &mut out)
    };
    stdout_result(written.and_then(|()| out.flush()))
}

/// Reports a failure to write standard output, except a closed pipe: a
/// reader such as `head` that stops early is not an error.
pub fn stdout_result(result: std::io::Result<()>) -> Result<(), CliError> {
    match result {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::Input(format!("writing output: {e}")))
        }
        _ => Ok(()),
    }
}

/// The CSV header: per-frame root columns, one column per foot, then nine
/// per joint (world velocity, root-frame velocity, angular velocity).
fn header(features: &ClipFeatures, skeleton: &Skeleton) -> String {
    let mut cols: Vec<String> = [
        "frame",
        "time",
        "root_x",
        "root_z",
        "yaw",
        "speed",
        "vel_x",
        "vel_z",
        "turn_rate",
        "pred_x",
        "pred_z",
        "pred_yaw",
        "future_x",
        "future_z",
        "future_yaw",
    ]
    .map(String::from)
    .to_vec();
    cols.extend(
        features
            .feet
            .iter()
            .map(|f| format!("contact_{}", skeleton.names[f.joint])),
    );
    for name in &skeleton.names {
        for kind in ["v", "lv", "w"] {
            cols.extend(["x", "y", "z"].map(|a| format!("{name}_{kind}{a}")));
        }
    }
    cols.join(",")
}

/// A future point as three CSV cells, empty where there is none.
fn future_cells(p: Option<&FuturePoint>) -> String {
    p.map_or_else(
        || ",,".to_string(),
        |p| format!("{},{},{}", p.position.x, p.position.z, p.yaw),
    )
}

/// One row per frame.
fn write_csv(
    features: &ClipFeatures,
    skeleton: &Skeleton,
    out: &mut impl Write,
) -> std::io::Result<()> {
    writeln!(out, "{}", header(features, skeleton))?;
    for f in 0..features.frames {
        let frame = &features.root_frames[f];
        let v = features.root_velocities[f];
        write!(
            out,
            "{f},{},{},{},{},{},{},{},{},{},{}",
            f as f64 * features.frame_time,
            frame.origin.x,
            frame.origin.z,
            frame.yaw,
            features.root_speeds[f],
            v.x,
            v.z,
            features.turning_rates[f],
            future_cells(Some(&features.future_extrapolated[f])),
            future_cells(features.future_actual[f].as_ref()),
        )?;
        for &c in features.frame_contacts(f) {
            write!(out, ",{}", u8::from(c))?;
        }
        for j in 0..features.joints {
            let i = f * features.joints + j;
            for v in [
                features.world_velocities[i],
                features.local_velocities[i],
                features.angular_velocities[i],
            ] {
                write!(out, ",{},{},{}", v.x, v.y, v.z)?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}

/// A few lines a person can read.
fn write_summary(
    features: &ClipFeatures,
    skeleton: &Skeleton,
    out: &mut impl Write,
) -> std::io::Result<()> {
    let n = features.frames as f32;
    let mean_speed = features.root_speeds.iter().sum::<f32>() / n;
    let mean_turn = features.turning_rates.iter().sum::<f32>() / n;
    writeln!(
        out,
        "frames: {} at {:.3} fps",
        features.frames,
        1.0 / features.frame_time
    )?;
    writeln!(
        out,
        "root speed: mean {mean_speed:.3} units/s, mean turning {mean_turn:.3} rad/s"
    )?;
    let t = &features.contact_thresholds;
    writeln!(
        out,
        "contact thresholds: down below {:.3} and {:.3}/s, up above {:.3} or {:.3}/s",
        t.height_on, t.speed_on, t.height_off, t.speed_off
    )?;
    for (k, foot) in features.feet.iter().enumerate() {
        let down = (0..features.frames)
            .filter(|&f| features.frame_contacts(f)[k])
            .count();
        let touchdowns = (1..features.frames)
            .filter(|&f| features.frame_contacts(f)[k] && !features.frame_contacts(f - 1)[k])
            .count();
        writeln!(
            out,
            "foot {} ({:?}): in contact {:.0}% of frames, {touchdowns} touchdowns",
            skeleton.names[foot.joint],
            foot.side,
            100.0 * down as f32 / n
        )?;
    }
    Ok(())
}
