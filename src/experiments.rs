//! `tunnel-cosim experiments`: the paper's experiments E1-E5, our E6 and E7
//! ([`tunnel_cosim::experiments`]) on the shipped scenarios, with what they wrote.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use crate::keypoints;

#[derive(Args)]
pub struct ExperimentsArgs {
    /// Where the CSVs, plots and REPORT.md go.
    #[arg(long, default_value = "results")]
    results: PathBuf,
    /// Folder with straight.ssp, curve.ssp and keypoints.ssp (tools/fmu-pack writes them); default the shipped scenarios/, found from any folder.
    #[arg(long)]
    scenarios: Option<PathBuf>,
    /// Worker threads for the independent runs; 0 uses every core.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Communication step [s].
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Terrain and sensor seed of every run (E2, E3, E6 and E7 derive theirs from it).
    #[arg(long, default_value_t = 1)]
    seed: i32,
    /// Sampled plants of E6, the robustness Monte Carlo.
    #[arg(long, default_value_t = tunnel_cosim::experiments::e6::E6_PLANTS)]
    plants: usize,
    /// Seeds per route and change of E7, the plant changed during the run.
    #[arg(long, default_value_t = tunnel_cosim::experiments::e7::E7_SEEDS)]
    e7_seeds: usize,
    /// Run the whole study a second time with COMPONENT.VARIABLE=VALUE set in every run (repeatable: one variant with each), into <results>/variant_<...>/; REPORT.md then compares the two (tools/run: sensors.latency=0, the sensors' direct feedthrough).
    #[arg(long = "variant", value_name = "COMPONENT.VARIABLE=VALUE")]
    variant: Vec<String>,
}

/// The study `args` describe; the files written are listed on stderr.
pub fn run(args: ExperimentsArgs) -> Result<()> {
    let scenarios = match args.scenarios {
        Some(s) => s,
        None => keypoints::shipped_scenarios()?,
    };
    for name in ["straight", "curve", "keypoints"] {
        let p = scenarios.join(format!("{name}.ssp"));
        if !p.is_file() {
            bail!("{} is missing: build the FMUs and scenarios first with `cargo run --release -p fmu-pack` (tools/run does)", p.display());
        }
    }
    let started = std::time::Instant::now();
    let config = tunnel_cosim::experiments::Config {
        scenarios,
        results: args.results,
        threads: args.threads,
        step: args.step,
        seed: args.seed,
        e6_plants: args.plants,
        e7_seeds: args.e7_seeds,
        overrides: Vec::new(),
    };
    let r = if args.variant.is_empty() {
        tunnel_cosim::experiments::run(&config)?
    } else {
        let (shipped, variant) =
            tunnel_cosim::experiments::run_with_variant(&config, &args.variant)?;
        eprintln!("the variant wrote:");
        for f in &variant.files {
            eprintln!("  {}", f.display());
        }
        shipped
    };
    eprintln!(
        "experiments E1-E7 done in {:.1} s; wrote:",
        started.elapsed().as_secs_f64()
    );
    for f in &r.files {
        eprintln!("  {}", f.display());
    }
    Ok(())
}
