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
/// As `libloading::Library::new`: loading runs the library's initialisers (and, on
/// unix, binds its symbols), arbitrary code the caller must be willing to run.
unsafe fn open(path: &Path) -> Result<libloading::Library, libloading::Error> {
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        // SAFETY: the caller accepts the library's initialisers (this function's contract,
        // Library::open's only one); RTLD_LOCAL keeps its symbols from resolving another
        // library's.
        unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }.map(libloading::Library::from)
    }
    #[cfg(not(unix))]
    {
        // SAFETY: the caller accepts the library's initialisers (this function's contract,
        // Library::new's only one).
        unsafe { libloading::Library::new(path) }
    }
}

/// Loads `path` (a regular file), dlerror()'s text in the error.
pub fn load(path: &Path) -> Result<libloading::Library, Error> {
    if !path.is_file() {
        return Err(Error::Missing(path.to_owned()));
    }
    // SAFETY: open runs the library's initialisers. An FMU binary is code the user asked
    // us to run, and it runs with the user's rights either way; what it does at load time
    // is as trusted as what it does in fmi2DoStep (`--isolate` loads it in a child process,
    // which contains a crash, not misbehaviour).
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
            /// Each symbol the library exports under one of these names must be a function
            /// of the signature given here.
            unsafe fn resolve(lib: &libloading::Library, path: &std::path::Path) -> Result<Functions, crate::Error> {
                Ok(Functions {
                    // SAFETY: Library::get is sound when the symbol has the type asked for,
                    // which the caller promises for every name of the table; each name is
                    // NUL-terminated by concat!. The fn pointer copied out stays valid as long
                    // as the library, which every Binary keeps loaded beside its Functions.
                    $($field: *unsafe { lib
                        .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($sym, "\0").as_bytes()) }
                        .map_err(|_| crate::Error::MissingSymbol { binary: path.to_owned(), symbol: $sym })?,)*
                })
            }
        }
    };
}
pub(crate) use functions;
