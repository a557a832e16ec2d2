//! Systems loaded once per process and reused while their files stay as they were.
//!
//! Loading is most of a short run: unpacking the `.ssp`, then each FMU, and loading its
//! binary take tens of milliseconds, the simulation of a 20 s run about as long. The
//! experiments' rayon runner shares one load within a batch; a long-lived caller that runs
//! one simulation per call (the Python package, a Dask worker of a sweep) shares them
//! here, across calls. A system is reloaded when the size or modification time of its
//! file or of any component's source changed, so a rebuilt `.ssp` or `.fmu` is never
//! simulated from its stale copy. (An FMU given as an unpacked folder is checked by the
//! folder's own time, which changes when files are added or removed, not edited.)

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::SystemTime;

use crate::fmu::FmuCache;
use crate::ssp::SystemSpec;
use crate::Error;

/// At most this many systems are kept; past it the cache starts over.
const MAX_SYSTEMS: usize = 16;

type Stamp = Option<(SystemTime, u64)>;

struct Entry {
    stamps: Vec<Stamp>,
    spec: SystemSpec,
    fmus: Arc<FmuCache>,
}

#[derive(Default)]
pub struct SystemCache {
    entries: Mutex<HashMap<PathBuf, Entry>>,
}

fn stamp(path: &Path) -> Stamp {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok()?, m.len()))
}

fn stamps(file: &Path, spec: &SystemSpec) -> Vec<Stamp> {
    std::iter::once(file)
        .chain(spec.components.iter().map(|c| c.source.as_path()))
        .map(stamp)
        .collect()
}

impl SystemCache {
    /// The process's cache.
    pub fn global() -> &'static SystemCache {
        static CACHE: OnceLock<SystemCache> = OnceLock::new();
        CACHE.get_or_init(SystemCache::default)
    }

    /// The system at `path` as [`SystemSpec::load`] reads it, and the cache its FMUs are
    /// opened through ([`super::Simulation::with_cache`]): the ones of an earlier call
    /// while no file changed, else freshly loaded (errors are never cached).
    pub fn load(&self, path: &Path) -> Result<(SystemSpec, Arc<FmuCache>), Error> {
        let key = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
        if let Ok(entries) = self.entries.lock() {
            if let Some(e) = entries.get(&key) {
                if e.stamps == stamps(&key, &e.spec) {
                    return Ok((e.spec.clone(), e.fmus.clone()));
                }
            }
        }
        let spec = SystemSpec::load(path)?;
        let fmus = Arc::new(FmuCache::default());
        if let Ok(mut entries) = self.entries.lock() {
            if entries.len() >= MAX_SYSTEMS && !entries.contains_key(&key) {
                entries.clear();
            }
            entries.insert(
                key.clone(),
                Entry {
                    stamps: stamps(&key, &spec),
                    spec: spec.clone(),
                    fmus: fmus.clone(),
                },
            );
        }
        Ok((spec, fmus))
    }

    /// Drops every system, and with the last user of each its unpacked files: a process
    /// that keeps the cache (the Python package, a Dask worker) calls it when it ends,
    /// since a `static` is never dropped and its temporary folders would outlive it.
    /// A simulation still running keeps its own system alive until it ends.
    pub fn clear(&self) {
        let drained: Vec<Entry> = match self.entries.lock() {
            Ok(mut entries) => entries.drain().map(|(_, e)| e).collect(),
            Err(poisoned) => poisoned.into_inner().drain().map(|(_, e)| e).collect(),
        };
        drop(drained);
    }

    /// Drops the system at `path`, so the next [`SystemCache::load`] loads it afresh. For
    /// a run that failed in an FMU: after fmi2Fatal its loaded binary refuses every call
    /// (FMI 2.0 §2.1.3), while a fresh copy starts clean, as a new CLI run would.
    pub fn forget(&self, path: &Path) {
        let key = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
        if let Ok(mut entries) = self.entries.lock() {
            entries.remove(&key);
        }
    }
}
