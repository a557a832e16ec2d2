//! tunnel-cosim: the master side of the toolkit. It loads FMI 2.0 co-simulation FMUs
//! (ours or anyone's), couples them and runs the paper's scenarios.

pub mod diagnostics;
pub mod direct;
pub mod error;
pub mod experiments;
pub mod fmi2;
pub mod fmu;
pub mod master;
pub mod metrics;
pub mod paper_system;
pub mod ssp;
pub mod terminal;

pub use error::{Error, ErrorClass};

/// The workspace root, for locating the FMU binaries built by `fmu-pack`.
pub fn workspace_root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}
