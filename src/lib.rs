//! tunnel-cosim: the master side of the toolkit. It loads FMI 2.0 co-simulation FMUs
//! (ours or anyone's), couples them and runs the paper's scenarios.

pub mod diagnostics;
pub mod direct;
pub mod error;
pub mod experiments;
pub mod fmi2;
pub mod fmu;
pub mod input;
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

/// CPU seconds the calling thread has used: for the scaling tests, which compare the cost
/// of an input with that of one sixteen times larger and must not see other processes.
#[cfg(all(test, unix))]
pub(crate) fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(ok, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}
