//! The isolation protocol's frames (`--isolate`): the input is the byte stream a master
//! writes to an `fmu-host`, served in this process by the host's own loop with the
//! TrackedRobot FMU (its symbols defined here by `export_fmu!`). Whatever the stream
//! (cut frames, lengths that lie, requests in any order, values of any kind), the host
//! answers each request it reads with one frame the master can read, whose status is
//! fmi2's or -1 (instantiation refused), and ends with exit code 0 or 1.
#![no_main]

use std::sync::Arc;

use cosim_master::fmi2::{isolated, Binary};

fmi2_export::export_fmu!(robot_models::TrackedRobot);

/// Stands for the model's GUID in the seeds (fuzz/make_seeds.py), which would otherwise
/// go stale whenever the model's declarations change it: same length, so every frame
/// length stays right.
const GUID_PLACEHOLDER: &[u8] = b"{00000000-0000-0000-0000-000000000000}";

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let guid = fmi2_export::guid::<robot_models::TrackedRobot>();
    let mut stream = data.to_vec();
    if guid.len() == GUID_PLACEHOLDER.len() {
        let mut at = 0;
        while let Some(i) = stream[at..]
            .windows(GUID_PLACEHOLDER.len())
            .position(|w| w == GUID_PLACEHOLDER)
        {
            stream[at + i..at + i + guid.len()].copy_from_slice(guid.as_bytes());
            at += i + guid.len();
        }
    }
    // A binary of its own for each input, as each host process has: a fatal status
    // marks the binary.
    let functions = tunnel_cosim_fuzz::calls::fmi2_functions::<robot_models::TrackedRobot>();
    let (code, replies) = isolated::serve_bytes(Arc::new(Binary::linked(functions)), &stream);
    assert!(code == 0 || code == 1, "the host ended with {code}");
    for reply in replies {
        match reply {
            Ok(status) => assert!((-1..=4).contains(&status), "a reply of status {status}"),
            Err(e) => panic!("a reply the master cannot read: {e}"),
        }
    }
});
