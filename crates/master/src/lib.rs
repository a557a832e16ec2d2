//! cosim-master: an FMI 2.0 and 3.0 co-simulation master. It loads any FMI 2.0 or 3.0
//! co-simulation FMU (ours or anyone's; 3.0 with event mode and early return, see
//! [`fmi3`] and [`instance`]), couples FMUs of either standard as an SSP system
//! describes them, runs them in process or each in a host process of its own (FMI 2.0
//! only), and writes exact CSV results. It knows
//! nothing of the tunnel robot: the paper's system and experiments are the crate
//! `paper-experiments`, the CLI is `tunnel-cosim`.
//!
//! ```no_run
//! use cosim_master::master::{Options, Simulation};
//! use cosim_master::ssp::SystemSpec;
//!
//! # fn main() -> Result<(), cosim_master::Error> {
//! let mut system = SystemSpec::load("scenarios/straight.ssp".as_ref())?; // or an .fmu, an .ssd
//! system.override_parameter("controller.fnn_enabled=false")?;
//! let options = Options { stop_time: Some(30.0), ..Options::default() };
//! let mut sim = Simulation::new(&system, &options)?;
//! let x = sim.column_names().iter().position(|c| c == "robot.x").unwrap();
//! sim.run(|t, row| Ok(println!("{t} {}", row[x])))?;
//! sim.finish()?;
//! # Ok(())
//! # }
//! ```

pub mod calls;
pub mod diagnostics;
pub mod error;
pub mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod input;
pub mod instance;
pub mod library;
pub mod master;
pub mod ssp;
pub mod suggest;
pub mod terminal;
pub mod xml;

pub use error::{Error, ErrorClass};

/// CPU seconds the calling thread has used: for the scaling tests, which compare the cost
/// of an input with that of one sixteen times larger and must not see other processes.
#[cfg(all(test, unix))]
pub(crate) fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a writable timespec on the stack, all clock_gettime writes; the
    // clock id is a constant the kernel knows (an unknown one would only fail).
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(ok, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// The unit tests' allocator: the system's, noting the largest single request made on
/// each thread, so a test can bound what an input makes the master allocate.
#[cfg(test)]
pub(crate) mod test_alloc {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        static LARGEST: Cell<usize> = const { Cell::new(0) };
    }

    pub struct Noting;

    fn note(size: usize) {
        // try_with: a thread being torn down has no slot left, and needs none.
        let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
    }

    // SAFETY: every call goes to the system allocator unchanged; noting the size
    // allocates nothing (a const-initialized thread-local Cell).
    unsafe impl GlobalAlloc for Noting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            note(layout.size());
            // SAFETY: the caller's contract for alloc, passed on unchanged.
            unsafe { System.alloc(layout) }
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            note(layout.size());
            // SAFETY: the caller's contract for alloc_zeroed, passed on unchanged.
            unsafe { System.alloc_zeroed(layout) }
        }
        unsafe fn realloc(&self, p: *mut u8, layout: Layout, size: usize) -> *mut u8 {
            note(size);
            // SAFETY: `p` came from this allocator, that is from System (the caller's
            // contract for realloc).
            unsafe { System.realloc(p, layout, size) }
        }
        unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
            // SAFETY: `p` came from this allocator, that is from System.
            unsafe { System.dealloc(p, layout) }
        }
    }

    #[global_allocator]
    static NOTING: Noting = Noting;

    /// What `f` returns, and the largest single allocation it made on this thread.
    pub fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
        LARGEST.with(|l| l.set(0));
        let value = f();
        (value, LARGEST.with(Cell::get))
    }
}
