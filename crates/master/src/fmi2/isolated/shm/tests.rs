use super::*;
use std::process::{Child, Command};

/// A pipe: (read end, write end).
fn pipe() -> (OwnedFd, OwnedFd) {
    let mut fds = [0; 2];
    // SAFETY: pipe writes two new descriptors into the array it is given (checked), which
    // the OwnedFds then own alone.
    unsafe {
        assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
        (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1]))
    }
}

/// Both sides' doorbells, as the master's and the host's: the master's for the host
/// process `host`.
fn doorbells(host: Option<libc::pid_t>) -> (Arc<Doorbells>, Arc<Doorbells>) {
    let (to_host_in, to_host_out) = pipe();
    let (to_master_in, to_master_out) = pipe();
    (
        Doorbells::new(to_master_in, to_host_out, host).unwrap(),
        Doorbells::new(to_host_in, to_master_out, None).unwrap(),
    )
}

/// A process standing for the host, alive for `seconds`.
fn host_living(seconds: &str) -> Child {
    Command::new("sleep").arg(seconds).spawn().expect("sleep")
}

fn end_host(mut child: Child) {
    child.kill().unwrap();
    child.wait().unwrap();
}

#[test]
fn a_frame_larger_than_the_ring_streams_through_whole() {
    let (_file, region) = create().unwrap();
    let child = host_living("30");
    let (master, host) = doorbells(Some(child.id() as libc::pid_t));
    let frame: Vec<u8> = (0..5 * RING_BYTES + 123)
        .map(|i| (i * 7 % 251) as u8)
        .collect();
    let mut writer = RingEnd::new(&region, 0, &master, None);
    let mut reader = RingEnd::new(&region, 0, &host, None);
    let sent = frame.clone();
    let sending = std::thread::spawn(move || {
        crate::fmi2::isolated::write_frame(&mut writer, &sent).unwrap();
    });
    let got = crate::fmi2::isolated::read_frame(&mut reader).unwrap();
    sending.join().unwrap();
    let got: Vec<u8> = postcard::from_bytes(&got).unwrap();
    assert_eq!(got, frame);
    end_host(child);
}

#[test]
fn bytes_arrive_in_order_across_the_wrap_with_both_sides_waiting() {
    let (_file, region) = create().unwrap();
    let child = host_living("30");
    let (master, host) = doorbells(Some(child.id() as libc::pid_t));
    let mut writer = RingEnd::new(&region, 1, &host, None);
    let mut reader = RingEnd::new(&region, 1, &master, Some(Duration::from_secs(20)));
    let total = 3 * RING_BYTES + 4567;
    let sending = std::thread::spawn(move || {
        // Odd-sized pieces, so writes straddle the ring's end.
        let bytes: Vec<u8> = (0..total).map(|i| (i % 253) as u8).collect();
        for piece in bytes.chunks(1009) {
            writer.write_all(piece).unwrap();
            std::thread::sleep(Duration::from_micros(50));
        }
    });
    let mut got = vec![0u8; total];
    reader.read_exact(&mut got).unwrap();
    sending.join().unwrap();
    assert!(got.iter().enumerate().all(|(i, &b)| b == (i % 253) as u8));
    end_host(child);
}

#[test]
fn a_host_that_ended_is_noticed_while_waiting_and_can_still_be_reaped() {
    let (_file, region) = create().unwrap();
    let mut child = Command::new("sh").args(["-c", "exit 7"]).spawn().unwrap();
    // The host's ends of the doorbells stay open (as when the FMU forked a process that
    // holds them): the master asks the kernel.
    let (master, _host) = doorbells(Some(child.id() as libc::pid_t));
    let mut reader = RingEnd::new(&region, 1, &master, None);
    let t0 = Instant::now();
    let e = reader
        .read(&mut [0u8; 16])
        .expect_err("nothing was written");
    assert_eq!(e.kind(), io::ErrorKind::BrokenPipe, "{e}");
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    // Not reaped by the wait: the master still reads how the host ended.
    assert_eq!(child.wait().unwrap().code(), Some(7));
}

#[test]
fn a_closed_doorbell_is_the_other_side_gone() {
    let (_file, region) = create().unwrap();
    let (master, host) = doorbells(None);
    let mut reader = RingEnd::new(&region, 0, &host, None);
    drop(master);
    let t0 = Instant::now();
    let e = reader
        .read(&mut [0u8; 16])
        .expect_err("nothing was written");
    assert_eq!(e.kind(), io::ErrorKind::BrokenPipe, "{e}");
    assert!(
        t0.elapsed() < SLEEP_SLICE,
        "noticed at once: {:?}",
        t0.elapsed()
    );
}

#[test]
fn a_wait_ends_at_the_call_timeout() {
    let (_file, region) = create().unwrap();
    let child = host_living("30");
    let (master, _host) = doorbells(Some(child.id() as libc::pid_t));
    let mut reader = RingEnd::new(&region, 1, &master, Some(Duration::from_millis(60)));
    let t0 = Instant::now();
    let e = reader
        .read(&mut [0u8; 16])
        .expect_err("nothing was written");
    let waited = t0.elapsed();
    assert_eq!(e.kind(), io::ErrorKind::TimedOut, "{e}");
    assert!(
        waited >= Duration::from_millis(60) && waited < Duration::from_secs(5),
        "{waited:?}"
    );
    end_host(child);
}

#[test]
fn counts_that_run_past_the_ring_are_refused_not_followed() {
    let (_file, region) = create().unwrap();
    let child = host_living("30");
    let (master, _host) = doorbells(Some(child.id() as libc::pid_t));
    let mut reader = RingEnd::new(&region, 1, &master, Some(Duration::from_secs(5)));
    let mut writer = RingEnd::new(&region, 0, &master, Some(Duration::from_secs(5)));
    // What an FMU writing over the host's memory could leave in the headers.
    let (replies, _) = region.ring(1);
    replies.written.store(RING_BYTES as u32 + 1, SeqCst);
    let mut buf = vec![0u8; 2 * RING_BYTES];
    let e = reader.read(&mut buf).expect_err("a lying count");
    assert_eq!(e.kind(), io::ErrorKind::InvalidData, "{e}");
    let (requests, _) = region.ring(0);
    requests.read.store(5, SeqCst);
    let e = writer.write(b"abc").expect_err("a lying count");
    assert_eq!(e.kind(), io::ErrorKind::InvalidData, "{e}");
    end_host(child);
}
