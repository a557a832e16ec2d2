//! Importing FMI 3.0 co-simulation binaries: symbol resolution and a safe instance
//! handle, beside [`crate::fmi2`]; what both share (the log, the status checks, the fatal
//! bookkeeping) is [`crate::calls`], and the master steps either through
//! [`crate::instance::Instance`].

pub mod binding;
pub mod instance;

pub use binding::Binary;
pub use instance::{variables_of, Instance, InstantiateOptions, StepReport, Stepped};
