//! A private temporary folder for the process: `TMPDIR` points into it, so every folder
//! the master unpacks lands there, and [`check_empty`] after each input finds what a
//! failed or finished read left behind. It is removed when the fuzzer exits.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

struct Scratch {
    /// Files the target writes its input into.
    inputs: PathBuf,
    /// `TMPDIR` of this process.
    temporary: PathBuf,
}

static SCRATCH: OnceLock<Scratch> = OnceLock::new();

extern "C" fn remove_at_exit() {
    if let Some(s) = SCRATCH.get() {
        let _ = std::fs::remove_dir_all(s.inputs.parent().unwrap_or(&s.inputs));
    }
}

fn scratch() -> &'static Scratch {
    SCRATCH.get_or_init(|| {
        let root = std::env::temp_dir().join(format!("tunnel-cosim-fuzz-{}", std::process::id()));
        let inputs = root.join("inputs");
        let temporary = root.join("tmp");
        std::fs::create_dir_all(&inputs).expect("the scratch folder");
        std::fs::create_dir_all(&temporary).expect("the scratch temporary folder");
        // Set once, before any temporary folder is made; libFuzzer runs inputs on one
        // thread.
        std::env::set_var("TMPDIR", &temporary);
        // SAFETY: registers a plain extern "C" function without arguments.
        unsafe { libc::atexit(remove_at_exit) };
        Scratch { inputs, temporary }
    })
}

/// The folder a target writes its input files into (made on first use).
pub fn inputs() -> &'static Path {
    &scratch().inputs
}

/// Panics (a finding) when anything is left in the process's temporary folder.
pub fn check_empty() {
    let left: Vec<_> = std::fs::read_dir(&scratch().temporary)
        .expect("the scratch temporary folder")
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .collect();
    assert!(left.is_empty(), "left in the temporary folder: {left:?}");
}
