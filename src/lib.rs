//! tunnel-cosim: the master side of the toolkit. It loads FMI 2.0 co-simulation FMUs
//! (ours or anyone's), couples them and runs the paper's scenarios.

pub mod error;
pub mod fmi2;

pub use error::Error;
