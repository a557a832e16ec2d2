//! The shared-memory transport of an isolated FMU (Linux): one region per host process,
//! an anonymous memory file (`memfd_create`, so nothing is ever written to a folder) that
//! the master maps and hands to the host as an inherited descriptor, holding two byte rings,
//! the master's requests and the host's replies. The frames are the pipes' frames (a
//! length and postcard); only the bytes' way changes: when both sides are awake a call
//! costs two cache-line hand-overs instead of two pipe writes and two process wake-ups.
//!
//! Each ring has one writer and one reader. The writer copies bytes in and publishes its
//! count of bytes written; the reader copies them out and publishes its count read. A side
//! that has to wait (an empty ring for the reader, a full one for the writer) spins and
//! yields a while (see [`MOST_PATIENCE`]), then raises its `asleep` flag and sleeps in
//! poll on its doorbell, the host's stdin or stdout pipe, into which the other side writes
//! one byte only when it sees the flag ([`Doorbells`]). A closed pipe, or (for the master)
//! the host's pidfd, is the other side gone; the master's sleeps end at the call timeout. A
//! crash, `exit()` or hang of the FMU is noticed as over the pipes alone.
//!
//! Neither side trusts what the other wrote into the region: each keeps its own count and
//! checks the other's (a count that claims more than the ring holds is an error), and every
//! copy stays within the ring's data whatever the counts say. A frame of any size streams
//! through the ring in pieces, as through a pipe.

use std::fs::File;
use std::io::{self, Read, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering::Acquire, Ordering::Relaxed};
use std::sync::atomic::{Ordering::Release, Ordering::SeqCst};
use std::sync::Arc;
use std::time::{Duration, Instant};

use memmap2::MmapMut;

/// Bytes of each ring's data (a power of two, so a count's wrap-around at 2^32 keeps the
/// offsets right); a larger frame passes in pieces.
const RING_BYTES: usize = 1 << 18;
/// One ring in the region: its header (each side's count on its own cache line) and data.
const RING_SPAN: usize = std::mem::size_of::<RingHeader>() + RING_BYTES;
/// The whole region: the requests' ring, then the replies', then the host's progress.
pub(super) const REGION_BYTES: usize = 2 * RING_SPAN + std::mem::size_of::<Progress>();

/// How many requests the host has begun, on a cache line of its own that only the host
/// writes (a store per request that costs no hand-over) and the master reads only once the
/// host has ended: which call it ended in, though the replies before it were never sent.
#[repr(C, align(64))]
struct Progress {
    begun: AtomicU32,
    _line: [u8; 60],
}

/// The longest a waiting side spins (`spin_loop`) and then yields its core
/// (`sched_yield`) before it sleeps: its patience, which doubles after a wait that ended
/// in time and halves after one that did not, down to [`LEAST_PATIENCE`]. On idle cores
/// the two sides then meet without a wake-up, which on this project's VM costs 20-30 µs
/// (a halted virtual core); on cores shared with other work a wait that does not end in
/// time costs at most the least patience before it sleeps. (Measured on keypoints, 300 s
/// at 10 ms, `--isolate=together`: 0.54 s idle against 1.04 s when a wait stopped
/// spinning altogether after two misses and never spun right after a wake-up.)
const MOST_PATIENCE: Duration = Duration::from_micros(50);
const LEAST_PATIENCE: Duration = Duration::from_micros(5);
/// The spinning part of a wait; the rest of its patience yields.
const MOST_SPIN: Duration = Duration::from_micros(10);
/// The longest a sleep of the master lasts before it asks whether the host has ended,
/// where the kernel cannot tell it (no pidfd).
const SLEEP_SLICE: Duration = Duration::from_millis(20);

/// A ring's shared counters. `written` is the writer's count of bytes written and the
/// reader's futex word; `read` the reader's count and the writer's futex word; each
/// `*_asleep` says its side sleeps (or is about to) on the other word.
#[repr(C, align(64))]
struct RingHeader {
    written: AtomicU32,
    reader_asleep: AtomicU32,
    _line: [u8; 56],
    read: AtomicU32,
    writer_asleep: AtomicU32,
    _line2: [u8; 56],
}

/// A mapped region, kept alive by every ring end made from it.
pub(super) struct Region {
    map: MmapMut,
}

impl Region {
    /// The header and data of ring `index` (0: requests, 1: replies).
    fn ring(&self, index: usize) -> (&RingHeader, *mut u8) {
        assert!(index < 2 && self.map.len() >= REGION_BYTES);
        let base = self.map.as_ptr() as *mut u8;
        // SAFETY: the mapping is REGION_BYTES long (asserted), page-aligned, so the header
        // at index * RING_SPAN is in bounds and 64-byte aligned (RING_SPAN is a multiple of
        // 64). RingHeader is atomics and padding, valid for any bytes (a fresh memfd is
        // zeros; the peer may write anything), and atomics may be shared with another
        // process. It lives as long as `self`, which the returned borrow is tied to.
        let header = unsafe { &*(base.add(index * RING_SPAN) as *const RingHeader) };
        // SAFETY: in bounds as above: the data follows its header inside the mapping.
        let data = unsafe { base.add(index * RING_SPAN + std::mem::size_of::<RingHeader>()) };
        (header, data)
    }

    fn progress(&self) -> &AtomicU32 {
        assert!(self.map.len() >= REGION_BYTES);
        // SAFETY: in bounds (asserted) and 64-byte aligned (2 * RING_SPAN is a multiple of
        // 64, the mapping page-aligned); an AtomicU32 is valid for any bytes and may be
        // shared with another process; the borrow is tied to `self`, which keeps the
        // mapping.
        unsafe { &*(self.map.as_ptr().add(2 * RING_SPAN) as *const AtomicU32) }
    }
}

/// The host's count of requests begun ([`Progress`]): the host counts, the master reads.
pub(super) struct Begun(Arc<Region>);

impl Begun {
    pub(super) fn new(region: &Arc<Region>) -> Begun {
        Begun(region.clone())
    }

    /// The host begins a request.
    pub(super) fn begin(&self) {
        let begun = self.0.progress();
        begun.store(begun.load(Relaxed).wrapping_add(1), Release);
    }

    /// The host's count (what it wrote: the master trusts it no further than to pick a
    /// name for a message).
    pub(super) fn count(&self) -> u32 {
        self.0.progress().load(Acquire)
    }
}

/// How the two sides wake each other, and learn the other is gone: the host's stdin and
/// stdout pipes, which carry the frames without shared memory and here one byte, written
/// only when the other side said it sleeps. A pipe's wake-up is a synchronous one (the
/// woken process may take the waker's core as it waits in turn): on this project's VM a
/// round trip costs half what a futex wake-up's does. A pipe's end closing is the other
/// side gone, and the master asks the kernel besides (a process the FMU forked could hold
/// the host's end open).
pub(super) struct Doorbells {
    /// The other side's bytes arrive here (the master: the host's stdout; the host: stdin).
    incoming: OwnedFd,
    /// Our bytes for the other side, non-blocking: a full pipe already holds a wake-up.
    outgoing: OwnedFd,
    /// The host process, on the master's side: gone once it has ended (not reaped here,
    /// so the master still reads its exit status).
    host: Option<libc::pid_t>,
    /// A descriptor readable once the host has ended (pidfd_open, Linux 5.3): a sleep
    /// waits on it beside `incoming`, so it needs no timer to notice a host that died
    /// while a process it forked holds its pipes. Without one (an older kernel) sleeps
    /// last at most [`SLEEP_SLICE`] and then ask.
    host_exit: Option<OwnedFd>,
    /// Whether this side rang since it last waited: the other side was asleep and is
    /// waking up, perhaps onto this very core, where a spin would only keep it waiting.
    rang: AtomicBool,
}

impl Doorbells {
    pub(super) fn new(
        incoming: OwnedFd,
        outgoing: OwnedFd,
        host: Option<libc::pid_t>,
    ) -> io::Result<Arc<Doorbells>> {
        let fd = outgoing.as_raw_fd();
        // SAFETY: fcntl on a descriptor we own, reading then setting its status flags; it
        // touches no memory of ours, and a failure is checked.
        let ok = unsafe {
            let flags = libc::fcntl(fd, libc::F_GETFL);
            flags >= 0 && libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK) >= 0
        };
        if !ok {
            return Err(io::Error::last_os_error());
        }
        let host_exit = host.and_then(|pid| {
            // SAFETY: pidfd_open takes a pid and flags and returns a new descriptor or -1
            // (checked); it touches no memory of ours. The pid is our unreaped child's, so
            // it cannot name another process.
            let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, pid, 0) };
            // SAFETY: a descriptor pidfd_open just returned, owned by nothing else.
            (fd >= 0).then(|| unsafe { OwnedFd::from_raw_fd(fd as RawFd) })
        });
        Ok(Arc::new(Doorbells {
            incoming,
            outgoing,
            host,
            host_exit,
            rang: false.into(),
        }))
    }

    fn ring(&self) {
        self.rang.store(true, Relaxed);
        // SAFETY: writes one byte from a live stack array into a descriptor we own. It
        // does not block (O_NONBLOCK); a full pipe (EAGAIN: a wake-up is pending anyway)
        // or a closed one (EPIPE, SIGPIPE being ignored by Rust and Python programs: the
        // next wait notices the other side gone) is fine to ignore.
        unsafe { libc::write(self.outgoing.as_raw_fd(), [1u8].as_ptr().cast(), 1) };
    }

    /// Sleeps until a wake-up arrives, the other side ends or `limit` has passed (`None`:
    /// no limit); false when the other side's end has closed or the host has ended.
    ///
    /// A sleep with a limit arms a timer, which on this VM costs about as much as the
    /// wake-up itself: without a call timeout (and with a pidfd) there is none.
    fn sleep(&self, limit: Option<Duration>) -> bool {
        let (limit, polled) = match (&self.host_exit, self.host) {
            (None, Some(_)) => (Some(limit.map_or(SLEEP_SLICE, |l| l.min(SLEEP_SLICE))), 1),
            (Some(_), _) => (limit, 2),
            (None, None) => (limit, 1),
        };
        let watch = |fd: Option<&OwnedFd>| libc::pollfd {
            fd: fd.map_or(-1, |fd| fd.as_raw_fd()),
            events: libc::POLLIN,
            revents: 0,
        };
        let mut polls = [watch(Some(&self.incoming)), watch(self.host_exit.as_ref())];
        let ms = limit.map_or(-1, |l| {
            l.as_millis().clamp(1, i32::MAX as u128) as libc::c_int
        });
        // SAFETY: `polls` is an initialised array of two pollfds on the stack, of which
        // the first `polled` (at most 2) are passed; poll only writes their revents. The
        // descriptors are ours and open.
        if unsafe { libc::poll(polls.as_mut_ptr(), polled as libc::nfds_t, ms) } <= 0 {
            return true; // the time is up, or a signal: the caller looks again
        }
        if polls[1].revents != 0 {
            return false; // the host has ended
        }
        if polls[0].revents & libc::POLLIN == 0 {
            return false; // POLLHUP or POLLERR alone
        }
        let mut bytes = [0u8; 64];
        // SAFETY: reads at most 64 bytes into the live stack array of that size, from our
        // descriptor that poll found readable, so the read does not block.
        let n = unsafe { libc::read(polls[0].fd, bytes.as_mut_ptr().cast(), bytes.len()) };
        n != 0 // 0: the end of the pipe; -1 (EINTR) looks again
    }

    /// Whether the host process has ended (the master's side only).
    fn host_ended(&self) -> bool {
        let Some(pid) = self.host else { return false };
        // SAFETY: a zeroed siginfo_t is a valid value, and waitid writes only into it.
        let mut info: libc::siginfo_t = unsafe { std::mem::zeroed() };
        let flags = libc::WEXITED | libc::WNOHANG | libc::WNOWAIT;
        // SAFETY: `info` is a writable siginfo_t on the stack; WNOWAIT leaves the child to
        // be reaped by its Child's wait.
        let r = unsafe { libc::waitid(libc::P_PID, pid as libc::id_t, &mut info, flags) };
        // SAFETY: waitid filled `info` (or left it zeroed); si_pid reads its field.
        r != 0 || unsafe { info.si_pid() } != 0
    }
}

/// One end of one ring: the reader (requests in the host, replies in the master) or the
/// writer.
pub(super) struct RingEnd {
    region: Arc<Region>,
    index: usize,
    /// This side's own count (bytes read or written), the one it trusts.
    count: u32,
    bells: Arc<Doorbells>,
    /// The longest one wait may take (the call timeout, master side only).
    timeout: Option<Duration>,
    /// How long this side spins and yields before it sleeps ([`MOST_PATIENCE`]).
    patience: Duration,
}

impl RingEnd {
    pub(super) fn new(
        region: &Arc<Region>,
        index: usize,
        bells: &Arc<Doorbells>,
        timeout: Option<Duration>,
    ) -> RingEnd {
        RingEnd {
            region: region.clone(),
            index,
            count: 0,
            bells: bells.clone(),
            timeout,
            patience: MOST_PATIENCE,
        }
    }

    /// Waits until `ready` is true of the other side's count (read from `word`: the ring's
    /// `written` for a reader, `read` for a writer), spinning, yielding, then sleeping with
    /// `asleep` raised; the count.
    fn wait(
        &mut self,
        word: &AtomicU32,
        asleep: &AtomicU32,
        ready: impl Fn(u32) -> bool,
    ) -> io::Result<u32> {
        let seen = word.load(SeqCst);
        if ready(seen) {
            return Ok(seen);
        }
        let start = Instant::now();
        // Right after this side woke the other, it waits by yielding its core, not by
        // spinning: the other may be waking onto this very core (a pipe's wake-up is a
        // synchronous one), where a yield hands it over at once and a spin would hold it;
        // on another core a yield returns at once and is just a slower spin.
        let yield_only = self.bells.rang.swap(false, Relaxed);
        let patience = self.patience;
        let mut polls = 0u32;
        loop {
            let seen = word.load(SeqCst);
            if ready(seen) {
                self.patience = (patience * 2).min(MOST_PATIENCE);
                return Ok(seen);
            }
            // The clock is read every 64 looks while spinning.
            polls = polls.wrapping_add(1);
            let waited = if yield_only || polls.is_multiple_of(64) {
                start.elapsed()
            } else {
                Duration::ZERO
            };
            if !yield_only && waited < patience.min(MOST_SPIN) {
                std::hint::spin_loop();
            } else if waited < patience {
                std::thread::yield_now();
            } else {
                self.patience = (patience / 2).max(LEAST_PATIENCE);
                break;
            }
        }
        let deadline = self.timeout.map(|t| start + t);
        loop {
            asleep.store(1, SeqCst);
            // Raised before this look: a writer that moved on after it sees the flag
            // (both are SeqCst) and rings; one that moved before, we see here.
            let seen = word.load(SeqCst);
            if ready(seen) {
                asleep.store(0, SeqCst);
                return Ok(seen);
            }
            let left = deadline.map(|d| d.saturating_duration_since(Instant::now()));
            let open = self.bells.sleep(left);
            asleep.store(0, SeqCst);
            let seen = word.load(SeqCst);
            if ready(seen) {
                return Ok(seen);
            }
            if !open || self.bells.host_ended() {
                return Err(io::Error::new(
                    io::ErrorKind::BrokenPipe,
                    "the other side of the shared memory ended",
                ));
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return Err(io::ErrorKind::TimedOut.into());
            }
        }
    }
}

fn corrupt(what: &str) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, what.to_owned())
}

impl Read for RingEnd {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        let region = self.region.clone();
        let (header, data) = region.ring(self.index);
        let count = self.count;
        let written = self.wait(&header.written, &header.reader_asleep, |w| w != count)?;
        let available = written.wrapping_sub(count) as usize;
        if available > RING_BYTES {
            return Err(corrupt("the writer's count runs past the ring"));
        }
        let n = available.min(buf.len());
        let start = count as usize % RING_BYTES;
        let first = n.min(RING_BYTES - start);
        // SAFETY: `start + first <= RING_BYTES` and `n - first <= RING_BYTES`, so both
        // copies read inside the ring's data (Region::ring) into `buf`, which holds `n`
        // bytes; the regions cannot overlap (one is ours, one the mapping). The writer
        // wrote these bytes before it published `written` (SeqCst load above) and does not
        // touch them until we publish our count; a broken host that does write them only
        // changes what bytes we read, which the frame decoding checks.
        unsafe {
            std::ptr::copy_nonoverlapping(data.add(start), buf.as_mut_ptr(), first);
            std::ptr::copy_nonoverlapping(data, buf.as_mut_ptr().add(first), n - first);
        }
        self.count = count.wrapping_add(n as u32);
        header.read.store(self.count, SeqCst);
        if header.writer_asleep.load(SeqCst) != 0 {
            self.bells.ring();
        }
        Ok(n)
    }
}

impl Write for RingEnd {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        let region = self.region.clone();
        let (header, data) = region.ring(self.index);
        let count = self.count;
        // Full is exactly RING_BYTES unread; more is a lying count, reported below.
        let full = |read: u32| count.wrapping_sub(read) as usize == RING_BYTES;
        let read = self.wait(&header.read, &header.writer_asleep, |r| !full(r))?;
        let unread = count.wrapping_sub(read) as usize;
        if unread > RING_BYTES {
            return Err(corrupt("the reader's count runs ahead of what was written"));
        }
        let n = (RING_BYTES - unread).min(buf.len());
        let start = count as usize % RING_BYTES;
        let first = n.min(RING_BYTES - start);
        // SAFETY: as in read: both copies stay inside the ring's data and `buf`; the bytes
        // written are free (the reader has read past them) and the reader does not look
        // at them before we publish `written` below.
        unsafe {
            std::ptr::copy_nonoverlapping(buf.as_ptr(), data.add(start), first);
            std::ptr::copy_nonoverlapping(buf.as_ptr().add(first), data, n - first);
        }
        self.count = count.wrapping_add(n as u32);
        header.written.store(self.count, SeqCst);
        if header.reader_asleep.load(SeqCst) != 0 {
            self.bells.ring();
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// A new region for one host process: the memory file (kept open until the host has
/// inherited it) and the master's ends, its requests' writer and replies' reader.
pub(super) fn create() -> io::Result<(File, Arc<Region>)> {
    // SAFETY: the name is a NUL-terminated literal; memfd_create reads only it and
    // returns a new descriptor (or -1, checked), close-on-exec so that no other child
    // inherits it (the host's does, see `inheritable`).
    let fd = unsafe { libc::memfd_create(c"tunnel-cosim-fmu-host".as_ptr(), libc::MFD_CLOEXEC) };
    if fd < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `fd` was just opened and is owned by nothing else.
    let file = unsafe { File::from_raw_fd(fd) };
    file.set_len(REGION_BYTES as u64)?;
    let region = map(&file)?;
    Ok((file, region))
}

/// Maps the region of `file` (the master's memfd, or the host's inherited descriptor).
fn map(file: &File) -> io::Result<Arc<Region>> {
    if file.metadata()?.len() < REGION_BYTES as u64 {
        return Err(io::Error::other(
            "the shared memory is smaller than its rings",
        ));
    }
    // SAFETY: a shared mapping of a memory file only our two processes hold. Its bytes
    // change under us by the other process's hand, which is why nothing here ever forms a
    // reference to them other than the atomics of RingHeader, and copies the data with
    // raw pointers inside bounds (Region::ring, read, write).
    let map = unsafe {
        memmap2::MmapOptions::new()
            .len(REGION_BYTES)
            .map_mut(file)?
    };
    Ok(Arc::new(Region { map }))
}

/// The host's ends of the region inherited as descriptor `fd`: the requests' reader and
/// the replies' writer, woken through `bells`.
pub(super) fn host_ends(
    fd: RawFd,
    bells: &Arc<Doorbells>,
) -> io::Result<(RingEnd, RingEnd, Begun)> {
    if fd <= 2 {
        return Err(io::Error::other(format!(
            "{fd} is no shared-memory descriptor"
        )));
    }
    // SAFETY: the master passed its memfd as this descriptor number, inherited by this
    // process and used by nothing else here; the File owns and closes it (the mapping
    // stays).
    let file = unsafe { File::from_raw_fd(fd) };
    let region = map(&file)?;
    Ok((
        RingEnd::new(&region, 0, bells, None),
        RingEnd::new(&region, 1, bells, None),
        Begun::new(&region),
    ))
}

/// Lets the host process inherit `file` at its descriptor number: clears close-on-exec in
/// the child only (between fork and exec), so no other process ever gets it.
pub(super) fn inheritable(command: &mut std::process::Command, file: &File) {
    use std::os::unix::process::CommandExt;
    let fd = file.as_raw_fd();
    // SAFETY: the closure runs in the forked child before exec and only calls fcntl,
    // which is async-signal-safe and allocates nothing; `fd` is open there (the parent
    // keeps `file` open until spawn returns), and its number is the parent's, so none of
    // the child's own descriptors (0-2, the exec error pipe) is touched.
    unsafe {
        command.pre_exec(move || {
            if libc::fcntl(fd, libc::F_SETFD, 0) < 0 {
                return Err(io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

#[cfg(test)]
mod tests;
