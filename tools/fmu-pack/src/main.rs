//! `cargo run --release -p fmu-pack [-- --no-build] [--out DIR]`: builds the FMU cdylibs
//! for this machine (the tests load them from target/release) and for every platform of
//! `fmu_pack::platforms()`, then writes `dist/<Model>.fmu` (FMI 2.0) and
//! `dist/fmi3/<Model>.fmu` (FMI 3.0, the same binaries) with all of them, refreshes
//! `modelDescription/` (and `modelDescription/fmi3/`) and `docs/VARIABLES.md`, writes
//! `dist/PLATFORMS.txt` and packs each `scenarios/<name>.ssd` with its FMUs into
//! `scenarios/<name>.ssp`.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context, Result};
use fmu_pack::platforms;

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
                println!("usage: fmu-pack [--no-build] [--out DIR]\n\nBuilds the FMU binaries in release for this machine and for linux64 (glibc 2.17),\nwin64, darwin64 and aarch64-linux (glibc 2.17), and writes DIR/<Model>.fmu (FMI 2.0,\ndefault dist/), DIR/fmi3/<Model>.fmu (FMI 3.0), DIR/PLATFORMS.txt and\nmodelDescription/<Model>.xml, modelDescription/fmi3/<Model>.xml, docs/VARIABLES.md. A platform whose tools are missing is skipped\nwith a warning; --no-build packs what was built before.");
                return Ok(());
            }
            other => bail!("unknown argument {other}; see --help"),
        }
    }
    let fmus = fmu_pack::fmus();
    let packages: Vec<&str> = fmus.iter().map(|f| f.package).collect();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    if build {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&root).args(["build", "--release", "--lib"]);
        for p in &packages {
            cmd.args(["-p", p]);
        }
        let status = cmd.status().context("running cargo build")?;
        if !status.success() {
            bail!("cargo build of the FMU binaries failed");
        }
    }

    let mut outcomes = Vec::new();
    for platform in platforms() {
        let outcome = if build {
            platforms::ready(&platform, &root)
                .map(|()| platforms::build(&platform, &root, &target, &packages))
        } else if fmus
            .iter()
            .all(|f| platform.built_library(&target, f.lib_name).is_file())
        {
            Ok(Ok(()))
        } else {
            Err("not built (--no-build, and no earlier build in the target folder)".to_owned())
        };
        let outcome = match outcome {
            Ok(built) => {
                built?;
                Ok(())
            }
            Err(reason) if platforms::required(platform.folder) => {
                bail!("{} cannot be built: {reason}", platform.folder)
            }
            Err(reason) => {
                eprintln!("\n!! fmu-pack: SKIPPING {}: {reason}\n!! the FMUs in {} will have no binaries/{}/\n", platform.folder, out.display(), platform.folder);
                Err(reason)
            }
        };
        outcomes.push((platform, outcome.map(|()| String::new())));
    }

    for f in &fmus {
        fmu_pack::write_model_description(f, &root.join("modelDescription"))?;
        let binaries: Vec<_> = outcomes
            .iter()
            .filter(|(p, o)| p.fmi2 && o.is_ok())
            .map(|(p, _)| (p, p.built_library(&target, f.lib_name)))
            .collect();
        let path = fmu_pack::package(f, &binaries, &out)?;
        let size = std::fs::metadata(&path)?.len();
        println!(
            "wrote {} ({:.1} MiB; {})",
            path.display(),
            size as f64 / 1048576.0,
            binaries
                .iter()
                .map(|(p, _)| p.folder)
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    package_fmi3(&fmus, &outcomes, &target, &out)?;
    println!(
        "wrote {}",
        fmu_pack::variables_doc::write(&fmus, &root)?.display()
    );
    // The facts of the last FMU's binaries stand for the platform: all are built alike.
    for (platform, outcome) in &mut outcomes {
        if let Ok(facts) = outcome {
            let last = fmus.last().context("no FMU")?;
            let bytes = std::fs::read(platform.built_library(&target, last.lib_name))?;
            *facts =
                fmu_pack::inspect::check(platform.folder, &bytes).map_err(anyhow::Error::msg)?;
        }
    }
    std::fs::write(
        out.join(platforms::MANIFEST),
        platforms::manifest(&outcomes),
    )?;
    for path in fmu_pack::package_scenarios(&root.join("scenarios"), &out)? {
        println!("wrote {}", path.display());
    }
    // Last, so a skipped platform is the final thing on the terminal.
    for (platform, outcome) in &outcomes {
        match outcome {
            Ok(facts) => println!("{}: {facts}", platform.folder),
            Err(reason) => eprintln!("!! fmu-pack: {} SKIPPED: {reason}", platform.folder),
        }
    }
    Ok(())
}

/// Writes `out/fmi3/<Model>.fmu` for every FMU: the FMI 3.0 folders of each platform that
/// was built, from the same libraries as the FMI 2.0 archives.
fn package_fmi3(
    fmus: &[fmu_pack::FmuSpec],
    outcomes: &[(platforms::Platform, Result<String, String>)],
    target: &std::path::Path,
    out: &std::path::Path,
) -> Result<()> {
    for f in fmus {
        let binaries: Vec<_> = outcomes
            .iter()
            .filter(|(_, o)| o.is_ok())
            .flat_map(|(p, _)| {
                p.fmi3.iter().map(move |folder| {
                    (
                        folder.folder,
                        p.binary_name(f.identifier),
                        p.built_library3(folder, target, f.lib_name),
                    )
                })
            })
            .collect();
        let path = fmu_pack::package3(f, &binaries, &out.join("fmi3"))?;
        let size = std::fs::metadata(&path)?.len();
        let folders: Vec<&str> = binaries.iter().map(|b| b.0).collect();
        println!(
            "wrote {} ({:.1} MiB; {})",
            path.display(),
            size as f64 / 1048576.0,
            folders.join(", ")
        );
    }
    Ok(())
}
