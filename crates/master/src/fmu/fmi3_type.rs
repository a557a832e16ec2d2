//! FMI 3.0's variable types and how the master carries each.

use super::model_description::VariableType;
use crate::xml::Problem;

fn problem(reason: String) -> Problem {
    Problem { at: None, reason }
}

/// The exact FMI 3.0 type of a variable: which `fmi3Get*`/`fmi3Set*` reaches it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fmi3Type {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    /// Values are fmi3Int64, set and got with `fmi3SetInt64`/`fmi3GetInt64`.
    Enumeration,
}

impl Fmi3Type {
    pub fn name(self) -> &'static str {
        use Fmi3Type::*;
        match self {
            Float32 => "Float32",
            Float64 => "Float64",
            Int8 => "Int8",
            UInt8 => "UInt8",
            Int16 => "Int16",
            UInt16 => "UInt16",
            Int32 => "Int32",
            UInt32 => "UInt32",
            Int64 => "Int64",
            UInt64 => "UInt64",
            Boolean => "Boolean",
            String => "String",
            Binary => "Binary",
            Enumeration => "Enumeration",
        }
    }

    /// The master's type for it (the bank its values travel in).
    pub fn base(self) -> VariableType {
        use Fmi3Type::*;
        match self {
            Float32 | Float64 => VariableType::Real,
            Int8 | UInt8 | Int16 | UInt16 | Int32 | UInt32 | Int64 | UInt64 => {
                VariableType::Integer
            }
            Boolean => VariableType::Boolean,
            String => VariableType::String,
            Binary => VariableType::Binary,
            Enumeration => VariableType::Enumeration,
        }
    }

    /// The range of an integer type, as i64/u64 bounds in i128.
    pub(super) fn integer_range(self) -> Option<(i128, i128)> {
        use Fmi3Type::*;
        Some(match self {
            Int8 => (i8::MIN.into(), i8::MAX.into()),
            UInt8 => (0, u8::MAX.into()),
            Int16 => (i16::MIN.into(), i16::MAX.into()),
            UInt16 => (0, u16::MAX.into()),
            Int32 => (i32::MIN.into(), i32::MAX.into()),
            UInt32 => (0, u32::MAX.into()),
            Int64 | Enumeration => (i64::MIN.into(), i64::MAX.into()),
            UInt64 => (0, u64::MAX.into()),
            _ => return None,
        })
    }
}

/// An integer bound or start in the master's 32-bit Integer, `None` when it lies outside
/// (a bound then does not limit any value the master can carry); `Err` when the text is
/// no value of the variable's type.
pub(super) fn integer(
    text: &Option<String>,
    t: Fmi3Type,
    what: &str,
) -> Result<Option<i32>, Problem> {
    let Some(text) = text else { return Ok(None) };
    let (lo, hi) = t.integer_range().expect("an integer type");
    match text.trim().parse::<i128>() {
        Ok(n) if n >= lo && n <= hi => Ok(i32::try_from(n).ok()),
        _ => Err(problem(format!("{what}: {text:?} is not a {}", t.name()))),
    }
}

pub(super) fn float(
    text: &Option<String>,
    t: Fmi3Type,
    what: &str,
) -> Result<Option<f64>, Problem> {
    let Some(text) = text else { return Ok(None) };
    let parsed = match t {
        Fmi3Type::Float32 => text.trim().parse::<f32>().map(f64::from),
        _ => text.trim().parse::<f64>(),
    };
    parsed
        .map(Some)
        .map_err(|_| problem(format!("{what}: {text:?} is not a {}", t.name())))
}

/// Bytes from hexadecimal digits, two a byte (xs:hexBinary, as FMI 3.0 writes a Binary
/// start value and as `--param` takes one).
pub fn hex_bytes(text: &str) -> Option<Vec<u8>> {
    let t = text.trim();
    if !t.len().is_multiple_of(2) || !t.is_ascii() {
        return None;
    }
    (0..t.len())
        .step_by(2)
        .map(|k| u8::from_str_radix(&t[k..k + 2], 16).ok())
        .collect()
}
