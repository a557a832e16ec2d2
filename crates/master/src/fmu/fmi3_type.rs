//! FMI 3.0's variable types and how the master carries each.

use super::model_description::VariableType;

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
