//! Importing FMI 2.0 co-simulation binaries: symbol resolution and a safe instance handle.

pub mod binding;
pub mod instance;
pub mod isolated;

pub use binding::{Binary, Status};
pub use instance::{Instance, InstantiateOptions, LogRecord};
