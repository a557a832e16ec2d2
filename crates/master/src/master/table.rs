//! A run's results kept in memory as one table, for callers that hand them on rather than
//! write a file (the Python package builds its numpy array from it).

use super::signals::Bank;
use super::{Options, Outcome, Simulation};
use crate::fmu::FmuCache;
use crate::ssp::SystemSpec;
use crate::Error;

/// The FMI base type a recorded column has; every value travels as f64, this says how to
/// read it back (an Enumeration is recorded as its Integer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnType {
    Real,
    Integer,
    Boolean,
}

/// Every recorded row of one run: `time` and then the columns, row after row.
#[derive(Clone, Debug)]
pub struct Table {
    /// `component.variable`, without `time`.
    pub names: Vec<String>,
    pub types: Vec<ColumnType>,
    /// Row-major, `1 + names.len()` values a row, time first: the values exactly as the
    /// CSV writer receives them.
    pub values: Vec<f64>,
    pub outcome: Outcome,
}

impl Table {
    pub fn rows(&self) -> usize {
        self.values.len() / (1 + self.names.len())
    }
}

impl Simulation {
    /// The base type of each of [`Simulation::column_names`].
    pub fn column_types(&self) -> Vec<ColumnType> {
        self.columns
            .iter()
            .map(|&(_, (bank, _))| match bank {
                Bank::Real => ColumnType::Real,
                Bank::Integer => ColumnType::Integer,
                Bank::Boolean => ColumnType::Boolean,
            })
            .collect()
    }
}

/// Simulates `spec` into memory: the same run as [`super::simulate_to_csv`], the rows
/// kept, its FMUs opened through `fmus` (a [`super::SystemCache`]'s, or a fresh one).
pub fn simulate_to_table(
    spec: &SystemSpec,
    options: &Options,
    fmus: &FmuCache,
) -> Result<Table, Error> {
    let mut sim = Simulation::with_cache(spec, options, fmus)?;
    let names = sim.column_names().to_vec();
    let types = sim.column_types();
    let mut values = Vec::new();
    let outcome = sim.run(|t, row| {
        values.push(t);
        values.extend_from_slice(row);
        Ok(())
    })?;
    // As simulate_to_csv: a failure to free an instance fails the run.
    sim.finish()?;
    Ok(Table {
        names,
        types,
        values,
        outcome,
    })
}
