//! `tunnel-cosim`: runs the paper's closed loop (FnnPidController + TrackedRobot + Terrain
//! FMU binaries, coupled through the C ABI) on the `keypoints` route and prints its
//! tracking figures; the SSP master and its CLI come with the master issue.

use anyhow::{Context, Result};
use tunnel_cosim::paper_system::{self, Binaries, Scenario};

fn main() -> Result<()> {
    let root = tunnel_cosim::workspace_root();
    let binaries = Binaries::from_target(&root.join("target/release"), &root).context("build the FMUs first: cargo run --release -p fmu-pack")?;
    let keypoints = robot_models::guidance::Route::parse_csv(&std::fs::read_to_string(binaries.controller_resources.join("keypoints.csv"))?)
        .map_err(anyhow::Error::msg)?;
    for fnn_enabled in [true, false] {
        let scenario = Scenario { route: "keypoints".into(), stop_time: 600.0, fnn_enabled, interference: 3, scene: 2, seed: 7, ..Scenario::default() };
        let samples = paper_system::run(&binaries, &scenario)?;
        let last = samples.last().context("no samples")?;
        println!(
            "\nkeypoints route, complex scene, continuous interference, {}: {} after {:.1} s",
            if fnn_enabled { "FNN-PID" } else { "fixed PID" },
            if last.finished { "finished" } else { "NOT finished" },
            last.t
        );
        println!("{:>3} {:>16} {:>22} {:>10}", "#", "key position [m]", "closest approach [m]", "miss [cm]");
        for (k, &(kx, ky)) in keypoints.points.iter().enumerate() {
            let best = samples
                .iter()
                .min_by(|a, b| ((a.x - kx).hypot(a.y - ky)).total_cmp(&(b.x - kx).hypot(b.y - ky)))
                .context("no samples")?;
            println!("{:>3} {:>16} {:>22} {:>10.3}", k + 1, format!("({kx:.1}, {ky:.1})"), format!("({:.4}, {:.4})", best.x, best.y), 100.0 * (best.x - kx).hypot(best.y - ky));
        }
        let driving: Vec<_> = samples.iter().filter(|s| s.v.abs() > 0.1).collect();
        let rms_ct = (driving.iter().map(|s| s.cross_track_error.powi(2)).sum::<f64>() / driving.len().max(1) as f64).sqrt();
        let max_ct = driving.iter().map(|s| s.cross_track_error.abs()).fold(0.0, f64::max);
        let max_he = driving.iter().map(|s| s.heading_error.abs()).fold(0.0, f64::max).to_degrees();
        println!("while driving: cross-track RMS {:.2} cm, max {:.2} cm; peak heading error {:.2} deg", 100.0 * rms_ct, 100.0 * max_ct, max_he);
    }
    Ok(())
}
