//! The readers' exercises: what each reader target does with one input.

use std::path::Path;

use cosim_master::fmu::{self, model_description3, Fmu, ModelDescription};
use cosim_master::ssp::{self, SystemSpec};
use cosim_master::xml::Problem;
use cosim_master::{Error, ErrorClass};

/// A reader's problem must say something, and a position it names must lie in the text.
fn check_problem(problem: &Problem, text: &str) {
    assert!(
        !problem.reason.trim().is_empty(),
        "a problem without a reason"
    );
    if let Some(at) = problem.at {
        let lines = text.split('\n').count();
        assert!(
            at.line >= 1 && at.line <= lines && at.column >= 1,
            "{at:?} outside a text of {lines} lines: {}",
            problem.reason
        );
    }
}

/// An error from reading a file of the fuzzer's, which is there and readable: it is the
/// input's fault (exit 3), never a file error (exit 5) nor a run's failure, and it says
/// what is wrong.
fn check_input_error(e: &Error) {
    let message = e.to_string();
    assert!(
        !message.trim().is_empty(),
        "an error without a message: {e:?}"
    );
    assert_eq!(
        e.class(),
        ErrorClass::BrokenInput,
        "a broken input reported as {:?}: {message}",
        e.class()
    );
}

/// What the master asks of a description it has read: the checks of `validate`, and
/// every query of its variables and structure.
fn query(md: &ModelDescription) {
    let _ = fmu::check_description(md);
    for v in md.variables() {
        let _ = (v.variable_type(), v.start(), v.unit(), v.declared_type());
        let _ = v.effective_initial();
        let _ = md.choices(&v.name);
        let _ = md.output_input_dependencies(&v.name);
        if let Some(t) = v.declared_type() {
            let _ = md.simple_type(t);
        }
    }
    let structure = &md.model_structure;
    for list in [
        &structure.outputs,
        &structure.derivatives,
        &structure.initial_unknowns,
    ] {
        for u in &list.unknowns {
            let _ = u.dependency_indices();
        }
    }
    let _ = md.direct_feedthrough();
}

/// modelDescription.xml: the reader of both versions (which dispatches on fmiVersion),
/// and the FMI 3.0 reader on any text.
pub fn model_description(xml: &str) {
    match ModelDescription::parse(xml) {
        Ok(md) => query(&md),
        Err(p) => check_problem(&p, xml),
    }
    match model_description3::parse(xml) {
        Ok(md) => query(&md),
        Err(p) => check_problem(&p, xml),
    }
}

/// The files of a system: an .ssd, the .ssv it may bind as `p.ssv`, and the FMUs its
/// sources may name (`resources/*.fmu` and `a.fmu`, empty files: the reader only
/// resolves them).
pub fn system_description(ssd: &[u8], ssv: &[u8], assignment: &str) {
    let folder = crate::scratch::inputs().join("system");
    if !folder.is_dir() {
        std::fs::create_dir_all(folder.join("resources")).expect("the system folder");
        for fmu in [
            "a.fmu",
            "resources/TrackedRobot.fmu",
            "resources/FnnPidController.fmu",
            "resources/Terrain.fmu",
            "resources/Sensors.fmu",
        ] {
            std::fs::write(folder.join(fmu), b"").expect("an FMU placeholder");
        }
    }
    let file = folder.join("SystemStructure.ssd");
    std::fs::write(&file, ssd).expect("the .ssd");
    std::fs::write(folder.join("p.ssv"), ssv).expect("the .ssv");
    match SystemSpec::load(&file) {
        Ok(mut spec) => {
            let _ = ssp::describe(&spec);
            let _ = ssp::portability::warnings(&spec);
            if let Err(e) = spec.override_parameter(assignment) {
                assert!(!e.to_string().trim().is_empty(), "{e:?}");
            }
        }
        Err(e) => check_input_error(&e),
    }
    crate::scratch::check_empty();
}

/// An archive, as an .fmu (sized, peeked at, opened, described; its binary is never
/// loaded) and as an .ssp (loaded as a system, the FMUs it names opened).
pub fn archive(bytes: &[u8]) {
    let folder = crate::scratch::inputs();
    let fmu_file = folder.join("input.fmu");
    std::fs::write(&fmu_file, bytes).expect("the .fmu");
    open_fmu(&fmu_file);
    let ssp_file = folder.join("input.ssp");
    std::fs::write(&ssp_file, bytes).expect("the .ssp");
    match SystemSpec::load(&ssp_file) {
        Ok(spec) => {
            let _ = ssp::describe(&spec);
            for c in &spec.components {
                open_fmu(&c.source);
            }
        }
        Err(e) => check_input_error(&e),
    }
    crate::scratch::check_empty();
}

fn open_fmu(file: &Path) {
    if let Err(e) = fmu::unpacked_size(file) {
        check_input_error(&e);
    }
    let _ = fmu::peek_description(file).map_err(|e| check_input_error(&e));
    let _ = fmu::only_once_per_process(file).map_err(|e| check_input_error(&e));
    match Fmu::open(file) {
        Ok(fmu) => {
            let _ = fmu::describe(&fmu);
            let _ = (fmu.platforms(), fmu.binary_path(), fmu.resource_uri());
            query(&fmu.description);
        }
        Err(e) => check_input_error(&e),
    }
}
