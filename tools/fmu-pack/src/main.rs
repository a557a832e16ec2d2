//! `cargo run --release -p fmu-pack [-- --no-build] [--out DIR]`: builds the FMU cdylibs
//! in release, then writes `dist/<Model>.fmu`, refreshes `modelDescription/` and packs
//! each `scenarios/<name>.ssd` with its FMUs into `scenarios/<name>.ssp`.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context, Result};

fn main() -> Result<()> {
    let mut build = true;
    let root = fmu_pack::workspace_root();
    let mut out = root.join("dist");
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--no-build" => build = false,
            "--out" => out = PathBuf::from(args.next().context("--out needs a folder")?),
            "-h" | "--help" => {
                println!("usage: fmu-pack [--no-build] [--out DIR]\n\nBuilds the FMU binaries in release and writes DIR/<Model>.fmu (default dist/)\nand modelDescription/<Model>.xml.");
                return Ok(());
            }
            other => bail!("unknown argument {other}; see --help"),
        }
    }
    let fmus = fmu_pack::fmus();
    if build {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&root).args(["build", "--release", "--lib"]);
        for f in &fmus {
            cmd.args(["-p", f.package]);
        }
        let status = cmd.status().context("running cargo build")?;
        if !status.success() {
            bail!("cargo build of the FMU binaries failed");
        }
    }
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"));
    let lib_dir = target.join("release");
    for f in &fmus {
        fmu_pack::write_model_description(f, &root.join("modelDescription"))?;
        let path = fmu_pack::package(f, &lib_dir, &out)?;
        println!("wrote {}", path.display());
    }
    for path in fmu_pack::package_scenarios(&root.join("scenarios"), &out)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}
