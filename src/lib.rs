//! tunnel-cosim: the application crate of the workspace, a thin CLI (`src/main.rs`) over
//! two libraries with one job each:
//! * `cosim-master` (`crates/master`): the generic FMI 2.0 / SSP master, usable alone;
//! * `paper-experiments` (`crates/experiments`): the paper's system and experiments on
//!   top of it.
//!
//! This library only gathers both under one name for the CLI, the integration tests in
//! `tests/` and the benchmarks; the code lives in the two crates (the Python binding
//! depends on them directly).

pub use cosim_master::{
    diagnostics, error, fmi2, fmu, input, master, ssp, terminal, Error, ErrorClass,
};
pub use paper_experiments as experiments;
pub use paper_experiments::{direct, metrics, paper_system};

/// The workspace root, for locating the FMU binaries built by `fmu-pack`.
pub fn workspace_root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}
