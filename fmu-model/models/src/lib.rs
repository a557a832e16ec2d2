//! The four models of the tunnel-inspection robot system, free of FMI plumbing: each file
//! declares its variables and its step on top of [`fmi2_export::Model`]. The cdylib crates
//! in `fmu-model/fmus/` export them as FMUs ([`registry`] lists them); tests and benchmarks
//! call them directly.
//!
//! Transcendental functions come from the `libm` crate (`libm::sin(x)`, not `x.sin()`):
//! `f64::sin` and friends call the platform's C library, and glibc, msvcrt and Apple's libm
//! differ in the last bit, so the same FMU gave other numbers on Windows than on Linux.
//! Models added here should do the same; `sqrt` and `powi` are exact or compiled inline
//! and stay as they are.

pub mod dopri;
pub mod fnn;
pub mod fnn_pid_controller;
pub mod guidance;
pub mod pid;
pub mod registry;
pub mod rng;
pub mod sensor_faults;
pub mod sensors;
pub mod terrain;
pub mod tracked_robot;

pub use fnn_pid_controller::FnnPidController;
pub use sensors::Sensors;
pub use terrain::Terrain;
pub use tracked_robot::TrackedRobot;
