//! The host process of an isolated FMU: `tunnel-cosim fmu-host LIBRARY` loads the library
//! into itself and serves one instance's calls from stdin, answering on stdout.

use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::Path;
use std::sync::Arc;

use super::{read_frame, write_frame, Reply, Request, INSTANTIATE_REFUSED};
use crate::fmi2::binding::{Binary, StatusKind, DISCARD, ERROR, OK};
use crate::fmi2::instance::{Instance, InstantiateOptions};
use crate::Error;

/// `tunnel-cosim fmu-host [--check] [--shared-memory FD] LIBRARY`: serves one instance of
/// `library` until fmi2FreeInstance or the end of stdin, its frames over stdin/stdout or,
/// with `shared_memory`, through the region the master passed as that descriptor (stdin
/// then only tells that the master is still there). With `check`, only loads the library
/// and resolves its functions; the reason of a failure goes to stdout.
pub fn serve(library: &Path, check: bool, shared_memory: Option<i32>) -> i32 {
    let binary = match Binary::load(library) {
        Ok(b) => Arc::new(b),
        Err(e) => {
            println!("{e}");
            return 1;
        }
    };
    if check {
        return 0;
    }
    #[cfg(target_os = "linux")]
    if let Some(fd) = shared_memory {
        return match shared_streams(fd) {
            Ok((requests, replies)) => serve_streams(binary, requests, replies),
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
    serve_streams(binary, input, output)
}

/// The host's loop: serves one instance of `binary` from the request frames of `input`,
/// answering each with a reply frame on `output`, until fmi2FreeInstance or the end of
/// `input`; the host's exit code.
pub(super) fn serve_streams(binary: Arc<Binary>, input: impl Read, output: impl Write) -> i32 {
    // Replies are flushed when no request is waiting: the sets, step and gets the
    // master sends together are answered together.
    let (mut input, mut output) = (
        BufReader::with_capacity(1 << 16, input),
        BufWriter::with_capacity(1 << 16, output),
    );
    let mut instance: Option<Instance> = None;
    let mut seen = 0;
    loop {
        if input.buffer().is_empty() && output.flush().is_err() {
            return 0;
        }
        let Ok(frame) = read_frame(&mut input) else {
            return 0;
        };
        let Ok(request) = postcard::from_bytes::<Request>(&frame) else {
            eprintln!("fmu-host: a request it cannot read");
            return 1;
        };
        let mut reply = Reply::default();
        let free = matches!(request, Request::FreeInstance);
        match (request, instance.as_mut()) {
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
                match Instance::instantiate(binary.clone(), &name, &guid, &options) {
                    Ok(i) => instance = Some(i),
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
            (request, Some(i)) => execute(i, request, &mut reply),
            (request, None) => {
                reply.status = ERROR;
                reply.logs.push((
                    ERROR,
                    "logStatusError".into(),
                    format!("{request:?}: no instance in this host process"),
                ));
            }
        }
        if let Some(i) = &instance {
            let (records, total) = i.messages_after(seen);
            seen = total;
            reply.logs.extend(
                records
                    .into_iter()
                    .map(|r| (r.status, r.category, r.message)),
            );
        }
        if free {
            // Frees the instance first: a crash there is a crash in fmi2FreeInstance.
            if let Some(i) = instance.take() {
                let _ = i.free();
            }
        }
        if write_frame(&mut output, &reply).is_err() || free {
            let _ = output.flush();
            return 0;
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
fn shared_streams(fd: i32) -> io::Result<(super::shm::RingEnd, super::shm::RingEnd)> {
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
    };
}
