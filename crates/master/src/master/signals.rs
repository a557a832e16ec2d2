//! The values a component exchanges per step, moved with one get or set call per base
//! type (FMI 3.0: per exact type, [`crate::fmi3::Instance::get_real`]), and the links that copy them between components.

use std::collections::HashMap;

use crate::fmu::VariableType;
use crate::instance::Instance;
use crate::Error;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Bank {
    Real,
    Integer,
    Boolean,
}

pub(super) fn bank(kind: VariableType) -> Option<Bank> {
    match kind {
        VariableType::Real => Some(Bank::Real),
        VariableType::Integer | VariableType::Enumeration => Some(Bank::Integer),
        VariableType::Boolean => Some(Bank::Boolean),
        VariableType::String | VariableType::Binary => None,
    }
}

/// Values moved through one get or set call per type.
#[derive(Default)]
pub(super) struct Signals {
    pub(super) real_vr: Vec<u32>,
    pub(super) real: Vec<f64>,
    pub(super) integer_vr: Vec<u32>,
    pub(super) integer: Vec<i32>,
    pub(super) boolean_vr: Vec<u32>,
    pub(super) boolean: Vec<bool>,
    pub(super) slots: HashMap<String, (Bank, usize)>,
}

/// The values of a [`Signals`] at one moment, to see whether they changed or to put
/// them back.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct SignalValues {
    real: Vec<f64>,
    integer: Vec<i32>,
    boolean: Vec<bool>,
}

impl Signals {
    /// A copy of the values.
    pub(super) fn values(&self) -> SignalValues {
        SignalValues {
            real: self.real.clone(),
            integer: self.integer.clone(),
            boolean: self.boolean.clone(),
        }
    }

    /// The values put back as [`Signals::values`] copied them.
    pub(super) fn restore(&mut self, values: SignalValues) {
        self.real = values.real;
        self.integer = values.integer;
        self.boolean = values.boolean;
    }

    pub(super) fn slot(&mut self, name: &str, vr: u32, bank: Bank) -> (Bank, usize) {
        if let Some(&s) = self.slots.get(name) {
            return s;
        }
        let index = match bank {
            Bank::Real => {
                self.real_vr.push(vr);
                self.real.push(0.0);
                self.real.len() - 1
            }
            Bank::Integer => {
                self.integer_vr.push(vr);
                self.integer.push(0);
                self.integer.len() - 1
            }
            Bank::Boolean => {
                self.boolean_vr.push(vr);
                self.boolean.push(false);
                self.boolean.len() - 1
            }
        };
        self.slots.insert(name.to_owned(), (bank, index));
        (bank, index)
    }

    pub(super) fn get(&self, (bank, i): (Bank, usize)) -> f64 {
        match bank {
            Bank::Real => self.real[i],
            Bank::Integer => self.integer[i] as f64,
            Bank::Boolean => self.boolean[i] as u8 as f64,
        }
    }

    pub(super) fn fetch(&mut self, inst: &mut Instance) -> Result<(), Error> {
        if !self.real_vr.is_empty() {
            inst.get_real(&self.real_vr, &mut self.real)?;
        }
        if !self.integer_vr.is_empty() {
            inst.get_integer(&self.integer_vr, &mut self.integer)?;
        }
        if !self.boolean_vr.is_empty() {
            inst.get_boolean(&self.boolean_vr, &mut self.boolean)?;
        }
        Ok(())
    }

    pub(super) fn push(&self, inst: &mut Instance) -> Result<(), Error> {
        if !self.real_vr.is_empty() {
            inst.set_real(&self.real_vr, &self.real)?;
        }
        if !self.integer_vr.is_empty() {
            inst.set_integer(&self.integer_vr, &self.integer)?;
        }
        if !self.boolean_vr.is_empty() {
            inst.set_boolean(&self.boolean_vr, &self.boolean)?;
        }
        Ok(())
    }
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Link {
    pub(super) from: usize,
    pub(super) from_slot: (Bank, usize),
    pub(super) to_slot: (Bank, usize),
    pub(super) factor: f64,
    pub(super) offset: f64,
}

/// A Real output into a Real input: `inputs.real[to_index] = outputs(from).real[from_index]·factor + offset`.
#[derive(Clone, Copy, Debug)]
pub(super) struct RealLink {
    pub(super) from: usize,
    pub(super) from_index: usize,
    pub(super) to_index: usize,
    pub(super) factor: f64,
    pub(super) offset: f64,
}
