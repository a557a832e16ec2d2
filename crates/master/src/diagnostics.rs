//! Where the master's warnings go: the FMUs' logged warnings and errors, a component that
//! ended the run early, a failing `fmi2Terminate` after a complete run.
//!
//! By default each is a line on stderr as it happens (the CLI's behaviour). A caller that
//! must not print, such as the Python package, wraps a run in [`capture`] and gets the
//! lines back instead. The capture is per thread: FMI calls and the FMU's logger callback
//! run on the thread that steps the simulation, so concurrent runs on other threads keep
//! their own lines (or print them) and nothing is shared between them.

use std::cell::RefCell;

thread_local! {
    static CAPTURED: RefCell<Option<Vec<String>>> = const { RefCell::new(None) };
}

/// Reports one warning line: into the current thread's [`capture`], else onto stderr.
pub fn report(line: String) {
    let line = CAPTURED.with(|c| match c.borrow_mut().as_mut() {
        Some(lines) => {
            lines.push(line);
            None
        }
        None => Some(line),
    });
    if let Some(line) = line {
        eprintln!("{line}");
    }
}

/// Runs `f` with every [`report`] of this thread collected instead of printed; returns
/// `f`'s result and the lines, in order. Nested captures each get their own lines.
pub fn capture<R>(f: impl FnOnce() -> R) -> (R, Vec<String>) {
    /// Puts the outer capture (or none) back when dropped, also when `f` panics, so the
    /// thread does not stay silenced.
    struct Restore(Option<Vec<String>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let outer = self.0.take();
            CAPTURED.with(|c| *c.borrow_mut() = outer);
        }
    }
    let restore = Restore(CAPTURED.with(|c| c.borrow_mut().replace(Vec::new())));
    let result = f();
    let lines = CAPTURED.with(|c| c.borrow_mut().take()).unwrap_or_default();
    drop(restore);
    (result, lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn captured_lines_come_back_in_order_and_nested_captures_keep_their_own() {
        let ((inner, inner_lines), outer_lines) = capture(|| {
            report("outer 1".into());
            let inner = capture(|| {
                report("inner".into());
                7
            });
            report("outer 2".into());
            inner
        });
        assert_eq!(inner, 7);
        assert_eq!(inner_lines, ["inner"]);
        assert_eq!(outer_lines, ["outer 1", "outer 2"]);
        // Another thread is not captured by this one's capture.
        let (_, lines) = capture(|| {
            std::thread::spawn(|| CAPTURED.with(|c| c.borrow().is_some()))
                .join()
                .unwrap()
        });
        assert!(lines.is_empty());
    }

    #[test]
    fn a_panic_inside_a_capture_does_not_leave_the_thread_captured() {
        let _ = std::panic::catch_unwind(|| capture(|| panic!("boom")));
        assert!(CAPTURED.with(|c| c.borrow().is_none()));
    }
}
