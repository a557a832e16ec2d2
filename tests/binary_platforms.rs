//! The master picks the binary of the platform it runs on and, when an FMU lacks it,
//! names the platforms the FMU does offer (issue 11): on this Linux machine an FMU with
//! only Windows and macOS binaries is refused with both named.

mod common;

use common::{robot_xml, zip_file};
use tunnel_cosim::fmu::{host_platform, Fmu};

#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
#[test]
fn this_machine_is_linux64() {
    assert_eq!(host_platform(), Some(("linux64", "so")));
}

#[test]
fn a_missing_platform_names_those_the_fmu_offers() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("TrackedRobot.fmu");
    let xml = robot_xml();
    // Contents that are never loaded: the master must stop at the missing folder.
    zip_file(
        &fmu,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("binaries/win64/TrackedRobot.dll", b"MZ"),
            ("binaries/darwin64/TrackedRobot.dylib", b"\xca\xfe\xba\xbe"),
            ("binaries/win64/other.txt", b""),
        ],
    );
    let fmu = Fmu::open(&fmu).unwrap();
    assert_eq!(fmu.platforms(), ["darwin64", "win64"]);
    let err = fmu.binary().err().expect("no linux64 binary").to_string();
    assert!(
        err.contains("binaries/linux64/TrackedRobot.so inside") && err.contains("does not exist"),
        "{err}"
    );
    assert!(
        err.contains("offers binaries for darwin64, win64 only"),
        "{err}"
    );

    let bare = dir.path().join("Bare.fmu");
    zip_file(&bare, &[("modelDescription.xml", xml.as_bytes())]);
    let err = Fmu::open(&bare)
        .unwrap()
        .binary()
        .err()
        .expect("no binary")
        .to_string();
    assert!(err.contains("has no binary for any platform"), "{err}");
}

#[test]
fn the_shipped_fmus_offer_every_platform_they_were_built_for() {
    let dist = tunnel_cosim::workspace_root().join("dist");
    let manifest = std::fs::read_to_string(dist.join("PLATFORMS.txt")).expect(
        "dist/PLATFORMS.txt: run `cargo run --release -p fmu-pack` first (tools/test does)",
    );
    let built: Vec<&str> = manifest
        .lines()
        .filter_map(|l| l.split_once(" built: "))
        .map(|(p, _)| p)
        .collect();
    let mut built = built.to_vec();
    built.sort();
    let fmu = Fmu::open(&dist.join("TrackedRobot.fmu")).unwrap();
    assert_eq!(fmu.platforms(), built);
    fmu.binary().expect("the linux64 binary loads");
    // Only this machine's binary is unpacked; the others stay in the archive.
    let (host, _) = host_platform().unwrap();
    let unpacked: Vec<String> = std::fs::read_dir(fmu.root().join("binaries"))
        .unwrap()
        .map(|d| d.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(unpacked, [host], "binaries/ holds {unpacked:?}");
}
