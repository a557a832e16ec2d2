//! The platforms every FMU carries and how each binary is cross-built from this Linux
//! machine. The list is data: a new FMU in [`crate::fmus`] gets every platform, in its
//! FMI 2.0 archive (`dist/<Model>.fmu`, folders `linux64`, `win64`, `darwin64`) and in its
//! FMI 3.0 one (`dist/fmi3/<Model>.fmu`, folders `x86_64-linux`, `x86_64-windows`,
//! `x86_64-darwin`, `aarch64-darwin`, `aarch64-linux`). One build serves both: the
//! binaries export the `fmi2*` and the `fmi3*` functions. FMI 3.0 wants one architecture
//! per folder, so the darwin folders take the two thin dylibs that the universal2 build
//! makes before it joins them.
//!
//! A platform whose tools are missing (the Rust standard library of its target, which
//! comes from `rustup target add` and so from outside the package registries; zig;
//! mingw-w64) is skipped, said loudly, and written with its reason to
//! `dist/PLATFORMS.txt`, where the platform tests read it: they report it as skipped
//! instead of passing. linux64 is never skipped: without it nothing here can run an FMU.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use crate::inspect::MACOS_MINIMUM;

/// How the binary of a platform is linked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linker {
    /// `cargo zigbuild`: zig links against a chosen glibc version and the macOS stubs,
    /// which no Debian package offers.
    Zig,
    /// Plain `cargo build` with rustc's default linker for the target (for
    /// x86_64-pc-windows-gnu, Debian's `x86_64-w64-mingw32-gcc`).
    Cargo { linker: &'static str },
}

/// An FMI 3.0 platform folder (`<arch>-<sys>`) and where its binary lands.
#[derive(Clone, Copy, Debug)]
pub struct Fmi3Folder {
    pub folder: &'static str,
    /// The folder under the target directory of this architecture's library.
    pub output_dir: &'static str,
}

/// One build of the FMU binaries, and the folders of `binaries/` it fills.
#[derive(Clone, Debug)]
pub struct Platform {
    /// FMI 2.0 platform folder name; for a platform FMI 2.0 has no name for
    /// (aarch64-linux), its FMI 3.0 name, and `fmi2` is false.
    pub folder: &'static str,
    /// Does the FMI 2.0 archive carry it?
    pub fmi2: bool,
    /// The FMI 3.0 folders this build fills.
    pub fmi3: &'static [Fmi3Folder],
    /// The target given to cargo (zigbuild reads a glibc suffix and `universal2`).
    pub cargo_target: &'static str,
    /// The folder under the target directory where cargo puts the result.
    pub output_dir: &'static str,
    /// Targets whose standard library must be installed.
    pub rust_std: &'static [&'static str],
    pub linker: Linker,
    /// How cargo names the library: `lib` + name + `.so` on Linux, name + `.dll` on Windows.
    pub library_prefix: &'static str,
    pub extension: &'static str,
    /// Environment of the build. MACOSX_DEPLOYMENT_TARGET matters: without it zig writes
    /// the SDK's version as the minimum and older Macs refuse the library.
    pub env: &'static [(&'static str, &'static str)],
}

impl Platform {
    /// The file name inside `binaries/<folder>/`.
    pub fn binary_name(&self, identifier: &str) -> String {
        format!("{identifier}.{}", self.extension)
    }

    /// Where the build of cargo library `lib_name` lands.
    pub fn built_library(&self, target_dir: &Path, lib_name: &str) -> PathBuf {
        self.library_in(target_dir, self.output_dir, lib_name)
    }

    /// Where the library of one FMI 3.0 folder lands (a thin dylib for darwin).
    pub fn built_library3(
        &self,
        folder: &Fmi3Folder,
        target_dir: &Path,
        lib_name: &str,
    ) -> PathBuf {
        self.library_in(target_dir, folder.output_dir, lib_name)
    }

    fn library_in(&self, target_dir: &Path, output_dir: &str, lib_name: &str) -> PathBuf {
        target_dir.join(output_dir).join("release").join(format!(
            "{}{lib_name}.{}",
            self.library_prefix, self.extension
        ))
    }
}

/// Every platform we ship, in the order they are built.
pub fn platforms() -> Vec<Platform> {
    vec![
        Platform {
            folder: "linux64",
            fmi2: true,
            fmi3: &[Fmi3Folder {
                folder: "x86_64-linux",
                output_dir: "x86_64-unknown-linux-gnu",
            }],
            cargo_target: "x86_64-unknown-linux-gnu.2.17",
            output_dir: "x86_64-unknown-linux-gnu",
            rust_std: &["x86_64-unknown-linux-gnu"],
            linker: Linker::Zig,
            library_prefix: "lib",
            extension: "so",
            env: &[],
        },
        Platform {
            folder: "win64",
            fmi2: true,
            fmi3: &[Fmi3Folder {
                folder: "x86_64-windows",
                output_dir: "x86_64-pc-windows-gnu",
            }],
            cargo_target: "x86_64-pc-windows-gnu",
            output_dir: "x86_64-pc-windows-gnu",
            rust_std: &["x86_64-pc-windows-gnu"],
            linker: Linker::Cargo {
                linker: "x86_64-w64-mingw32-gcc",
            },
            library_prefix: "",
            extension: "dll",
            env: &[],
        },
        Platform {
            folder: "darwin64",
            fmi2: true,
            fmi3: &[
                Fmi3Folder {
                    folder: "x86_64-darwin",
                    output_dir: "x86_64-apple-darwin",
                },
                Fmi3Folder {
                    folder: "aarch64-darwin",
                    output_dir: "aarch64-apple-darwin",
                },
            ],
            cargo_target: "universal2-apple-darwin",
            output_dir: "universal2-apple-darwin",
            rust_std: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
            linker: Linker::Zig,
            library_prefix: "lib",
            extension: "dylib",
            env: &[("MACOSX_DEPLOYMENT_TARGET", MACOS_MINIMUM)],
        },
        // The ARM computers robots carry; FMI 2.0 names no such platform, so only the
        // FMI 3.0 archive has it. Built as linux64 is, for glibc 2.17.
        Platform {
            folder: "aarch64-linux",
            fmi2: false,
            fmi3: &[Fmi3Folder {
                folder: "aarch64-linux",
                output_dir: "aarch64-unknown-linux-gnu",
            }],
            cargo_target: "aarch64-unknown-linux-gnu.2.17",
            output_dir: "aarch64-unknown-linux-gnu",
            rust_std: &["aarch64-unknown-linux-gnu"],
            linker: Linker::Zig,
            library_prefix: "lib",
            extension: "so",
            env: &[],
        },
    ]
}

/// The platforms an FMU must carry even when their tools are missing (FMI 2.0 and 3.0
/// names of the same build).
pub fn required(folder: &str) -> bool {
    folder == "linux64" || folder == "x86_64-linux"
}

/// The file the platform tests read to tell a skipped platform from a missing binary.
pub const MANIFEST: &str = "PLATFORMS.txt";

/// What packaging did for each platform, one line each: `<folder> built: <facts>` (the
/// FMI 2.0 archives carry it, and the FMI 3.0 ones its FMI 3.0 folders), `<folder> built
/// for dist/fmi3 only: <facts>` (a platform FMI 2.0 has no folder for), or `<folder>
/// skipped: <reason>`.
pub fn manifest(outcomes: &[(Platform, Result<String, String>)]) -> String {
    let mut text = String::from(
        "# written by fmu-pack: which platforms dist/*.fmu and dist/fmi3/*.fmu carry\n",
    );
    for (p, outcome) in outcomes {
        match outcome {
            Ok(facts) if !p.fmi2 => {
                text.push_str(&format!("{} built for dist/fmi3 only: {facts}\n", p.folder))
            }
            Ok(facts) => text.push_str(&format!("{} built: {facts}\n", p.folder)),
            Err(reason) => text.push_str(&format!("{} skipped: {reason}\n", p.folder)),
        }
    }
    text
}

/// Reads [`MANIFEST`]: the reason each skipped platform was skipped.
pub fn skipped(manifest: &str) -> Vec<(String, String)> {
    manifest
        .lines()
        .filter_map(|l| l.split_once(" skipped: "))
        .map(|(p, r)| (p.to_owned(), r.to_owned()))
        .collect()
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn runs(program: &str, args: &[&str]) -> Result<(), String> {
    match Command::new(program).args(args).output() {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => {
            // The first error line says why (rustup's last line is a bare error code).
            let stderr = String::from_utf8_lossy(&o.stderr);
            let why = stderr
                .lines()
                .find(|l| l.trim_start().starts_with("error"))
                .or_else(|| stderr.lines().rev().find(|l| !l.trim().is_empty()))
                .unwrap_or("no message");
            Err(format!(
                "`{program} {}` failed: {}",
                args.join(" "),
                why.trim()
            ))
        }
        Err(e) => Err(format!("`{program}` not found ({e})")),
    }
}

/// The Python that cargo-zigbuild runs `-m ziglang` with: the project's `.venv` (where
/// tools/test installs the pinned ziglang) unless the caller chose one.
pub fn zig_python(root: &Path) -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CARGO_ZIGBUILD_PYTHON_PATH") {
        return Some(PathBuf::from(p));
    }
    let venv = root.join(".venv/bin/python");
    venv.is_file().then_some(venv)
}

fn std_installed(target: &str) -> bool {
    let Ok(out) = Command::new("rustc")
        .args(["--print", "target-libdir", "--target", target])
        .output()
    else {
        return false;
    };
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    out.status.success()
        && std::fs::read_dir(&dir).is_ok_and(|mut d| {
            d.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libstd-")))
        })
}

/// Checks, and where it can installs, what building `platform` needs; the reason it
/// cannot be built otherwise.
pub fn ready(platform: &Platform, root: &Path) -> Result<(), String> {
    for target in platform.rust_std {
        if !std_installed(target) {
            eprintln!("== fmu-pack: the Rust standard library for {target} is missing; trying `rustup target add {target}`");
            runs("rustup", &["target", "add", target])
                .map_err(|e| format!("no Rust standard library for {target}: {e}"))?;
            if !std_installed(target) {
                return Err(format!(
                    "no Rust standard library for {target} after `rustup target add`"
                ));
            }
        }
    }
    match platform.linker {
        Linker::Zig => {
            runs(&cargo(), &["zigbuild", "--help"]).map_err(|e| {
                format!("cargo-zigbuild is missing (`cargo install cargo-zigbuild --locked`): {e}")
            })?;
            let zig = match zig_python(root) {
                Some(python) => runs(&python.to_string_lossy(), &["-m", "ziglang", "version"]),
                None => Err("no .venv/bin/python".into()),
            };
            zig.or_else(|venv| runs("zig", &["version"]).map_err(|e| format!("zig is missing (pip install ziglang into .venv, as tools/test does): {venv}; {e}")))?;
        }
        Linker::Cargo { linker } => runs(linker, &["--version"]).map_err(|e| {
            format!("linker {linker} is missing (Debian: apt-get install mingw-w64): {e}")
        })?,
    }
    Ok(())
}

/// Builds the cdylibs of `packages` for `platform` in release into `target_dir`.
pub fn build(platform: &Platform, root: &Path, target_dir: &Path, packages: &[&str]) -> Result<()> {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(root).env("CARGO_TARGET_DIR", target_dir);
    match platform.linker {
        Linker::Zig => {
            cmd.arg("zigbuild");
            if let Some(python) = zig_python(root) {
                cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", python);
            }
        }
        Linker::Cargo { .. } => {
            cmd.arg("build");
        }
    }
    cmd.args(["--release", "--lib", "--target", platform.cargo_target]);
    for p in packages {
        cmd.args(["-p", p]);
    }
    cmd.envs(platform.env.iter().copied());
    let status = cmd
        .status()
        .with_context(|| format!("running cargo for {}", platform.folder))?;
    if !status.success() {
        bail!(
            "building the {} binaries ({}) failed",
            platform.folder,
            platform.cargo_target
        );
    }
    Ok(())
}
