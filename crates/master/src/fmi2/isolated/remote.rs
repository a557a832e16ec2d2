//! The master's side of an isolated FMU's instance: the requests sent to its host process
//! ([`super::process`]) and the replies read back, with the deferred sets and the predicted gets that
//! save round trips. The C functions of the isolated function table are in
//! [`super::proxies`].

use std::collections::VecDeque;
use std::ffi::{c_char, c_void, CString};

use super::process::{Ended, HostProcess, Number, Shared};
use super::{Isolated, Reply, Request};
use crate::fmi2::binding::{LoggerFn, Status, ERROR, FATAL, OK};

/// One isolated instance, behind the `Component` pointer the proxies receive.
pub(super) struct Remote {
    name: CString,
    logger: Option<LoggerFn>,
    environment: *mut c_void,
    /// Its host process, its own or (`--isolate=together`) shared with the system's other
    /// instances, and its number there.
    host: Shared,
    number: Number,
    /// The gets sent right behind fmi2DoStep because the same gets followed the previous
    /// step (the master's output fetch costs no round trip of its own), whose replies
    /// are not read yet. (Sets get no reply of their own: a set that failed is said in
    /// the instance's next reply, and reported by that call.)
    pending: VecDeque<Request>,
    /// The gets seen since the last fmi2DoStep, before any other call: the next step's
    /// predictions.
    recorded: Vec<Request>,
    recording: bool,
    /// A set that failed, reported by the next call.
    failed: Option<(String, Status)>,
    /// The predictions sent behind a step whose reply is not read yet.
    in_flight: Option<Vec<Request>>,
    /// What the last fmi2GetString returned, valid until the next call.
    strings: Vec<CString>,
    dead: bool,
}

impl Remote {
    /// The instance `name` of `isolated`, in `host` when given (a host running the
    /// system's instances together, which then also loads `isolated`'s library), else in
    /// a host process of its own; its messages go to `logger` with `environment` (the
    /// master's, alive as long as the instance). The reason when there is no host.
    pub(super) fn start(
        isolated: &Isolated,
        host: Option<Shared>,
        name: &str,
        logger: Option<LoggerFn>,
        environment: *mut c_void,
    ) -> Result<Remote, String> {
        let together = host.is_some();
        let host = match host {
            Some(host) => host,
            None => HostProcess::start(&isolated.isolation, Some(&isolated.library))?,
        };
        let number = host.lock().join(name);
        let mut remote = Remote {
            name: CString::new(name).unwrap_or_default(),
            logger,
            environment,
            host,
            number,
            pending: VecDeque::new(),
            recorded: Vec::new(),
            recording: false,
            failed: None,
            in_flight: None,
            strings: Vec::new(),
            dead: false,
        };
        if together {
            let load = Request::Load {
                library: isolated.library.clone(),
            };
            let reply = remote.call("fmi2Instantiate", load);
            if reply.status != OK {
                return Err(format!(
                    "the host process of the system's isolated FMUs could not load {}",
                    isolated.library.display()
                ));
            }
        }
        Ok(remote)
    }

    /// fmi2FreeInstance: the host frees its instance (unless it is dead); a host of its
    /// own then exits, a shared one when the last of its instances is freed.
    pub(super) fn free(mut self) {
        if !self.dead {
            self.call("fmi2FreeInstance", Request::FreeInstance);
        }
    }

    /// An instance its FMU refused to instantiate: a host of its own ends as its pipes
    /// close, a shared one goes on for the others.
    pub(super) fn discard(self) {}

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

    /// Queues a request (of `call`) without waiting for its answer.
    fn send(&mut self, call: &'static str, request: &Request) -> bool {
        let sent = self.host.lock().send(self.number, call, request);
        sent.map_err(|ended| self.lost(&ended)).is_ok()
    }

    /// The next reply, after flushing what is queued; `None` when the host died or timed
    /// out (then logged as fmi2Fatal and the instance is dead).
    fn receive(&mut self, call: &'static str) -> Option<Reply> {
        let received = self.host.lock().receive(self.number, call);
        match received {
            Ok(mut reply) => {
                for (status, category, message) in &reply.logs {
                    self.log(*status, category, message);
                }
                if let Some((status, set)) = reply.set.take() {
                    if status >= ERROR && self.failed.is_none() {
                        self.failed = Some((set, status));
                    }
                }
                Some(reply)
            }
            Err(ended) => {
                self.lost(&ended);
                None
            }
        }
    }

    /// The host answers no more: said as fmi2Fatal, by the instance whose call it ended
    /// in, or by another as the host it shared with that one.
    fn lost(&mut self, ended: &Ended) {
        self.dead = true;
        let message = if ended.owner == self.number {
            ended.message(None)
        } else {
            ended.message(Some(self.host.lock().name(ended.owner)))
        };
        self.log(FATAL, "logStatusFatal", &message);
    }

    /// Reads the queued replies up to (not including) the answer to `request`, and that
    /// answer when it was predicted.
    fn settle(
        &mut self,
        call: &'static str,
        request: Option<&Request>,
    ) -> Result<Option<Reply>, ()> {
        while let Some(predicted) = self.pending.pop_front() {
            let reply = self.receive(call).ok_or(())?;
            if request.is_some_and(|r| *r == predicted) {
                return Ok(Some(reply));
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
                if !self.send(call, &request) {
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

    /// A set: sent now, answered in the next reply.
    pub(super) fn set(&mut self, call: &'static str, request: Request) -> Status {
        self.land();
        if self.dead {
            return FATAL;
        }
        self.recording = false;
        if !self.send(call, &request) {
            return FATAL;
        }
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
        const CALL: &str = "fmi2DoStep";
        let sent = self.send(CALL, &Request::DoStep { t, h })
            && predictions.iter().all(|p| self.send(CALL, p));
        if !sent {
            return false;
        }
        let flushed = self.host.lock().step_queued(self.number);
        if let Err(ended) = flushed {
            self.lost(&ended);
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
        self.pending.extend(predictions);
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
}
