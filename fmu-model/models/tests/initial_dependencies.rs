//! The `initial_dependencies` each output declares (ModelStructure/InitialUnknowns) against
//! what the model really does: every parameter and input is perturbed in turn before
//! initialization, and any output whose initial value then changes must name that known.
//! An output that depends on a known it does not declare would let an importer initialize
//! it in the wrong order, so a missing dependency fails here.

use std::path::{Path, PathBuf};

use fmi2_export::{Causality, Kind, Model, SilentHost, Start, Store, Values, Variable};
use robot_models::{FnnPidController, Sensors, Terrain, TrackedRobot};

/// Values to try for `v` besides its start value.
fn perturbations(v: &Variable, strings: &[(&str, &[&'static str])]) -> Vec<Start> {
    match (v.kind, v.start) {
        (Kind::Real, Start::Real(s)) => match (v.min, v.max) {
            (Some(lo), Some(hi)) => vec![
                Start::Real(lo + 0.3 * (hi - lo)),
                Start::Real(lo + 0.7 * (hi - lo)),
            ],
            _ => vec![Start::Real(s + 0.5), Start::Real(s - 0.7)],
        },
        (Kind::Enumeration(_), Start::Integer(s)) => {
            (1..=3).filter(|&k| k != s).map(Start::Integer).collect()
        }
        (Kind::Choice(e), Start::Integer(s)) => (1..=e.items.len() as i32)
            .filter(|&k| k != s)
            .map(Start::Integer)
            .collect(),
        (Kind::Integer, Start::Integer(s)) => vec![Start::Integer(s + 1), Start::Integer(s + 7)],
        (Kind::Boolean, Start::Boolean(b)) => vec![Start::Boolean(!b)],
        (Kind::String, _) => strings
            .iter()
            .filter(|(n, _)| *n == v.name)
            .flat_map(|(_, alts)| alts.iter().map(|a| Start::String(a)))
            .collect(),
        _ => Vec::new(),
    }
}

fn set(values: &mut Values, v: &Variable, x: Start) {
    let i = v.vr as usize;
    match x {
        Start::Real(x) => values.real[i] = x,
        Start::Integer(x) => values.integer[i] = x,
        Start::Boolean(x) => values.boolean[i] = x,
        Start::String(x) => values.string[i] = x.to_owned(),
        Start::None => {}
    }
}

fn initial_outputs<M: Model>(
    values: &mut Values,
    resources: &Path,
) -> Result<Vec<(&'static str, u64)>, String> {
    let mut host = SilentHost {
        resources: Some(resources.to_owned()),
        ..SilentHost::default()
    };
    M::default()
        .initialize(values, &mut host)
        .map_err(|e| e.0)?;
    Ok(M::VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| {
            let bits = match v.kind.store() {
                Store::Real => values.real[v.vr as usize].to_bits(),
                Store::Boolean => values.boolean[v.vr as usize] as u64,
                Store::Integer => values.integer[v.vr as usize] as u64,
                Store::String => 0,
            };
            (v.name, bits)
        })
        .collect())
}

/// Checks every output's declaration against the perturbation; returns how many
/// (known, value) perturbations were tried, so a test also fails when none was.
fn check<M: Model>(strings: &[(&str, &[&'static str])]) -> usize {
    let resources = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("resources")
        .join(M::INFO.identifier);
    let base = initial_outputs::<M>(&mut Values::from_start(M::VARIABLES), &resources)
        .expect("initializes at its start values");
    let mut tried = 0;
    for known in M::VARIABLES
        .iter()
        .filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input))
    {
        for x in perturbations(known, strings) {
            let mut values = Values::from_start(M::VARIABLES);
            set(&mut values, known, x);
            let Ok(outputs) = initial_outputs::<M>(&mut values, &resources) else {
                continue;
            };
            tried += 1;
            for ((name, before), (_, after)) in base.iter().zip(&outputs) {
                if before == after {
                    continue;
                }
                let declared = M::VARIABLES
                    .iter()
                    .find(|v| v.name == *name)
                    .and_then(|v| v.initial_dependencies)
                    .unwrap_or(&[]);
                assert!(
                    declared.contains(&known.name),
                    "{}: initial {name} changes with {} = {x:?} but its initial_dependencies {declared:?} do not name it",
                    M::INFO.identifier,
                    known.name
                );
            }
        }
    }
    tried
}

#[test]
fn tracked_robot_declares_every_initial_dependency() {
    assert!(check::<TrackedRobot>(&[]) > 20);
}

#[test]
fn terrain_declares_every_initial_dependency() {
    assert!(check::<Terrain>(&[]) > 5);
}

#[test]
fn sensors_declare_every_initial_dependency() {
    assert!(check::<Sensors>(&[]) > 8);
}

#[test]
fn controller_declares_every_initial_dependency() {
    assert!(check::<FnnPidController>(&[]) > 30);
}

/// The perturbation can see a dependency: a robot whose x is declared independent of x0
/// would be caught (the check of the real declarations is not vacuous).
#[test]
fn perturbation_sees_the_pose_dependency() {
    let resources = PathBuf::new();
    let mut values = Values::from_start(TrackedRobot::VARIABLES);
    let base = initial_outputs::<TrackedRobot>(&mut values, &resources).unwrap();
    let x0 = TrackedRobot::VARIABLES
        .iter()
        .find(|v| v.name == "x0")
        .unwrap();
    let mut values = Values::from_start(TrackedRobot::VARIABLES);
    set(&mut values, x0, Start::Real(3.0));
    let moved = initial_outputs::<TrackedRobot>(&mut values, &resources).unwrap();
    let changed: Vec<&str> = base
        .iter()
        .zip(&moved)
        .filter(|(a, b)| a.1 != b.1)
        .map(|(a, _)| a.0)
        .collect();
    assert_eq!(changed, ["x"]);
}
