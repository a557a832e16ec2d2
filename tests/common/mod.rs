//! Shared helpers of the C-ABI tests: the built FMU binaries and their GUIDs.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use tunnel_cosim::fmi2::{Binary, Instance, InstantiateOptions};

pub fn library(file: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let path = target.join("release").join(file);
    assert!(path.is_file(), "{} is missing: run `cargo run --release -p fmu-pack` first (tools/test does)", path.display());
    path
}

pub fn robot_binary() -> Arc<Binary> {
    Arc::new(Binary::load(&library("libtracked_robot_fmu.so")).expect("TrackedRobot binary loads"))
}

pub fn robot_guid() -> String {
    fmi2_export::guid::<robot_models::TrackedRobot>()
}

pub fn robot(binary: &Arc<Binary>, name: &str) -> Instance {
    Instance::instantiate(binary.clone(), name, &robot_guid(), &InstantiateOptions::default()).expect("instantiate")
}
