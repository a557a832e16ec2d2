//! The master's side of an isolated FMU's instance: the host process, the requests sent
//! to it and the replies read back, with the deferred sets and the predicted gets that
//! save round trips. The C functions of the isolated function table are in
//! [`super::proxies`].

use std::collections::VecDeque;
use std::ffi::{c_char, c_void, CString};
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::process::{Child, Command, Stdio};

use super::{describe, read_frame, Isolated, Reply, Request};
use crate::fmi2::binding::{LoggerFn, Status, ERROR, FATAL, OK};

/// A reply the master has not read yet, in the order the host will send them.
enum Pending {
    /// A set call, answered later: sets need no value back, so they travel with the
    /// next call that does, and a failure is reported by that call.
    Set(&'static str),
    /// A get sent right behind fmi2DoStep because the same get followed the previous
    /// step: the master's output fetch costs no round trip of its own.
    Predicted(Request),
}

/// One isolated instance, behind the `Component` pointer the proxies receive.
pub(super) struct Remote {
    name: CString,
    logger: Option<LoggerFn>,
    environment: *mut c_void,
    child: Child,
    to_host: BufWriter<Box<dyn Write>>,
    /// Reads the host's replies, each wait at most the call timeout (then TimedOut).
    from_host: BufReader<Box<dyn Read>>,
    /// The call timeout in seconds, for its message.
    call_timeout_s: f64,
    pending: VecDeque<Pending>,
    /// The gets seen since the last fmi2DoStep, before any other call: the next step's
    /// predictions.
    recorded: Vec<Request>,
    recording: bool,
    /// A deferred set that failed, reported by the next call.
    failed: Option<(&'static str, Status)>,
    /// The predictions sent behind a step whose reply is not read yet.
    in_flight: Option<Vec<Request>>,
    /// What the last fmi2GetString returned, valid until the next call.
    strings: Vec<CString>,
    dead: bool,
}

impl Remote {
    /// Starts the host process of `isolated` for the instance `name`, whose messages go to
    /// `logger` with `environment` (the master's, alive as long as the instance); the
    /// reason when the process cannot be started.
    pub(super) fn start(
        isolated: &Isolated,
        name: &str,
        logger: Option<LoggerFn>,
        environment: *mut c_void,
    ) -> Result<Remote, String> {
        let mut command = Command::new(&isolated.isolation.host);
        command
            .arg("fmu-host")
            .arg(&isolated.library)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        // Its own process group: Ctrl-C goes to the master, which stops the run and frees
        // the instance, instead of killing the host under it.
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        let timeout = isolated.isolation.call_timeout;
        let shared = shared_memory(&mut command);
        let mut child = command.spawn().map_err(|e| {
            format!(
                "cannot start the FMU's host process {}: {e}",
                isolated.isolation.host.display()
            )
        })?;
        let (stdin, stdout) = (
            child.stdin.take().expect("piped stdin"),
            child.stdout.take().expect("piped stdout"),
        );
        let (to_host, from_host): (Box<dyn Write>, Box<dyn Read>) = match shared {
            #[cfg(target_os = "linux")]
            Some((_file, region)) => {
                use super::shm::{Doorbells, RingEnd};
                let pid = child.id() as libc::pid_t;
                let bells = match Doorbells::new(stdout.into(), stdin.into(), Some(pid)) {
                    Ok(bells) => bells,
                    Err(e) => {
                        let _ = child.kill();
                        let _ = child.wait();
                        return Err(format!("cannot set up the FMU's host process: {e}"));
                    }
                };
                (
                    Box::new(RingEnd::new(&region, 0, &bells, timeout)),
                    Box::new(RingEnd::new(&region, 1, &bells, timeout)),
                )
            }
            _ => (
                Box::new(stdin),
                Box::new(TimedPipe {
                    pipe: stdout,
                    timeout,
                }),
            ),
        };
        Ok(Remote {
            name: CString::new(name).unwrap_or_default(),
            logger,
            environment,
            child,
            to_host: BufWriter::with_capacity(1 << 16, to_host),
            from_host: BufReader::with_capacity(1 << 16, from_host),
            call_timeout_s: timeout.unwrap_or_default().as_secs_f64(),
            pending: VecDeque::new(),
            recorded: Vec::new(),
            recording: false,
            failed: None,
            in_flight: None,
            strings: Vec::new(),
            dead: false,
        })
    }

    /// fmi2FreeInstance: the host frees its instance and exits (unless it is dead).
    pub(super) fn free(mut self) {
        if !self.dead {
            self.call("fmi2FreeInstance", Request::FreeInstance);
            let _ = self.child.wait();
        }
    }

    /// Keeps the strings of an fmi2GetString reply until the next call, as FMI 2.0
    /// promises the caller, and returns pointers to them.
    pub(super) fn keep_strings(&mut self, strings: &[String]) -> Vec<*const c_char> {
        self.strings = strings
            .iter()
            .map(|s| CString::new(s.replace('\0', "")).unwrap_or_default())
            .collect();
        self.strings.iter().map(|s| s.as_ptr()).collect()
    }

    pub(super) fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', "")).unwrap_or_default();
        // SAFETY: the logger and environment come from the callbacks given to
        // proxy_instantiate, which the master's Instance keeps alive until after it has
        // freed this Remote; the strings are CStrings alive across the call, and "%s"
        // consumes the one vararg passed, a C string.
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        };
    }

    fn fatal() -> Reply {
        Reply {
            status: FATAL,
            ..Reply::default()
        }
    }

    /// Queues a request without waiting for its answer.
    fn send(&mut self, request: &Request) -> bool {
        let bytes = match postcard::to_allocvec(request) {
            Ok(b) => b,
            Err(_) => return false,
        };
        self.to_host
            .write_all(&(bytes.len() as u32).to_le_bytes())
            .and_then(|_| self.to_host.write_all(&bytes))
            .is_ok()
    }

    /// The next reply, after flushing what is queued; `None` when the host died or timed
    /// out (then logged as fmi2Fatal and the instance is dead).
    fn receive(&mut self, call: &str) -> Option<Reply> {
        if self.to_host.flush().is_err() {
            self.died(call);
            return None;
        }
        let frame = match read_frame(&mut self.from_host) {
            Ok(f) => f,
            Err(e) if e.kind() == io::ErrorKind::TimedOut => {
                self.kill();
                let limit = self.call_timeout_s;
                self.log(FATAL, "logStatusFatal", &format!("{call} did not return within the call timeout of {limit} s; the FMU's host process was killed"));
                return None;
            }
            Err(e) if e.kind() == io::ErrorKind::InvalidData => {
                // The shared memory's counts lie: its FMU wrote over the host's memory.
                self.kill();
                self.log(FATAL, "logStatusFatal", &format!("{call}: the FMU's host process answered what is no reply ({e}); it was killed"));
                return None;
            }
            Err(_) => {
                self.died(call);
                return None;
            }
        };
        match postcard::from_bytes::<Reply>(&frame) {
            Ok(reply) => {
                for (status, category, message) in &reply.logs {
                    self.log(*status, category, message);
                }
                Some(reply)
            }
            Err(e) => {
                self.kill();
                self.log(FATAL, "logStatusFatal", &format!("{call}: the FMU's host process answered what is no reply ({e}); it was killed"));
                None
            }
        }
    }

    /// Reads the queued replies up to (not including) the answer to `request`, and that
    /// answer when it was predicted.
    fn settle(&mut self, call: &str, request: Option<&Request>) -> Result<Option<Reply>, ()> {
        while let Some(front) = self.pending.pop_front() {
            let reply = self.receive(call).ok_or(())?;
            match front {
                Pending::Set(set) => {
                    if reply.status >= ERROR && self.failed.is_none() {
                        self.failed = Some((set, reply.status));
                    }
                }
                Pending::Predicted(predicted) => {
                    if request.is_some_and(|r| *r == predicted) {
                        return Ok(Some(reply));
                    }
                }
            }
        }
        Ok(None)
    }

    /// Reads the answer of a step still in flight (its status no longer wanted: the
    /// master moved on after another component failed), so replies stay in order.
    fn land(&mut self) {
        if self.in_flight.is_some() {
            self.finish_step();
        }
    }

    /// A deferred set that failed makes the call that carried it fail too.
    fn report_failed_set(&mut self, reply: &mut Reply) {
        if let Some((set, status)) = self.failed.take() {
            if status > reply.status {
                self.log(
                    status,
                    "logStatusError",
                    &format!(
                        "{set} returned {} (an isolated FMU answers a set with its next call)",
                        crate::fmi2::binding::status_name(status)
                    ),
                );
                reply.status = status;
            }
        }
    }

    /// A call whose answer the master needs now.
    pub(super) fn call(&mut self, call: &'static str, request: Request) -> Reply {
        self.land();
        if self.dead {
            return Self::fatal();
        }
        if self.recording
            && matches!(
                request,
                Request::GetReal(_) | Request::GetInteger(_) | Request::GetBoolean(_)
            )
        {
            self.recorded.push(request.clone());
        } else {
            self.recording = false;
        }
        let mut reply = match self.settle(call, Some(&request)) {
            Err(()) => return Self::fatal(),
            Ok(Some(reply)) => reply,
            Ok(None) => {
                if !self.send(&request) {
                    self.died(call);
                    return Self::fatal();
                }
                match self.receive(call) {
                    Some(reply) => reply,
                    None => return Self::fatal(),
                }
            }
        };
        self.report_failed_set(&mut reply);
        reply
    }

    /// A set: sent now, answered with the next call.
    pub(super) fn set(&mut self, call: &'static str, request: Request) -> Status {
        self.land();
        if self.dead {
            return FATAL;
        }
        self.recording = false;
        if !self.send(&request) {
            self.died(call);
            return FATAL;
        }
        self.pending.push_back(Pending::Set(call));
        OK
    }

    /// Sends fmi2DoStep, with the gets that followed the previous step behind it, and
    /// returns without waiting: the host steps while the master starts the others.
    pub(super) fn begin_step(&mut self, t: f64, h: f64) -> bool {
        self.land();
        if self.dead {
            return false;
        }
        let predictions = std::mem::take(&mut self.recorded);
        self.recording = false;
        let sent = self.send(&Request::DoStep { t, h })
            && predictions.iter().all(|p| self.send(p))
            && self.to_host.flush().is_ok();
        if !sent {
            self.died("fmi2DoStep");
            return false;
        }
        self.in_flight = Some(predictions);
        true
    }

    /// The status of the step [`Remote::begin_step`] sent.
    pub(super) fn finish_step(&mut self) -> Status {
        let Some(predictions) = self.in_flight.take() else {
            return FATAL;
        };
        let mut reply = match self.settle("fmi2DoStep", None) {
            Err(()) => return FATAL,
            Ok(_) => match self.receive("fmi2DoStep") {
                Some(reply) => reply,
                None => return FATAL,
            },
        };
        self.pending
            .extend(predictions.into_iter().map(Pending::Predicted));
        self.recording = true;
        self.report_failed_set(&mut reply);
        reply.status
    }

    pub(super) fn step(&mut self, t: f64, h: f64) -> Status {
        if self.begin_step(t, h) {
            self.finish_step()
        } else {
            FATAL
        }
    }

    pub(super) fn kill(&mut self) {
        self.dead = true;
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    fn died(&mut self, call: &str) {
        self.dead = true;
        // A host still running answered what cannot be read (its FMU wrote over the
        // shared memory or the frames): it is ended first, so the wait cannot hang.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
        }
        let how = match self.child.wait() {
            Ok(status) => describe(status),
            Err(e) => format!("it cannot be waited for: {e}"),
        };
        self.log(
            FATAL,
            "logStatusFatal",
            &format!("the FMU's host process ended during {call}: {how}"),
        );
    }
}

/// A new shared-memory region for the host `command` starts, passed to it as an inherited
/// descriptor (`--shared-memory FD`); `None` (the frames then go over the pipes) where
/// there is none: not Linux, or memfd_create refused (a sandbox).
#[cfg(target_os = "linux")]
fn shared_memory(
    command: &mut Command,
) -> Option<(std::fs::File, std::sync::Arc<super::shm::Region>)> {
    use std::os::fd::AsRawFd;
    if std::env::var_os(super::PIPES_VARIABLE).is_some() {
        return None;
    }
    let (file, region) = super::shm::create().ok()?;
    super::shm::inheritable(command, &file);
    command
        .arg("--shared-memory")
        .arg(file.as_raw_fd().to_string());
    Some((file, region))
}

#[cfg(not(target_os = "linux"))]
fn shared_memory(_command: &mut Command) -> Option<((), ())> {
    None
}

/// The host's stdout, each read waiting at most the call timeout (then TimedOut).
struct TimedPipe {
    pipe: std::process::ChildStdout,
    timeout: Option<std::time::Duration>,
}

impl Read for TimedPipe {
    #[cfg(unix)]
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        use std::os::fd::AsRawFd;
        if let Some(limit) = self.timeout {
            let mut fd = libc::pollfd {
                fd: self.pipe.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            };
            let deadline = std::time::Instant::now() + limit;
            loop {
                let left = deadline.saturating_duration_since(std::time::Instant::now());
                let ms = left.as_millis().min(i32::MAX as u128) as i32;
                // SAFETY: `fd` is one initialised pollfd on the stack, the count passed;
                // poll only writes its `revents`. The descriptor is the open pipe from the
                // host.
                match unsafe { libc::poll(&mut fd, 1, ms) } {
                    n if n > 0 => break,
                    0 => return Err(io::ErrorKind::TimedOut.into()),
                    _ if io::Error::last_os_error().kind() == io::ErrorKind::Interrupted => {}
                    _ => break, // the read reports the problem
                }
            }
        }
        self.pipe.read(buf)
    }

    #[cfg(not(unix))]
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.pipe.read(buf) // no call timeout here: reads block
    }
}
