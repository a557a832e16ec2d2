//! Shared helpers of the C-ABI tests: the built FMU binaries and their GUIDs.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use robot_models::registry::{self, ModelVisitor, ShippedFmu};
use tunnel_cosim::fmi2::{Binary, Instance, InstantiateOptions};

pub fn library(file: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let path = target.join("release").join(file);
    assert!(
        path.is_file(),
        "{} is missing: run `cargo run --release -p fmu-pack` first (tools/test does)",
        path.display()
    );
    path
}

/// The file name of model `M`'s host build (from the registry).
pub fn library_file<M: fmi2_export::Model>() -> String {
    registry::entry::<M>()
        .unwrap_or_else(|| panic!("{} is not in the registry", M::INFO.identifier))
        .host_library()
}

pub fn robot_binary() -> Arc<Binary> {
    let file = library_file::<robot_models::TrackedRobot>();
    Arc::new(Binary::load(&library(&file)).expect("TrackedRobot binary loads"))
}

pub fn robot_guid() -> String {
    fmi2_export::guid::<robot_models::TrackedRobot>()
}

pub fn robot(binary: &Arc<Binary>, name: &str) -> Instance {
    Instance::instantiate(
        binary.clone(),
        name,
        &robot_guid(),
        &InstantiateOptions::default(),
    )
    .expect("instantiate")
}

/// One shipped FMU binary: its model identifier, its release cdylib, its GUID and its
/// declarations, for tests that hold every FMU to the same rules.
pub struct Shipped {
    pub identifier: &'static str,
    pub binary: Arc<Binary>,
    pub guid: String,
    /// The FMI 3.0 instantiationToken of the same binary.
    pub token3: String,
    pub library_file: String,
    pub variables: &'static [fmi2_export::Variable],
}

/// Loads each registered FMU's host build as a [`Shipped`].
struct Load;

impl ModelVisitor for Load {
    type Output = Shipped;
    fn apply<M: fmi2_export::Model>(&mut self, fmu: &ShippedFmu) -> Shipped {
        let library_file = fmu.host_library();
        Shipped {
            identifier: fmu.identifier,
            binary: Arc::new(
                Binary::load(&library(&library_file))
                    .unwrap_or_else(|e| panic!("{library_file} loads: {e}")),
            ),
            guid: fmi2_export::guid::<M>(),
            token3: fmi2_export::instantiation_token::<M>(),
            library_file,
            variables: M::VARIABLES,
        }
    }
}

/// Every FMU binary the workspace ships (`robot_models::registry`, which fmu-pack packs).
pub fn every_fmu() -> Vec<Shipped> {
    registry::every_fmu(&mut Load)
}

/// Writes a zip archive of `(name, bytes)` entries.
pub fn zip_file(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// The robot's committed modelDescription.xml.
pub fn robot_xml() -> String {
    std::fs::read_to_string(
        tunnel_cosim::workspace_root().join("modelDescription/TrackedRobot.xml"),
    )
    .unwrap()
}
