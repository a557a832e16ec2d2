//! Every shipped FMU in dist/ carries a checked binary for every platform of
//! `fmu_pack::platforms()`: the darwin64 slices and their minimum macOS (nothing here can
//! load Mach-O), the linux64 glibc floor, the win64 imports. fmu-pack ran the same checks
//! before packing; this reads what actually shipped. The checks themselves are shown to
//! fail on binaries that are wrong (the host build needs a newer glibc, a thin dylib, a
//! patched minimum macOS, a library without the FMI functions).
//!
//! A platform that dist/PLATFORMS.txt says was skipped is reported as `skipped: <reason>`
//! on the terminal (past cargo's output capture) rather than passed in silence.

use std::io::{Read, Write};
use std::path::PathBuf;

use fmu_pack::{inspect, platforms};

fn dist() -> PathBuf {
    fmu_pack::workspace_root().join("dist")
}

/// Says it on the terminal even when the test passes: cargo test captures print!.
fn say(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

fn skipped() -> Vec<(String, String)> {
    let path = dist().join(platforms::MANIFEST);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `cargo run --release -p fmu-pack` first (tools/test does)",
            path.display()
        )
    });
    platforms::skipped(&text)
}

fn entry(fmu: &std::path::Path, name: &str) -> Option<Vec<u8>> {
    let mut zip = zip::ZipArchive::new(
        std::fs::File::open(fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display())),
    )
    .expect("an FMU is a zip archive");
    let mut file = zip.by_name(name).ok()?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).expect("entry reads");
    Some(bytes)
}

/// The binaries of one platform in every shipped FMU, or None when it was skipped.
fn shipped(folder: &str) -> Option<Vec<(String, Vec<u8>)>> {
    if let Some((_, reason)) = skipped().into_iter().find(|(p, _)| p == folder) {
        say(&format!(
            "skipped: {folder} binaries were not built: {reason}"
        ));
        return None;
    }
    let platform = platforms()
        .into_iter()
        .find(|p| p.folder == folder)
        .expect("a known platform");
    let mut found = Vec::new();
    for spec in fmu_pack::fmus() {
        let fmu = dist().join(format!("{}.fmu", spec.identifier));
        let name = format!(
            "binaries/{folder}/{}",
            platform.binary_name(spec.identifier)
        );
        let bytes = entry(&fmu, &name).unwrap_or_else(|| {
            panic!(
                "{} has no {name}, and {} does not say {folder} was skipped",
                fmu.display(),
                platforms::MANIFEST
            )
        });
        found.push((spec.identifier.to_owned(), bytes));
    }
    Some(found)
}

#[test]
fn darwin64_is_universal_with_both_slices_exporting_fmi2_for_macos_11() {
    let Some(binaries) = shipped("darwin64") else {
        return;
    };
    for (id, bytes) in binaries {
        let slices = inspect::check_darwin64(&bytes).unwrap_or_else(|e| panic!("{id}.dylib: {e}"));
        assert_eq!(slices.len(), 2, "{id}.dylib: {slices:?}");
    }
}

#[test]
fn linux64_needs_glibc_2_17_at_most() {
    let Some(binaries) = shipped("linux64") else {
        return;
    };
    for (id, bytes) in binaries {
        let highest = inspect::check_linux64(&bytes).unwrap_or_else(|e| panic!("{id}.so: {e}"));
        assert!(
            highest >= (2, 2) && highest <= inspect::MAX_GLIBC,
            "{id}.so: GLIBC_{}.{}",
            highest.0,
            highest.1
        );
    }
}

#[test]
fn win64_is_pe32_plus_importing_only_windows_dlls() {
    let Some(binaries) = shipped("win64") else {
        return;
    };
    for (id, bytes) in binaries {
        let dlls = inspect::check_win64(&bytes).unwrap_or_else(|e| panic!("{id}.dll: {e}"));
        assert!(
            dlls.iter().any(|d| d.eq_ignore_ascii_case("kernel32.dll")),
            "{id}.dll imports {dlls:?}"
        );
    }
}

#[test]
fn every_platform_is_shipped_or_reported_skipped() {
    let skipped = skipped();
    for platform in platforms().into_iter().filter(|p| p.fmi2) {
        assert!(
            !(platforms::required(platform.folder)
                && skipped.iter().any(|(p, _)| p == platform.folder)),
            "{} is required",
            platform.folder
        );
        for spec in fmu_pack::fmus() {
            let fmu = dist().join(format!("{}.fmu", spec.identifier));
            let name = format!(
                "binaries/{}/{}",
                platform.folder,
                platform.binary_name(spec.identifier)
            );
            let present = entry(&fmu, &name).is_some();
            let reported = skipped.iter().any(|(p, _)| p == platform.folder);
            assert!(
                present != reported,
                "{}: {name} present = {present}, reported skipped = {reported}",
                fmu.display()
            );
        }
    }
}

fn target() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| fmu_pack::workspace_root().join("target"))
}

#[test]
fn the_checks_refuse_wrong_binaries() {
    // The host build links against this machine's glibc (2.35 on Debian 12).
    let host = std::fs::read(target().join("release/libterrain_fmu.so"))
        .expect("host build of terrain-fmu (fmu-pack builds it)");
    let err = inspect::check_linux64(&host).expect_err("the host .so needs a newer glibc");
    assert!(err.contains("needs glibc newer than 2.17"), "{err}");
    let libm = std::fs::read("/lib/x86_64-linux-gnu/libm.so.6").expect("libm");
    assert!(inspect::check_linux64(&libm)
        .expect_err("libm exports no FMI function")
        .contains("does not export fmi2GetTypesPlatform"));
    assert!(inspect::check_win64(&host)
        .expect_err("an ELF file")
        .contains("not a PE32+"));
    assert!(inspect::check_darwin64(&host)
        .expect_err("an ELF file")
        .contains("not a universal Mach-O"));

    let Some(binaries) = shipped("darwin64") else {
        return;
    };
    let (id, universal) = &binaries[0];
    let fat = object::read::macho::MachOFatFile32::parse(&universal[..]).expect("universal");
    use object::read::macho::FatArch;
    let arch = &fat.arches()[0];
    let (offset, size) = arch.file_range();
    let thin = &universal[offset as usize..(offset + size) as usize];
    assert!(
        inspect::check_darwin64(thin)
            .expect_err("one slice")
            .contains("not a universal Mach-O"),
        "{id}"
    );
    // The same file asking for macOS 14.0: LC_BUILD_VERSION's minos patched in a copy.
    let macho =
        object::read::macho::MachOFile64::<object::Endianness>::parse(thin).expect("slice parses");
    let (build, _) = macho
        .build_version()
        .expect("load commands")
        .expect("LC_BUILD_VERSION");
    let minos_at =
        offset as usize + (std::ptr::addr_of!(build.minos) as usize - thin.as_ptr() as usize);
    let mut patched = universal.clone();
    patched[minos_at..minos_at + 4].copy_from_slice(&(14u32 << 16).to_le_bytes());
    let err = inspect::check_darwin64(&patched).expect_err("minimum macOS 14.0");
    assert!(err.contains("asks for macOS 14.0"), "{err}");
}

/// dist/fmi3/<Model>.fmu: every FMI 3.0 folder of every built platform, each binary
/// passing its folder's checks (ELF x86-64 or aarch64 for glibc 2.17, PE32+, a thin
/// Mach-O of the folder's architecture for macOS 11; every FMI 2.0 and 3.0 function
/// exported); the folders of a skipped platform absent.
#[test]
fn every_fmi3_folder_is_shipped_checked_or_reported_skipped() {
    let skipped = skipped();
    for platform in platforms() {
        let reported = skipped.iter().any(|(p, _)| p == platform.folder);
        for folder in platform.fmi3 {
            if reported {
                say(&format!(
                    "skipped: FMI 3.0 {} binaries were not built ({} skipped)",
                    folder.folder, platform.folder
                ));
            }
            for spec in fmu_pack::fmus() {
                let fmu = dist().join("fmi3").join(format!("{}.fmu", spec.identifier));
                let name = format!(
                    "binaries/{}/{}",
                    folder.folder,
                    platform.binary_name(spec.identifier)
                );
                match entry(&fmu, &name) {
                    Some(bytes) => {
                        assert!(
                            !reported,
                            "{}: {name} present but reported skipped",
                            fmu.display()
                        );
                        let facts = inspect::check(folder.folder, &bytes)
                            .unwrap_or_else(|e| panic!("{}: {name}: {e}", fmu.display()));
                        assert!(!facts.is_empty());
                    }
                    None => assert!(
                        reported,
                        "{}: no {name}, and {} is not reported skipped",
                        fmu.display(),
                        platform.folder
                    ),
                }
            }
        }
    }
}

#[test]
fn the_fmi3_checks_refuse_wrong_binaries() {
    let host = std::fs::read(target().join("release/libterrain_fmu.so"))
        .expect("host build of terrain-fmu (fmu-pack builds it)");
    assert!(inspect::check("aarch64-linux", &host)
        .expect_err("an x86-64 file")
        .contains("not an aarch64 ELF file"));
    assert!(inspect::check("x86_64-darwin", &host)
        .expect_err("an ELF file")
        .contains("Mach-O"));
    // A binary exporting only the FMI 2.0 functions is refused: libm exports neither.
    let libm = std::fs::read("/lib/x86_64-linux-gnu/libm.so.6").expect("libm");
    assert!(inspect::check("x86_64-linux", &libm).is_err());
    let Some(binaries) = shipped("darwin64") else {
        return;
    };
    let (id, universal) = &binaries[0];
    assert!(
        inspect::check("aarch64-darwin", universal)
            .expect_err("a universal file is no thin one")
            .contains("Mach-O"),
        "{id}"
    );
    // Each slice of the universal file passes as its own folder and fails as the other.
    let fat = object::read::macho::MachOFatFile32::parse(&universal[..]).expect("universal");
    use object::read::macho::FatArch;
    for arch in fat.arches() {
        let (offset, size) = arch.file_range();
        let thin = &universal[offset as usize..(offset + size) as usize];
        let (right, wrong) = match arch.architecture() {
            object::Architecture::X86_64 => ("x86_64-darwin", "aarch64-darwin"),
            _ => ("aarch64-darwin", "x86_64-darwin"),
        };
        inspect::check(right, thin).unwrap_or_else(|e| panic!("{id} as {right}: {e}"));
        assert!(inspect::check(wrong, thin).is_err(), "{id} as {wrong}");
    }
}
