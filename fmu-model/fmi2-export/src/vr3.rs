//! FMI 3.0 value references.
//!
//! FMI 2.0 numbers variables per base type (our declarations: `Variable::vr`, dense
//! `0..n` within each [`Store`]), so Real 3 and Integer 3 are different variables. FMI 3.0
//! value references are unique across all types (§2.4.7.1), and the independent variable
//! `time` needs one of its own. The FMI 3.0 reference of a variable is therefore its
//! store's offset plus its FMI 2.0 reference:
//!
//! | FMI 3.0 reference | variable |
//! |---|---|
//! | 0 | `time` (Float64, causality independent) |
//! | 1000 + vr | Real `vr` → Float64 |
//! | 2000 + vr | Integer `vr` (Integer, choice, enumeration) → Int32 |
//! | 3000 + vr | Boolean `vr` |
//! | 4000 + vr | String `vr` |
//!
//! so `1007` reads as "Real 7" in a log. The modelDescription ([`crate::fmi3_description`])
//! and the dispatch of `fmi3Get*`/`fmi3Set*` ([`crate::fmi3_ffi`]) both go through
//! [`encode`] and [`decode`]; [`crate::check_declarations`] holds every store under
//! [`STRIDE`] variables.

use crate::variable::Store;

/// The FMI 3.0 reference of `time`.
pub const TIME: u32 = 0;
/// Each store's block of references; a model has fewer variables of one type than this.
pub const STRIDE: u32 = 1000;

/// What an FMI 3.0 value reference names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Vr3 {
    Time,
    Variable(Store, u32),
}

const fn offset(store: Store) -> u32 {
    match store {
        Store::Real => STRIDE,
        Store::Integer => 2 * STRIDE,
        Store::Boolean => 3 * STRIDE,
        Store::String => 4 * STRIDE,
    }
}

/// The FMI 3.0 value reference of the variable with FMI 2.0 reference `vr` in `store`.
pub const fn encode(store: Store, vr: u32) -> u32 {
    offset(store) + vr
}

/// What `vr3` names, or None for a reference in no block (it may still be unknown to the
/// model: the instance's lookup says so).
pub fn decode(vr3: u32) -> Option<Vr3> {
    if vr3 == TIME {
        return Some(Vr3::Time);
    }
    let store = match vr3 / STRIDE {
        1 => Store::Real,
        2 => Store::Integer,
        3 => Store::Boolean,
        4 => Store::String,
        _ => return None,
    };
    Some(Vr3::Variable(store, vr3 % STRIDE))
}

/// The FMI 3.0 type name of a store's variables.
pub const fn type_name(store: Store) -> &'static str {
    match store {
        Store::Real => "Float64",
        Store::Integer => "Int32",
        Store::Boolean => "Boolean",
        Store::String => "String",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_and_decode_are_inverse_and_time_is_apart() {
        for store in [Store::Real, Store::Integer, Store::Boolean, Store::String] {
            for vr in [0, 1, 17, STRIDE - 1] {
                let vr3 = encode(store, vr);
                assert_ne!(vr3, TIME);
                assert_eq!(decode(vr3), Some(Vr3::Variable(store, vr)));
            }
        }
        assert_eq!(decode(TIME), Some(Vr3::Time));
        assert_eq!(encode(Store::Real, 7), 1007);
        assert_eq!(decode(1), None);
        assert_eq!(decode(999), None);
        assert_eq!(decode(5000), None);
        assert_eq!(decode(u32::MAX), None);
    }
}
