//! The master's Integer bank (i32, SSP 1.0's Integer) over FMI 3.0's sized integers and
//! Enumeration (Int64): each read in its own type and narrowed with a range check, each
//! set after one (a value the variable's type cannot hold is refused, never wrapped).

use super::Instance;
use crate::fmu::Fmi3Type;
use crate::Error;

/// For each integer type: its getter and setter name and function, and its Rust type.
macro_rules! by_type {
    ($t:expr, $on:ident) => {
        match $t {
            Fmi3Type::Int8 => $on!(i8, "fmi3GetInt8", get_int8, "fmi3SetInt8", set_int8),
            Fmi3Type::UInt8 => $on!(u8, "fmi3GetUInt8", get_uint8, "fmi3SetUInt8", set_uint8),
            Fmi3Type::Int16 => $on!(i16, "fmi3GetInt16", get_int16, "fmi3SetInt16", set_int16),
            Fmi3Type::UInt16 => {
                $on!(
                    u16,
                    "fmi3GetUInt16",
                    get_uint16,
                    "fmi3SetUInt16",
                    set_uint16
                )
            }
            Fmi3Type::Int32 => $on!(i32, "fmi3GetInt32", get_int32, "fmi3SetInt32", set_int32),
            Fmi3Type::UInt32 => {
                $on!(
                    u32,
                    "fmi3GetUInt32",
                    get_uint32,
                    "fmi3SetUInt32",
                    set_uint32
                )
            }
            Fmi3Type::Int64 | Fmi3Type::Enumeration => {
                $on!(i64, "fmi3GetInt64", get_int64, "fmi3SetInt64", set_int64)
            }
            Fmi3Type::UInt64 => {
                $on!(
                    u64,
                    "fmi3GetUInt64",
                    get_uint64,
                    "fmi3SetUInt64",
                    set_uint64
                )
            }
            other => None.ok_or(other),
        }
    };
}

impl Instance {
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Error> {
        for (t, vr, at) in self.groups(vrs)? {
            macro_rules! get {
                ($rust:ty, $get:literal, $gf:ident, $set:literal, $sf:ident) => {
                    Ok(self
                        .get_typed::<$rust>($get, |f| f.$gf, &vr)?
                        .into_iter()
                        .map(|v| v as i128)
                        .collect::<Vec<i128>>())
                };
            }
            let values: Vec<i128> =
                by_type!(t, get).map_err(|t| self.not_in_bank(vr[0], t, "Integer"))?;
            for ((&k, v), &r) in at.iter().zip(values).zip(&vr) {
                out[k] = i32::try_from(v).map_err(|_| self.out_of_range(r, v))?;
            }
        }
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        for (t, vr, at) in self.groups(vrs)? {
            macro_rules! set {
                ($rust:ty, $get:literal, $gf:ident, $set:literal, $sf:ident) => {{
                    let mut typed: Vec<$rust> = Vec::with_capacity(at.len());
                    for (&k, &r) in at.iter().zip(&vr) {
                        typed.push(
                            <$rust>::try_from(values[k])
                                .map_err(|_| self.refused_value(r, t, values[k]))?,
                        );
                    }
                    Ok(self.set_typed::<$rust>($set, |f| f.$sf, &vr, &typed)?)
                }};
            }
            by_type!(t, set).map_err(|t| self.not_in_bank(vr[0], t, "Integer"))?;
        }
        Ok(())
    }

    fn refused_value(&self, vr: u32, t: Fmi3Type, value: i32) -> Error {
        let name = self.variables.get(&vr).map_or("?", |(_, n)| n.as_str());
        Error::Invalid(format!(
            "{}: {value} does not fit {name}, an FMI 3.0 {}",
            self.name,
            t.name()
        ))
    }
}
