//! The SI units our models use, with their base-unit exponents for UnitDefinitions.
//!
//! One table for every FMU, so that `m/s` means the same thing in the plant and in the
//! controller and an importer can check connections by unit.

/// A unit and its exponents of the SI base units (FMI 2.0 §2.2.2 BaseUnit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub m: i32,
    pub s: i32,
    pub kg: i32,
    pub rad: i32,
}

const fn unit(name: &'static str, m: i32, s: i32, kg: i32, rad: i32) -> UnitDef {
    UnitDef {
        name,
        m,
        s,
        kg,
        rad,
    }
}

pub const KNOWN_UNITS: &[UnitDef] = &[
    unit("m", 1, 0, 0, 0),
    unit("s", 0, 1, 0, 0),
    unit("rad", 0, 0, 0, 1),
    unit("m/s", 1, -1, 0, 0),
    unit("m/s2", 1, -2, 0, 0),
    unit("rad/s", 0, -1, 0, 1),
    unit("1/s", 0, -1, 0, 0),
    unit("1", 0, 0, 0, 0),
];

pub fn lookup(name: &str) -> Option<&'static UnitDef> {
    KNOWN_UNITS.iter().find(|u| u.name == name)
}
