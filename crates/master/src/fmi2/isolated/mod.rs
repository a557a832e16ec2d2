//! FMUs out of process (`--isolate`): each instance runs in a child process, the master
//! re-executed as an FMU host (`tunnel-cosim fmu-host LIBRARY`), and its calls travel as
//! length-prefixed postcard frames through shared memory on Linux ([`shm`]: one region
//! per host, the child's stdin and stdout then its doorbells and its end's signal), over
//! the child's stdin and stdout elsewhere (or with [`PIPES_VARIABLE`] set).
//!
//! The parent side is an ordinary [`Binary`] whose function table holds proxies: the
//! instance, the master and its checks (no call after fmi2Fatal, messages carried in
//! errors) are the same code in both modes, and no byte of the FMU's library is loaded
//! into the master. When the host dies in a call (a segfault, `abort()`, `exit()`, a
//! stack overflow) or does not answer within the call timeout (then it is killed), the
//! proxy logs why through the instance's logger and answers fmi2Fatal, so the run ends
//! with exit 4 naming the FMU, the call and the signal, and the master cleans up as after
//! any failed run.
//!
//! What isolation does not do: the FMU still runs with the master's rights and can read
//! or write whatever the user can. It limits crashes, not malice.

use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use serde::{Deserialize, Serialize};

mod host;
mod process;
mod proxies;
mod remote;
#[cfg(target_os = "linux")]
mod shm;

pub use host::serve;
pub use proxies::{begin_step, finish_step, instantiate_with, proxy_functions, together};

use super::binding::Binary;
use crate::Error;

/// Set (to anything) in the master's environment, the frames of the host processes it
/// starts go over the pipes on Linux too, as elsewhere (the bench's comparison, and a way
/// out should shared memory misbehave somewhere).
pub const PIPES_VARIABLE: &str = "TUNNEL_COSIM_ISOLATION_PIPES";

/// How an isolated FMU's instances are run.
#[derive(Clone, Debug)]
pub struct Isolation {
    /// The executable that serves `fmu-host` (this master).
    pub host: PathBuf,
    /// Longest a call may take before its host process is killed; `None` waits.
    pub call_timeout: Option<Duration>,
    /// A system's instances share one host process ([`together`]) instead of one each.
    pub together: bool,
}

impl Isolation {
    /// Isolation by this very executable, run as `<exe> fmu-host ...`: a program built
    /// on this library must answer that command line by calling [`serve`] (as the
    /// `tunnel-cosim` CLI does), or set `host` to an executable that does.
    pub fn new(call_timeout: Option<Duration>) -> Result<Isolation, Error> {
        Ok(Isolation {
            host: std::env::current_exe()?,
            call_timeout,
            together: false,
        })
    }
}

/// One isolated FMU library: what each of its instances' host processes loads.
#[derive(Clone, Debug)]
pub struct Isolated {
    pub library: PathBuf,
    pub isolation: Isolation,
}

/// An isolated [`Binary`] for `library`, after a host process has loaded it and
/// resolved every function (so a broken binary is refused as in-process, exit 3).
pub fn binary(library: &Path, isolation: &Isolation) -> Result<Binary, Error> {
    let done = Command::new(&isolation.host)
        .args(["fmu-host", "--check"])
        .arg(library)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()?;
    if !done.status.success() {
        let reason = String::from_utf8_lossy(&done.stdout).trim().to_owned();
        let reason = if reason.is_empty() {
            format!(
                "its host process failed to load it ({})",
                describe(done.status)
            )
        } else {
            reason
        };
        return Err(Error::LoadBinary {
            binary: library.to_owned(),
            reason,
        });
    }
    Ok(Binary::isolated(Isolated {
        library: library.to_owned(),
        isolation: isolation.clone(),
    }))
}

/// The protocol's host side in this process, for its fuzz target (`fuzz/`): serves the
/// byte stream `requests` (request frames, as the master writes them) with `binary`, and
/// returns the host's exit code and each reply frame it wrote as the master reads it
/// (its status, or why it is no reply).
#[doc(hidden)]
pub fn serve_bytes(
    binary: std::sync::Arc<Binary>,
    requests: &[u8],
) -> (i32, Vec<Result<i32, String>>) {
    let mut written = Vec::new();
    let serving = host::Serving::One(binary);
    let code = host::serve_streams(serving, requests, &mut written, Progress::default());
    let mut replies = Vec::new();
    let mut rest = written.as_slice();
    while !rest.is_empty() {
        match read_frame(&mut rest) {
            Ok(frame) => replies.push(
                postcard::from_bytes::<Reply>(&frame)
                    .map(|r| r.status)
                    .map_err(|e| e.to_string()),
            ),
            Err(e) => {
                replies.push(Err(format!("a cut frame: {e}")));
                break;
            }
        }
    }
    (code, replies)
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Request {
    Instantiate {
        name: String,
        guid: String,
        resources: Option<String>,
        logging_on: bool,
    },
    SetDebugLogging {
        on: bool,
        categories: Vec<String>,
    },
    SetupExperiment {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal(Vec<u32>),
    GetInteger(Vec<u32>),
    GetBoolean(Vec<u32>),
    GetString(Vec<u32>),
    SetReal(Vec<u32>, Vec<f64>),
    SetInteger(Vec<u32>, Vec<i32>),
    SetBoolean(Vec<u32>, Vec<bool>),
    SetString(Vec<u32>, Vec<String>),
    DoStep {
        t: f64,
        h: f64,
    },
    GetRealStatus(i32),
    GetBooleanStatus(i32),
    FreeInstance,
    /// A host of several instances (`fmu-host --together`) loads this library for the
    /// instance the frame is addressed to, which its next request instantiates.
    Load {
        library: PathBuf,
    },
}

/// A frame of a host of several instances: the request, and the instance it is for.
#[derive(Debug, Serialize, Deserialize)]
struct Addressed<R> {
    number: u32,
    request: R,
}

/// The host's count of the requests it has begun, where the master can see it (through
/// shared memory): the call a host ended in, when it had not sent the replies before it.
#[derive(Default)]
struct Progress {
    #[cfg(target_os = "linux")]
    begun: Option<shm::Begun>,
}

impl Progress {
    /// The host begins a request.
    fn begin(&self) {
        #[cfg(target_os = "linux")]
        if let Some(begun) = &self.begun {
            begun.begin();
        }
    }

    /// The host's count, where it is seen.
    fn count(&self) -> Option<u32> {
        #[cfg(target_os = "linux")]
        return self.begun.as_ref().map(shm::Begun::count);
        #[cfg(not(target_os = "linux"))]
        None
    }
}

/// [`Reply::status`] of an fmi2Instantiate that returned NULL (no fmi2Status).
const INSTANTIATE_REFUSED: i32 = -1;

/// What an FMU logged: (status, category, message) each.
type Logs = Vec<(i32, String, String)>;

/// A call's answer: its status ([`INSTANTIATE_REFUSED`] or an fmi2Status), the values asked
/// for, and what the FMU logged meanwhile as (status, category, message).
#[derive(Debug, Default, Serialize, Deserialize)]
struct Reply {
    status: i32,
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    strings: Vec<String>,
    logs: Logs,
    /// The worst status of the instance's sets since its last reply, where not
    /// fmi2OK, and the call that returned it (sets get no reply of their own).
    set: Option<(i32, String)>,
}

impl Request {
    /// A set's name: sets are answered in the instance's next reply, not on their own.
    fn set_call(&self) -> Option<&'static str> {
        match self {
            Request::SetReal(..) => Some("fmi2SetReal"),
            Request::SetInteger(..) => Some("fmi2SetInteger"),
            Request::SetBoolean(..) => Some("fmi2SetBoolean"),
            Request::SetString(..) => Some("fmi2SetString"),
            _ => None,
        }
    }
}

const MAX_FRAME: usize = 1 << 30;

/// A frame's bytes up to which one is read in place, at once.
const SMALL_FRAME: usize = 1 << 16;

/// Writes one frame into `w` (buffered: the caller flushes), encoded in this thread's
/// scratch buffer (a step's dozen frames allocate nothing).
fn write_frame(w: &mut impl Write, value: &impl Serialize) -> io::Result<()> {
    thread_local! {
        static SCRATCH: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    SCRATCH.with_borrow_mut(|scratch| {
        let mut bytes = std::mem::take(scratch);
        bytes.clear();
        bytes.extend_from_slice(&[0; 4]);
        let mut bytes = postcard::to_extend(value, bytes).map_err(io::Error::other)?;
        let n = (bytes.len() - 4) as u32;
        bytes[..4].copy_from_slice(&n.to_le_bytes());
        let written = w.write_all(&bytes);
        if bytes.capacity() <= SMALL_FRAME {
            *scratch = bytes;
        }
        written
    })
}

fn read_frame(r: &mut impl Read) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    read_frame_into(r, &mut bytes)?;
    Ok(bytes)
}

/// Reads one frame into `bytes` (replacing what it held).
fn read_frame_into(r: &mut impl Read, bytes: &mut Vec<u8>) -> io::Result<()> {
    let mut length = [0u8; 4];
    r.read_exact(&mut length)?;
    let n = u32::from_le_bytes(length) as usize;
    if n > MAX_FRAME {
        return Err(io::Error::other(format!("a frame of {n} bytes")));
    }
    bytes.clear();
    let cut = |got: &str| {
        io::Error::new(
            io::ErrorKind::UnexpectedEof,
            format!("a frame cut after {got} of its {n} bytes"),
        )
    };
    if n <= SMALL_FRAME {
        bytes.resize(n, 0);
        return r.read_exact(bytes).map_err(|e| match e.kind() {
            // read_exact does not say how many came.
            io::ErrorKind::UnexpectedEof => cut("some"),
            _ => e,
        });
    }
    // Memory grows with the bytes that arrive, never ahead of them: a length that lies
    // (a host whose FMU wrote over its output) would otherwise cost up to MAX_FRAME
    // before the first byte, and abort a master that cannot have it.
    r.take(n as u64).read_to_end(bytes)?;
    if bytes.len() < n {
        return Err(cut(&bytes.len().to_string()));
    }
    Ok(())
}

/// How a process ended, signal named.
fn describe(status: std::process::ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            let name = match signal {
                libc::SIGSEGV => "SIGSEGV, a segmentation fault",
                libc::SIGABRT => "SIGABRT, abort() or a stack overflow",
                libc::SIGBUS => "SIGBUS",
                libc::SIGFPE => "SIGFPE",
                libc::SIGILL => "SIGILL",
                libc::SIGKILL => "SIGKILL",
                libc::SIGTERM => "SIGTERM",
                _ => "a signal",
            };
            return format!("killed by signal {signal} ({name})");
        }
    }
    match status.code() {
        Some(code) => format!("it exited with status {code} (the FMU ended its process)"),
        None => "it ended".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by fuzz/isolation_frames (libFuzzer: "malloc(471597057)" from a 4-byte
    /// length): a frame whose length says 1 GiB and whose bytes stop after a few is a
    /// cut frame, and reading it allocates what came, not what it said.
    #[test]
    fn a_lying_frame_length_costs_only_the_bytes_that_came() {
        let mut stream: Vec<u8> = (MAX_FRAME as u32).to_le_bytes().to_vec();
        stream.extend_from_slice(b"abc");
        let (result, largest) = crate::test_alloc::largest_allocation(|| {
            read_frame(&mut stream.as_slice()).map(|frame| frame.len())
        });
        let e = result.expect_err("a cut frame");
        assert_eq!(e.kind(), io::ErrorKind::UnexpectedEof, "{e}");
        assert!(
            largest < 1 << 20,
            "reading it allocated {largest} bytes at once"
        );
        // A whole frame still reads as it did.
        let mut whole = 3u32.to_le_bytes().to_vec();
        whole.extend_from_slice(b"abc");
        assert_eq!(read_frame(&mut whole.as_slice()).unwrap(), b"abc");
    }
}
