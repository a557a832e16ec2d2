//! Loading an FMU's shared library and resolving its functions by name, for FMI 2.0 and
//! 3.0 alike, as fmpy and OMSimulator do: a binary that lacks a function is refused with
//! the missing symbol's name.

use std::path::Path;

use crate::Error;

/// Opens a library with every symbol bound at once (RTLD_NOW): with lazy binding a
/// binary needing a symbol nothing provides loads, passes `validate` and dies with
/// "symbol lookup error" (exit 127) in the middle of a run. Windows binds at load anyway.
///
/// # Safety
/// As `libloading::Library::new`: the library's initialisers run.
unsafe fn open(path: &Path) -> Result<libloading::Library, libloading::Error> {
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        // SAFETY: as this function's contract.
        unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }.map(libloading::Library::from)
    }
    #[cfg(not(unix))]
    {
        // SAFETY: as this function's contract.
        unsafe { libloading::Library::new(path) }
    }
}

/// Loads `path` (a regular file), dlerror()'s text in the error.
pub fn load(path: &Path) -> Result<libloading::Library, Error> {
    if !path.is_file() {
        return Err(Error::Missing(path.to_owned()));
    }
    // SAFETY: loading a shared library runs its initialisers; an FMU binary is code the
    // user asked us to run.
    unsafe { open(path) }.map_err(|e| {
        // libloading puts dlerror()'s text (the missing library, the bad ELF) in the
        // source, not in the message.
        let detail = std::error::Error::source(&e)
            .map(|s| format!(": {s}"))
            .unwrap_or_default();
        Error::LoadBinary {
            binary: path.to_owned(),
            reason: format!("{e}{detail}"),
        }
    })
}

/// A table of C functions resolved by name: `Functions` with one field per function,
/// `REQUIRED_SYMBOLS` (what `validate` checks) and `Functions::resolve`.
macro_rules! functions {
    (#[$doc:meta] $($field:ident : $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        #[$doc]
        #[allow(non_snake_case)]
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        /// Names of the symbols a co-simulation binary must export.
        pub const REQUIRED_SYMBOLS: &[&str] = &[$($sym),*];

        impl Functions {
            /// # Safety
            /// Each symbol must be the function of the signature given here.
            unsafe fn resolve(lib: &libloading::Library, path: &std::path::Path) -> Result<Functions, crate::Error> {
                Ok(Functions {
                    // SAFETY: the caller promises the signatures.
                    $($field: *unsafe { lib
                        .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($sym, "\0").as_bytes()) }
                        .map_err(|_| crate::Error::MissingSymbol { binary: path.to_owned(), symbol: $sym })?,)*
                })
            }
        }
    };
}
pub(crate) use functions;
