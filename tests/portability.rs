//! `validate`'s advice on what other SSP masters make of a system (issue 19): the shipped
//! systems draw none, a system written the old way (system-level bindings, an
//! ssv:Enumeration and an ssv:String, sets of different names, no libcosim step
//! annotation) draws one warning for each, and still runs in our master.

use std::path::PathBuf;

use tunnel_cosim::master::{self, Options, Simulation};
use tunnel_cosim::ssp::SystemSpec;

fn root() -> PathBuf {
    tunnel_cosim::workspace_root()
}

#[test]
fn the_shipped_systems_draw_no_warning() {
    for name in ["straight", "curve", "keypoints"] {
        let spec = SystemSpec::load(&root().join(format!("scenarios/{name}.ssp"))).unwrap();
        let warnings = master::portability_warnings(&spec);
        assert!(warnings.is_empty(), "{name}: {warnings:#?}");
    }
}

const OLD_STYLE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="old"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="old">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="old"><ssv:Parameters>
        <ssv:Parameter name="terrain.interference"><ssv:Enumeration value="continuous"/></ssv:Parameter>
        <ssv:Parameter name="controller.route_file"><ssv:String value=""/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="controller" source="FnnPidController.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="one"><ssv:Parameters>
            <ssv:Parameter name="kp0"><ssv:Real value="0.3"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="terrain" source="Terrain.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="two"><ssv:Parameters>
            <ssv:Parameter name="seed"><ssv:Integer value="3"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>
"#;

#[test]
fn an_old_style_system_draws_a_warning_for_each_unportable_binding() {
    let dir = tempfile::tempdir().unwrap();
    for model in ["FnnPidController", "Terrain"] {
        let file = format!("{model}.fmu");
        std::fs::copy(root().join("dist").join(&file), dir.path().join(&file)).unwrap();
    }
    let ssd = dir.path().join("old.ssd");
    std::fs::write(&ssd, OLD_STYLE).unwrap();
    let spec = SystemSpec::load(&ssd).unwrap();
    let warnings = master::portability_warnings(&spec).join("\n");
    for expected in [
        "parameter terrain.interference is bound at system level",
        "parameter controller.route_file is bound at system level",
        "parameter terrain.interference is an ssv:Enumeration (\"continuous\")",
        "parameter controller.route_file is an ssv:String",
        "parameter controller.route_file sets a String variable",
        "different names (\"one\", \"two\")",
        "no DefaultExperiment annotation of type \"com.opensimulationplatform\"",
    ] {
        assert!(
            warnings.contains(expected),
            "{expected:?} missing in:\n{warnings}"
        );
    }
    // Advice only: our master runs it, the item name onto the Integer choice included.
    let options = Options {
        step_size: Some(0.01),
        ..Options::default()
    };
    Simulation::new(&spec, &options).unwrap();
}
