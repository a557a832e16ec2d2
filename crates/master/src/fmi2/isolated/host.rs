//! The host process of isolated FMUs: `tunnel-cosim fmu-host LIBRARY` loads the library
//! into itself and serves one instance's calls from stdin, answering on stdout;
//! `fmu-host --together` serves a whole system's instances, each frame addressed to one.

use std::collections::HashMap;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::INSTANTIATE_REFUSED;
use super::{read_frame_into, write_frame, Addressed, Logs, Progress, Reply, Request};
use crate::fmi2::binding::{Binary, StatusKind, DISCARD, ERROR, OK};
use crate::fmi2::instance::{Instance, InstantiateOptions};
use crate::Error;

/// What a host process serves: one instance of the library it was started with, or
/// (`--together`) the instances of a whole system, each of the library its first frame
/// names ([`Request::Load`]), its frames addressed by number.
pub enum Serving {
    One(Arc<Binary>),
    Together,
}

/// `tunnel-cosim fmu-host [--check] [--shared-memory FD] (LIBRARY | --together)`: serves
/// one instance of `library` until fmi2FreeInstance or the end of stdin (with `None`,
/// any number of instances until the end of stdin), its frames over stdin/stdout or, with
/// `shared_memory`, through the region the master passed as that descriptor (stdin then
/// only tells that the master is still there). With `check`, only loads the library and
/// resolves its functions; the reason of a failure goes to stdout.
pub fn serve(library: Option<&Path>, check: bool, shared_memory: Option<i32>) -> i32 {
    let serving = match library {
        Some(library) => match Binary::load(library) {
            Ok(b) => Serving::One(Arc::new(b)),
            Err(e) => {
                println!("{e}");
                return 1;
            }
        },
        None => Serving::Together,
    };
    if check {
        return 0;
    }
    #[cfg(target_os = "linux")]
    if let Some(fd) = shared_memory {
        return match shared_streams(fd) {
            Ok((requests, replies, begun)) => {
                let progress = Progress { begun: Some(begun) };
                serve_streams(serving, requests, replies, progress)
            }
            Err(e) => {
                eprintln!("fmu-host: the shared memory: {e}");
                1
            }
        };
    }
    if shared_memory.is_some() {
        eprintln!("fmu-host: shared memory is a Linux transport");
        return 1;
    }
    let (input, output) = match protocol_streams() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("fmu-host: {e}");
            return 1;
        }
    };
    serve_streams(serving, input, output, Progress::default())
}

/// One instance the host serves: its library, once instantiated the instance, and how
/// many of its messages have been passed on.
struct Slot {
    binary: Arc<Binary>,
    instance: Option<Instance>,
    seen: usize,
    /// What its sets since its last reply answered: the worst status not fmi2OK and
    /// its call, and what the FMU logged meanwhile.
    carried: (Option<(i32, String)>, Logs),
}

/// The host's loop: serves `serving` from the request frames of `input`, answering each
/// with a reply frame on `output`, until fmi2FreeInstance of its one instance or the end
/// of `input`; the host's exit code.
pub(super) fn serve_streams(
    serving: Serving,
    input: impl Read,
    output: impl Write,
    progress: Progress,
) -> i32 {
    let (mut input, mut output) = (
        BufReader::with_capacity(1 << 16, input),
        BufWriter::with_capacity(1 << 16, output),
    );
    let together = matches!(serving, Serving::Together);
    // By number: the master numbers a system's instances from 0 as it makes them.
    let mut slots: Vec<Option<Slot>> = Vec::new();
    if let Serving::One(binary) = serving {
        slots.push(Some(Slot::new(binary)));
    }
    let mut libraries: HashMap<PathBuf, Arc<Binary>> = HashMap::new();
    let mut frame = Vec::new();
    // Replies are flushed when no request is waiting: the sets, step and gets the master
    // sends together are answered together. Where the master cannot see the host's
    // progress, a host of several instances answers each request before the next runs:
    // the reply missing when it dies is the call it died in, whichever instance made it.
    let flush_each = together && progress.count().is_none();
    loop {
        if (flush_each || input.buffer().is_empty()) && output.flush().is_err() {
            return 0;
        }
        if read_frame_into(&mut input, &mut frame).is_err() {
            return 0;
        }
        let decoded = if together {
            postcard::from_bytes::<Addressed<Request>>(&frame).map(|a| (a.number, a.request))
        } else {
            postcard::from_bytes::<Request>(&frame).map(|r| (0, r))
        };
        let Ok((number, request)) = decoded else {
            eprintln!("fmu-host: a request it cannot read");
            return 1;
        };
        progress.begin();
        let mut reply = Reply::default();
        let free = matches!(request, Request::FreeInstance);
        let set = request.set_call();
        let index = number as usize;
        let free_slot = match slots.get(index) {
            Some(slot) => slot.is_none(),
            None => index == slots.len(),
        };
        match (request, slots.get_mut(index).and_then(Option::as_mut)) {
            (Request::Load { library }, _) if together && free_slot => {
                match load(&mut libraries, &library) {
                    Ok(binary) if index == slots.len() => slots.push(Some(Slot::new(binary))),
                    Ok(binary) => slots[index] = Some(Slot::new(binary)),
                    Err(e) => refuse(&mut reply, e),
                }
            }
            (Request::Load { .. }, _) => refuse(
                &mut reply,
                format!("instance {number} cannot load a library"),
            ),
            (request, Some(slot)) => slot.serve(request, &mut reply),
            (request, None) => refuse(
                &mut reply,
                format!("{request:?}: no instance {number} in this host process"),
            ),
        }
        let slot = slots.get_mut(index).and_then(Option::as_mut);
        match (set, slot) {
            // A set's answer waits for the instance's next reply.
            (Some(call), Some(slot)) => {
                slot.carry(call, reply);
                continue;
            }
            (Some(_), None) => continue, // said by its next call, which finds no instance
            (None, Some(slot)) => slot.deliver(&mut reply),
            (None, None) => {}
        }
        if free {
            // Frees the instance first: a crash there is a crash in fmi2FreeInstance.
            let slot = slots.get_mut(index).and_then(Option::take);
            if let Some(i) = slot.and_then(|s| s.instance) {
                let _ = i.free();
            }
        }
        if write_frame(&mut output, &reply).is_err() || (free && !together) {
            let _ = output.flush();
            return 0;
        }
    }
}

/// The library at `path`, loaded once for every instance of it (as in the master's own
/// process: an FMU that can be instantiated only once per process is a copy each time).
fn load(libraries: &mut HashMap<PathBuf, Arc<Binary>>, path: &Path) -> Result<Arc<Binary>, String> {
    if let Some(binary) = libraries.get(path) {
        return Ok(binary.clone());
    }
    let binary = Arc::new(Binary::load(path).map_err(|e| e.to_string())?);
    libraries.insert(path.to_owned(), binary.clone());
    Ok(binary)
}

fn refuse(reply: &mut Reply, message: String) {
    reply.status = ERROR;
    reply.logs.push((ERROR, "logStatusError".into(), message));
}

impl Slot {
    fn new(binary: Arc<Binary>) -> Slot {
        Slot {
            binary,
            instance: None,
            seen: 0,
            carried: (None, Vec::new()),
        }
    }

    /// Keeps a set's answer for the next reply.
    fn carry(&mut self, call: &str, answer: Reply) {
        let (worst, logs) = &mut self.carried;
        if answer.status != OK && worst.as_ref().is_none_or(|(s, _)| answer.status > *s) {
            *worst = Some((answer.status, call.to_owned()));
        }
        logs.extend(answer.logs);
    }

    /// Puts the sets' answers into `reply`, their messages before its own.
    fn deliver(&mut self, reply: &mut Reply) {
        let (worst, mut logs) = std::mem::take(&mut self.carried);
        reply.set = worst;
        if !logs.is_empty() {
            logs.append(&mut reply.logs);
            reply.logs = logs;
        }
    }

    /// Runs `request`, answered in `reply` with the messages the instance logged.
    fn serve(&mut self, request: Request, reply: &mut Reply) {
        match (request, self.instance.as_mut()) {
            (
                Request::Instantiate {
                    name,
                    guid,
                    resources,
                    logging_on,
                },
                None,
            ) => {
                let options = InstantiateOptions {
                    resource_uri: resources,
                    logging_on,
                    silent: true,
                    ..InstantiateOptions::default()
                };
                match Instance::instantiate(self.binary.clone(), &name, &guid, &options) {
                    Ok(i) => self.instance = Some(i),
                    Err(Error::Instantiate { messages, .. }) => {
                        reply.status = INSTANTIATE_REFUSED;
                        reply.logs = messages
                            .into_iter()
                            .map(|m| (ERROR, "logStatusError".to_owned(), m))
                            .collect();
                    }
                    Err(e) => {
                        reply.status = INSTANTIATE_REFUSED;
                        reply
                            .logs
                            .push((ERROR, "logStatusError".into(), e.to_string()));
                    }
                }
            }
            (request, Some(i)) => execute(i, request, reply),
            (request, None) => refuse(
                reply,
                format!("{request:?}: no instance in this host process"),
            ),
        }
        if let Some(i) = &self.instance {
            let (records, total) = i.messages_after(self.seen);
            self.seen = total;
            reply.logs.extend(
                records
                    .into_iter()
                    .map(|r| (r.status, r.category, r.message)),
            );
        }
    }
}

/// The protocol's streams: stdin, and the original stdout, while fd 1 is pointed at
/// stderr so that an FMU printing to stdout cannot corrupt the frames.
#[cfg(unix)]
fn protocol_streams() -> io::Result<(io::Stdin, std::fs::File)> {
    use std::os::fd::FromRawFd;
    // SAFETY: dup and dup2 take and return descriptor numbers and touch no memory of
    // ours; at worst they fail, which is checked.
    let protocol = unsafe { libc::dup(1) };
    // SAFETY: as above; fd 1 now names stderr's file, the protocol keeps the original.
    if protocol < 0 || unsafe { libc::dup2(2, 1) } < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `protocol` is an open descriptor dup just made, which nothing else knows
    // of: the File becomes its only owner and closes it once.
    Ok((io::stdin(), unsafe { std::fs::File::from_raw_fd(protocol) }))
}

/// The rings of the region inherited as `fd`, the pipes of [`protocol_streams`] their
/// doorbells (stdin, and stdout with fd 1 pointed at stderr).
#[cfg(target_os = "linux")]
fn shared_streams(
    fd: i32,
) -> io::Result<(super::shm::RingEnd, super::shm::RingEnd, super::shm::Begun)> {
    use std::os::fd::{AsFd, OwnedFd};
    let (stdin, stdout) = protocol_streams()?;
    let stdin = stdin.as_fd().try_clone_to_owned()?;
    let bells = super::shm::Doorbells::new(stdin, OwnedFd::from(stdout), None)?;
    super::shm::host_ends(fd, &bells)
}

#[cfg(not(unix))]
fn protocol_streams() -> io::Result<(io::Stdin, io::Stdout)> {
    Ok((io::stdin(), io::stdout()))
}

/// fmi2Discard for a status kind FMI 2.0 does not define, as an FMU would answer it (the
/// master only asks named kinds; the proxy passes on whatever it was given).
fn unknown_kind(reply: &mut Reply, call: &str, kind: i32) -> i32 {
    let message = format!("{call}: status kind {kind} is not an fmi2StatusKind");
    reply
        .logs
        .push((DISCARD, "logStatusDiscard".into(), message));
    DISCARD
}

fn execute(i: &mut Instance, request: Request, reply: &mut Reply) {
    reply.status = match request {
        Request::Instantiate { .. } => ERROR,
        Request::SetDebugLogging { on, categories } => i.set_debug_logging(
            on,
            &categories.iter().map(String::as_str).collect::<Vec<_>>(),
        ),
        Request::SetupExperiment {
            tolerance,
            start,
            stop,
        } => i.setup_experiment_with_tolerance(tolerance, start, stop),
        Request::EnterInitializationMode => i.enter_initialization_mode(),
        Request::ExitInitializationMode => i.exit_initialization_mode(),
        Request::Terminate => i.terminate(),
        Request::Reset => i.reset(),
        Request::GetReal(vrs) => {
            reply.reals = vec![0.0; vrs.len()];
            i.get_real(&vrs, &mut reply.reals)
        }
        Request::GetInteger(vrs) => {
            reply.integers = vec![0; vrs.len()];
            i.get_integer(&vrs, &mut reply.integers)
        }
        Request::GetBoolean(vrs) => {
            reply.booleans = vec![false; vrs.len()];
            i.get_boolean(&vrs, &mut reply.booleans)
        }
        Request::GetString(vrs) => {
            let (status, strings) = i.get_string(&vrs);
            reply.strings = strings;
            status
        }
        Request::SetReal(vrs, values) if vrs.len() == values.len() => i.set_real(&vrs, &values),
        Request::SetInteger(vrs, values) if vrs.len() == values.len() => {
            i.set_integer(&vrs, &values)
        }
        Request::SetBoolean(vrs, values) if vrs.len() == values.len() => {
            i.set_boolean(&vrs, &values)
        }
        Request::SetString(vrs, values) if vrs.len() == values.len() => {
            i.set_string(&vrs, &values.iter().map(String::as_str).collect::<Vec<_>>())
        }
        Request::SetReal(..)
        | Request::SetInteger(..)
        | Request::SetBoolean(..)
        | Request::SetString(..) => ERROR,
        Request::DoStep { t, h } => i.do_step(t, h),
        Request::GetRealStatus(kind) => match StatusKind::from_code(kind) {
            Some(kind) => {
                let mut value = 0.0;
                let status = i.get_real_status(kind, &mut value);
                reply.reals = vec![value];
                status
            }
            None => unknown_kind(reply, "fmi2GetRealStatus", kind),
        },
        Request::GetBooleanStatus(kind) => match StatusKind::from_code(kind) {
            Some(kind) => {
                let mut value = false;
                let status = i.get_boolean_status(kind, &mut value);
                reply.booleans = vec![value];
                status
            }
            None => unknown_kind(reply, "fmi2GetBooleanStatus", kind),
        },
        Request::FreeInstance => OK,
        Request::Load { .. } => ERROR,
    };
}
