//! A host process as the master sees it: the child, the frames' two ways (shared memory or
//! the pipes), and, for a host that runs several instances (`--isolate=together`), whose
//! reply comes next. Every request is answered by one reply, in the order sent; a host
//! running several instances answers each before it starts the next, so the reply that
//! never came is the call that was running when the host died or hung.

use std::collections::VecDeque;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex, MutexGuard};

use super::{describe, read_frame_into, write_frame, Addressed, Isolation, Progress};
use super::{Reply, Request};

/// The number of an instance in its host process (0 in a host of its own).
pub(super) type Number = u32;

/// A host process shared by the instances that hold it; the last one to let go closes its
/// pipes and waits for it to exit.
#[derive(Clone)]
pub(super) struct Shared(Arc<Mutex<HostProcess>>);

impl Shared {
    pub(super) fn lock(&self) -> MutexGuard<'_, HostProcess> {
        // A panic while it was held leaves nothing half-done that matters here: the
        // worst is a frame half-queued, which the host then reads as garbage and ends.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Why the host answers no more, and in whose call.
#[derive(Clone, Debug)]
pub(super) struct Ended {
    /// The instance whose reply never came, and its call.
    pub(super) owner: Number,
    pub(super) call: &'static str,
    pub(super) why: Why,
}

#[derive(Clone, Debug)]
pub(super) enum Why {
    /// The process ended: how.
    Died(String),
    /// It did not answer within the call timeout (s) and was killed.
    TimedOut(f64),
    /// It answered what is no reply, and was killed.
    Garbled(String),
}

impl Ended {
    /// What the loggers say: `other` names the owner when another instance of the same
    /// host says it.
    pub(super) fn message(&self, other: Option<&str>) -> String {
        let (host, call) = match other {
            None => ("the FMU's host process".to_owned(), self.call.to_owned()),
            Some(o) => (
                format!("the host process it shared with {o}"),
                format!("{o}'s {}", self.call),
            ),
        };
        match &self.why {
            Why::Died(how) => format!("{host} ended during {call}: {how}"),
            Why::TimedOut(limit) => format!(
                "{call} did not return within the call timeout of {limit} s; {host} was killed"
            ),
            Why::Garbled(e) => {
                format!("{call}: {host} answered what is no reply ({e}); it was killed")
            }
        }
    }
}

pub(super) struct HostProcess {
    child: Child,
    to_host: BufWriter<Box<dyn Write + Send>>,
    /// Reads the host's replies, each wait at most the call timeout (then TimedOut).
    from_host: BufReader<Box<dyn Read + Send>>,
    call_timeout_s: f64,
    /// Runs several instances: each frame carries its instance's number.
    together: bool,
    /// The instances' names, by number (for what one says of another's call).
    names: Vec<String>,
    /// How many requests the host has begun, where it can be seen.
    progress: Progress,
    /// The requests sent whose reply has not been read, with whether one comes (sets get
    /// none: see [`Request::set_call`]); the front is the oldest.
    owners: VecDeque<(Number, &'static str, bool)>,
    /// Requests sent and done with (their reply read, or a set followed by a reply):
    /// the host's progress counts from the same start.
    answered: u32,
    /// Replies read ahead of their instance's turn (another instance was waiting), by
    /// number.
    inboxes: Vec<VecDeque<Reply>>,
    /// The frame being read.
    frame: Vec<u8>,
    ended: Option<Ended>,
}

impl HostProcess {
    /// Starts `fmu-host` with `isolation`: for `library` alone, or with `None` a host of
    /// several instances (`--together`), each of whose libraries its requests name. The
    /// reason when the process cannot be started.
    pub(super) fn start(isolation: &Isolation, library: Option<&Path>) -> Result<Shared, String> {
        let mut command = Command::new(&isolation.host);
        command.arg("fmu-host");
        match library {
            Some(library) => command.arg(library),
            None => command.arg("--together"),
        };
        command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        // Its own process group: Ctrl-C goes to the master, which stops the run and frees
        // the instance, instead of killing the host under it.
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        let timeout = isolation.call_timeout;
        let shared = shared_memory(&mut command);
        let mut child = command.spawn().map_err(|e| {
            format!(
                "cannot start the FMU's host process {}: {e}",
                isolation.host.display()
            )
        })?;
        let (stdin, stdout) = (
            child.stdin.take().expect("piped stdin"),
            child.stdout.take().expect("piped stdout"),
        );
        type Ways = (Box<dyn Write + Send>, Box<dyn Read + Send>, Progress);
        let (to_host, from_host, progress): Ways = match shared {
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
                    Progress {
                        begun: Some(super::shm::Begun::new(&region)),
                    },
                )
            }
            _ => (
                Box::new(stdin),
                Box::new(TimedPipe {
                    pipe: stdout,
                    timeout,
                }),
                Progress::default(),
            ),
        };
        Ok(Shared(Arc::new(Mutex::new(HostProcess {
            child,
            to_host: BufWriter::with_capacity(1 << 16, to_host),
            from_host: BufReader::with_capacity(1 << 16, from_host),
            call_timeout_s: timeout.unwrap_or_default().as_secs_f64(),
            together: library.is_none(),
            progress,
            names: Vec::new(),
            owners: VecDeque::new(),
            answered: 0,
            inboxes: Vec::new(),
            frame: Vec::new(),
            ended: None,
        }))))
    }

    /// A number for the instance `name` (0 in a host of its own).
    pub(super) fn join(&mut self, name: &str) -> Number {
        if !self.together {
            self.names.clear();
            self.inboxes.clear();
        }
        self.names.push(name.to_owned());
        self.inboxes.push(VecDeque::new());
        (self.names.len() - 1) as Number
    }

    /// The instance name of `number`.
    pub(super) fn name(&self, number: Number) -> &str {
        self.names.get(number as usize).map_or("?", String::as_str)
    }

    /// Whether the host answers no more.
    pub(super) fn ended(&self) -> Option<&Ended> {
        self.ended.as_ref()
    }

    /// Queues `request` of instance `number` (its `call`) without waiting for its reply.
    pub(super) fn send(
        &mut self,
        number: Number,
        call: &'static str,
        request: &Request,
    ) -> Result<(), Ended> {
        if let Some(ended) = &self.ended {
            return Err(ended.clone());
        }
        let written = if self.together {
            write_frame(&mut self.to_host, &Addressed { number, request })
        } else {
            write_frame(&mut self.to_host, request)
        };
        let replied = request.set_call().is_none();
        self.owners.push_back((number, call, replied));
        written.map_err(|_| self.died((number, call)))
    }

    /// A step of instance `number` is queued: the host gets it now, to step while the
    /// master queues the others' (their own hosts step at the same time; a shared host
    /// steps this one while the master encodes the next: measured on keypoints 600 s,
    /// 0.50-0.56 s against 0.52-0.69 s when a shared host got the system's steps with the
    /// first wait).
    pub(super) fn step_queued(&mut self, number: Number) -> Result<(), Ended> {
        self.flush(number, "fmi2DoStep")
    }

    /// Sends what is queued.
    fn flush(&mut self, number: Number, call: &'static str) -> Result<(), Ended> {
        if let Some(ended) = &self.ended {
            return Err(ended.clone());
        }
        self.to_host.flush().map_err(|_| self.died((number, call)))
    }

    /// The next reply to instance `number` (the caller knows one is due), reading past
    /// the other instances' replies, which wait in their inboxes; after flushing what is
    /// queued.
    pub(super) fn receive(&mut self, number: Number, call: &'static str) -> Result<Reply, Ended> {
        let inbox = self.inboxes.get_mut(number as usize);
        if let Some(reply) = inbox.and_then(VecDeque::pop_front) {
            return Ok(reply);
        }
        self.flush(number, call)?;
        let ours = (number, call);
        loop {
            let Some(&(owner, _, _)) = self.owners.iter().find(|o| o.2) else {
                // Nothing of ours is due: a caller's bookkeeping went wrong; the host is
                // fine, but there is nothing to wait for.
                return Err(self.end(ours, Why::Garbled("no reply was due".into())));
            };
            match read_frame_into(&mut self.from_host, &mut self.frame) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::TimedOut => {
                    let limit = self.call_timeout_s;
                    return Err(self.end(ours, Why::TimedOut(limit)));
                }
                Err(e) if e.kind() == io::ErrorKind::InvalidData => {
                    // The shared memory's counts lie: its FMU wrote over the host's memory.
                    return Err(self.end(ours, Why::Garbled(e.to_string())));
                }
                Err(_) => return Err(self.died(ours)),
            };
            let reply = match postcard::from_bytes::<Reply>(&self.frame) {
                Ok(reply) => reply,
                Err(e) => return Err(self.end(ours, Why::Garbled(e.to_string()))),
            };
            // The sets before it are done with too: the host ran them first.
            while let Some((_, _, replied)) = self.owners.pop_front() {
                self.answered = self.answered.wrapping_add(1);
                if replied {
                    break;
                }
            }
            if owner == number {
                return Ok(reply);
            }
            if let Some(inbox) = self.inboxes.get_mut(owner as usize) {
                inbox.push_back(reply);
            }
        }
    }

    /// The host is killed for `why` (a call that went on past the call timeout, an
    /// answer that is none), in the call [`HostProcess::culprit`] names.
    fn end(&mut self, ours: (Number, &'static str), why: Why) -> Ended {
        if let Some(ended) = &self.ended {
            return ended.clone();
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let culprit = self.culprit(ours);
        self.finish(culprit, why)
    }

    /// The call the host was in when it ended: the last it began, where its progress is
    /// seen; else, in a host of several instances (which answers each request before the
    /// next), the first whose answer did not come; else `ours`, the call whose reply was
    /// awaited.
    fn culprit(&self, ours: (Number, &'static str)) -> (Number, &'static str) {
        let last_begun = self.progress.count().and_then(|begun| {
            let index = begun.wrapping_sub(self.answered).checked_sub(1)? as usize;
            self.owners
                .get(index)
                .map(|&(number, call, _)| (number, call))
        });
        // Sets send no reply: a host without progress that crashed in one is taken to
        // have crashed in the call answered next.
        let first_answered = self.owners.iter().find(|o| o.2);
        match (last_begun, first_answered) {
            (Some(culprit), _) => culprit,
            (None, Some(&(number, call, _))) if self.together => (number, call),
            _ => ours,
        }
    }

    /// The host died in the call [`HostProcess::culprit`] names (`ours` the call sent or
    /// awaited).
    fn died(&mut self, ours: (Number, &'static str)) -> Ended {
        if let Some(ended) = &self.ended {
            return ended.clone();
        }
        // A host still running answered what cannot be read (its FMU wrote over the
        // shared memory or the frames): it is ended first, so the wait cannot hang.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
        }
        let how = match self.child.wait() {
            Ok(status) => describe(status),
            Err(e) => format!("it cannot be waited for: {e}"),
        };
        let culprit = self.culprit(ours);
        self.finish(culprit, Why::Died(how))
    }

    fn finish(&mut self, (owner, call): (Number, &'static str), why: Why) -> Ended {
        let ended = Ended { owner, call, why };
        self.owners.clear();
        self.ended = Some(ended.clone());
        ended
    }
}

impl Drop for HostProcess {
    /// Closes the host's pipes (it ends at their end) and waits for it.
    fn drop(&mut self) {
        if self.ended.is_none() {
            let _ = self.to_host.flush();
            let closed: Box<dyn Write + Send> = Box::new(io::sink());
            drop(std::mem::replace(&mut self.to_host, BufWriter::new(closed)));
            let closed: Box<dyn Read + Send> = Box::new(io::empty());
            drop(std::mem::replace(
                &mut self.from_host,
                BufReader::new(closed),
            ));
            let _ = self.child.wait();
        }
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
    /// Not kept to where reads cannot wait with a limit (Windows: reads block).
    #[cfg_attr(not(unix), allow(dead_code))]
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
