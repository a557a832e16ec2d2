//! FMU state, for both FMI versions: `fmi2GetFMUstate` / `fmi3GetFMUState` copy the
//! instance's data, serialization is a versioned byte format (magic, version, the GUID or
//! instantiationToken, then postcard), so a state restores into any instance created
//! with the same token and is refused by every other. The call names in messages and the
//! states each call is allowed in come from the instance's [`crate::rules`] table.

use std::ffi::{c_char, c_int, c_void};

use crate::ffi::{slice, slice_mut, with_instance, Status};
use crate::instance::{Instance, Snapshot};
use crate::model::Model;
use crate::rules::Call;

/// `fmi2FMUstate` / `fmi3FMUState`.
pub type FmuState = *mut c_void;
/// `fmi2Component` / `fmi3Instance`.
type Component = *mut c_void;

/// Boxed FMU state. `magic` comes first (repr(C)), at the same offset in the state of
/// every model and version of this layer, so a live state of ours made by another model
/// or for the other FMI version (an importer mixing up its pointers between FMUs of this
/// workspace loaded into one process) is refused before the snapshot is read as the wrong
/// type. It is a check of the importer's bookkeeping, no protection: a dangling, freed or
/// garbage pointer is read through to compare the magic, which is already undefined
/// behaviour, and a state of some other FMU's library need not even be 8 bytes long. The
/// importer's contract (a state pointer is one this FMU handed out and not freed) is what
/// makes reading it sound.
#[repr(C)]
struct StateBox<M> {
    magic: u64,
    snapshot: Snapshot<M>,
}

/// FNV-1a of the model identifier and the FMI version: tells our FMUs' states apart.
fn state_magic<M: Model>(inst: &Instance<M>) -> u64 {
    M::INFO
        .identifier
        .bytes()
        .chain(inst.rules.version.bytes())
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
        })
}

const SERIAL_MAGIC: &[u8; 8] = b"FNNFMUST";
/// 2: FnnPidController's network in fixed-size nalgebra matrices instead of vectors (issue
/// 23), so a version-1 state of it no longer reads.
const SERIAL_VERSION: u32 = 2;

/// The state behind `state`, checked to be one of this model and version.
///
/// # Safety
/// `state` is NULL or a live state that an instance of this layer handed out (the
/// importer's contract), of any model and version, not in use by another call and not
/// freed; its first 8 bytes are read before anything else.
unsafe fn state_ref<'a, M: Model>(
    inst: &Instance<M>,
    call: Call,
    state: FmuState,
) -> Result<&'a mut StateBox<M>, String> {
    let call = inst.name(call);
    if state.is_null() {
        return Err(format!("{call}: FMUstate is NULL"));
    }
    // SAFETY: by this function's contract `state` is a live, aligned StateBox of some
    // model of this layer, and every StateBox starts with its u64 magic (repr(C)), so the
    // first field can be read whatever the model; nothing else reads or writes it now.
    let magic = unsafe { (*(state as *const StateBox<M>)).magic };
    if magic != state_magic(inst) {
        return Err(format!(
            "{call}: FMUstate was not created by an FMI {} instance of {}",
            inst.rules.version,
            M::INFO.identifier
        ));
    }
    // SAFETY: the magic says this model and version made the box, so it is a
    // StateBox<M>; it stays valid and unaliased for the call (this function's contract).
    Ok(unsafe { &mut *(state as *mut StateBox<M>) })
}

/// # Safety
/// As [`with_instance`]; `state` points to NULL or to a state of this FMU.
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    // SAFETY: `c` as with_instance requires; `state` NULL (refused by slice_mut) or pointing
    // to the importer's FMUstate variable, which holds NULL or a live state of this FMU
    // (this function's contract, FMI's for fmi2GetFMUstate), so state_ref may read it.
    unsafe {
        with_instance::<M>(c, Call::GetFmuState, |inst| {
            inst.require(Call::GetFmuState)?;
            let slot = slice_mut(inst.name(Call::GetFmuState), "FMUstate", state, 1)?;
            if slot[0].is_null() {
                let boxed = Box::new(StateBox {
                    magic: state_magic(inst),
                    snapshot: inst.data.clone(),
                });
                slot[0] = Box::into_raw(boxed) as FmuState;
            } else {
                state_ref::<M>(inst, Call::GetFmuState, slot[0])?.snapshot = inst.data.clone();
            }
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// As [`with_instance`]; `state` is a state of this FMU.
pub unsafe fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> c_int {
    // SAFETY: `c` as with_instance requires; `state` NULL (refused by state_ref) or a live
    // state of this FMU: this function's contract, which is state_ref's.
    unsafe {
        with_instance::<M>(c, Call::SetFmuState, |inst| {
            inst.require(Call::SetFmuState)?;
            inst.data = state_ref::<M>(inst, Call::SetFmuState, state)?
                .snapshot
                .clone();
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// As [`with_instance`]; `state` points to NULL or to a state of this FMU.
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    // SAFETY: `c` as with_instance requires; `state` NULL or pointing to the importer's
    // FMUstate variable (aligned: slice_mut checks), which holds NULL or a live state of
    // this FMU (this function's contract). state_ref checks the magic of the box; a box it
    // accepts is a StateBox<M> that Box::into_raw made, freed here once, and the
    // importer's variable is set to NULL so it cannot be freed twice through it.
    unsafe {
        with_instance::<M>(c, Call::FreeFmuState, |inst| {
            if state.is_null() {
                return Ok(Status::Ok);
            }
            let slot = &mut slice_mut(inst.name(Call::FreeFmuState), "FMUstate", state, 1)?[0];
            if slot.is_null() {
                return Ok(Status::Ok);
            }
            state_ref::<M>(inst, Call::FreeFmuState, *slot)?;
            drop(Box::from_raw(*slot as *mut StateBox<M>));
            *slot = std::ptr::null_mut();
            Ok(Status::Ok)
        })
    }
}

/// Byte format: magic, format version (u32 LE), token (u32 LE length + UTF-8), then the
/// snapshot in postcard.
fn serialize_snapshot<M: Model>(
    inst: &Instance<M>,
    snapshot: &Snapshot<M>,
) -> Result<Vec<u8>, String> {
    let token = &inst.token;
    let mut bytes = Vec::with_capacity(256);
    bytes.extend_from_slice(SERIAL_MAGIC);
    bytes.extend_from_slice(&SERIAL_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(token.len() as u32).to_le_bytes());
    bytes.extend_from_slice(token.as_bytes());
    let body = postcard::to_allocvec(snapshot)
        .map_err(|e| format!("serializing the FMU state failed: {e}"))?;
    bytes.extend_from_slice(&body);
    Ok(bytes)
}

fn deserialize_snapshot<M: Model>(inst: &Instance<M>, bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let call = inst.name(Call::DeserializeFmuState);
    let rest = bytes.strip_prefix(SERIAL_MAGIC.as_slice()).ok_or_else(|| {
        format!("{call}: the bytes are not a serialized FMU state of ours (bad magic)")
    })?;
    let word = |b: &[u8]| {
        b.get(..4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
    };
    let version = word(rest).ok_or_else(|| format!("{call}: truncated header"))?;
    if version != SERIAL_VERSION {
        return Err(format!(
            "{call}: state format version {version}, this binary reads version {SERIAL_VERSION}"
        ));
    }
    let len = word(&rest[4..]).ok_or_else(|| format!("{call}: truncated header"))? as usize;
    let token = rest
        .get(8..8 + len)
        .ok_or_else(|| format!("{call}: truncated header"))?;
    if token != inst.token.as_bytes() {
        return Err(format!(
            "{call}: the state belongs to {}, this FMU is {} (FMI {})",
            String::from_utf8_lossy(token),
            inst.token,
            inst.rules.version
        ));
    }
    let snapshot: Snapshot<M> = postcard::from_bytes(&rest[8 + len..])
        .map_err(|e| format!("{call}: corrupt state: {e}"))?;
    if !shape_matches::<M>(&snapshot) {
        return Err(format!(
            "{call}: the state's variable counts do not match {}",
            M::INFO.identifier
        ));
    }
    Ok(snapshot)
}

fn shape_matches<M: Model>(s: &Snapshot<M>) -> bool {
    let fresh = crate::model::Values::from_start(M::VARIABLES);
    s.values.real.len() == fresh.real.len()
        && s.values.integer.len() == fresh.integer.len()
        && s.values.boolean.len() == fresh.boolean.len()
        && s.values.string.len() == fresh.string.len()
}

/// # Safety
/// As [`with_instance`]; `size` points to one element.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `size` NULL (refused by slice_mut) or one
    // writable element; `state` NULL (refused by state_ref) or a live state of this FMU:
    // this function's contract.
    unsafe {
        with_instance::<M>(c, Call::SerializedFmuStateSize, |inst| {
            let call = inst.name(Call::SerializedFmuStateSize);
            let out = slice_mut(call, "size", size, 1)?;
            let boxed = state_ref::<M>(inst, Call::SerializedFmuStateSize, state)?;
            out[0] = serialize_snapshot(inst, &boxed.snapshot)?.len();
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// As [`with_instance`]; `bytes` holds `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `state` NULL (refused by state_ref) or a live
    // state of this FMU; `bytes` has room for `size` bytes (slice_mut refuses NULL): this
    // function's contract.
    unsafe {
        with_instance::<M>(c, Call::SerializeFmuState, |inst| {
            let call = inst.name(Call::SerializeFmuState);
            let boxed = state_ref::<M>(inst, Call::SerializeFmuState, state)?;
            let data = serialize_snapshot(inst, &boxed.snapshot)?;
            if data.len() != size {
                let size_call = inst.name(Call::SerializedFmuStateSize);
                return Err(format!(
                    "{call}: size {size} given, the state needs {} bytes ({size_call})",
                    data.len()
                ));
            }
            let out = slice_mut(call, "serializedState", bytes as *mut u8, size)?;
            out.copy_from_slice(&data);
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// As [`with_instance`]; `bytes` holds `size` bytes, `state` points to one element.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut FmuState,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `bytes` holds `size` readable bytes and
    // `state` is one writable FMUstate variable (this function's contract); slice and
    // slice_mut refuse NULL. The new box is the importer's until fmi2FreeFMUstate.
    unsafe {
        with_instance::<M>(c, Call::DeserializeFmuState, |inst| {
            let call = inst.name(Call::DeserializeFmuState);
            let data = slice(call, "serializedState", bytes as *const u8, size)?;
            let slot = slice_mut(call, "FMUstate", state, 1)?;
            let snapshot = deserialize_snapshot::<M>(inst, data)?;
            slot[0] = Box::into_raw(Box::new(StateBox {
                magic: state_magic(inst),
                snapshot,
            })) as FmuState;
            Ok(Status::Ok)
        })
    }
}
