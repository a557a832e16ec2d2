//! Messages to the importer's logger callback.
//!
//! Every FMI 2.0 message goes out as `logger(componentEnvironment, instanceName, status,
//! category, "%s", message)`: the importer's format engine never sees our text as a format
//! string, and the category is one declared in LogCategories. FMI 3.0's
//! `fmi3LogMessageCallback(instanceEnvironment, status, category, message)` takes no
//! format and no instance name. Errors, fatal errors and warnings
//! are logged unless the importer switched their category off; events only with debug
//! logging on, as in the Modelica Reference FMUs.

use std::ffi::{c_char, c_int, c_void, CString};

use crate::description::LOG_CATEGORIES;
use crate::ffi::{LoggerFn, Status};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
}

impl Category {
    fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self.index()]
    }

    fn status(self) -> Status {
        match self {
            Category::Events => Status::Ok,
            Category::StatusWarning => Status::Warning,
            Category::StatusDiscard => Status::Discard,
            Category::StatusError => Status::Error,
            Category::StatusFatal => Status::Fatal,
        }
    }
}

/// `fmi3LogMessageCallback`.
pub type LogMessageFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// The importer's logging function, of either version.
#[derive(Clone, Copy)]
pub enum Callback {
    Fmi2(LoggerFn),
    Fmi3(LogMessageFn),
}

pub struct Logger {
    callback: Option<Callback>,
    environment: *mut c_void,
    instance_name: CString,
    /// Per category (LOG_CATEGORIES order, without logAll): is it logged?
    enabled: [bool; 5],
}

impl Logger {
    pub fn new(
        callback: Option<Callback>,
        environment: *mut c_void,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        let instance_name = CString::new(instance_name.replace('\0', "")).unwrap_or_default();
        let mut logger = Logger {
            callback,
            environment,
            instance_name,
            enabled: [true; 5],
        };
        logger.enabled[Category::Events.index()] = logging_on;
        logger
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging` (named by `call` in errors): no
    /// categories means all; `logAll` means all.
    pub fn set_debug_logging(
        &mut self,
        call: &str,
        on: bool,
        categories: &[&str],
    ) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; 5];
            return Ok(());
        }
        for name in categories {
            match LOG_CATEGORIES.iter().position(|n| n == name) {
                Some(i) if i < self.enabled.len() => self.enabled[i] = on,
                Some(_) => self.enabled = [on; 5],
                None => {
                    return Err(format!(
                        "{call}: unknown log category \"{name}\"; known: {}",
                        LOG_CATEGORIES.join(", ")
                    ));
                }
            }
        }
        Ok(())
    }

    pub fn log(&self, category: Category, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        if !self.enabled[category.index()] {
            return;
        }
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        let cat = CString::new(category.name()).unwrap_or_default();
        const FORMAT: &[u8] = b"%s\0";
        match callback {
            // SAFETY: the importer passed this callback to fmi2Instantiate, and FMI 2.0 has
            // it stay callable until fmi2FreeInstance (a Logger lives inside its instance);
            // `environment` is handed back as it came, unread. The three strings are
            // NUL-terminated and owned here until the call returns, and the format "%s"
            // consumes exactly the one vararg passed, a C string.
            Callback::Fmi2(f) => unsafe {
                f(
                    self.environment,
                    self.instance_name.as_ptr(),
                    category.status() as c_int,
                    cat.as_ptr(),
                    FORMAT.as_ptr() as *const c_char,
                    message.as_ptr(),
                );
            },
            // SAFETY: the importer passed this callback to fmi3InstantiateCoSimulation,
            // which has it stay callable until fmi3FreeInstance (a Logger lives inside its
            // instance); `environment` is handed back unread; both strings are
            // NUL-terminated and owned here until the call returns.
            Callback::Fmi3(f) => unsafe {
                f(
                    self.environment,
                    category.status() as c_int,
                    cat.as_ptr(),
                    message.as_ptr(),
                );
            },
        }
    }
}
