//! `microgrid.ssp` (SSP 1.0): `SystemStructure.ssd` with n DgController instances, one
//! CascadedNetwork, all connections and each instance's parameter values, plus the two FMUs in
//! `resources/`. Loads by libcosim (with the OSP fixed-step annotation), by `fmpy.ssp` and by
//! OMSimulator (with the OpenModelica annotation of the system's co-simulation master).
//!
//! Every input connector is the end of a connection: the inputs nothing drives (the network's
//! `R_load`, `L_load`) are left out of the connectors and get their values from the parameter
//! bindings (start values). `fmpy.ssp` 0.3.32 sets every input connector before each step and
//! wires an unconnected one to whatever connection it looked at last; libcosim applies a
//! binding to any variable of the FMU, connector or not.
//!
//! What OMSimulator's SSP import needs (its `src/OMSimulatorLib`, pinned by the test
//! `package/tests/ssd_structure.rs`):
//! - the system's type: OMSimulator makes a root system only of a known type, and it reads the
//!   type from the system's `org.openmodelica` annotation (`Model::getSystemType`); without it
//!   `System::NewSystem` fails with "internal error". The annotation
//!   `oms:SimulationInformation/oms:FixedStepMaster` makes it a weakly coupled (co-simulation)
//!   system with the fixed-step master `oms-ma` (`SystemWC::importFromSSD_SimulationInformation`),
//!   at the FMUs' step;
//! - a `relativeTolerance` > 0 on that master: OMSimulator passes it to every
//!   `fmi2SetupExperiment` with `toleranceDefined` true (`ComponentFMUCS::instantiate`), and our
//!   FMI layer refuses a tolerance that is not > 0 (neither FMU uses it);
//! - no `String` connectors (`Connector::NewConnector` has no string type): the controller's
//!   `table_file` parameter is not a connector (its start value applies);
//! - the `ssd:DefaultExperiment`'s start and stop time (`Model::importFromSnapshot`), which
//!   are the FMUs' own default experiment.

use design::Config;
use model_description::{Causality, FmiModelDescription, VariableType};
use std::fmt::Write as _;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `<ssd:Connectors>` of every output and parameter of an FMU and of the inputs for which
/// `connected` is true; `String` variables are left out (OMSimulator has no string connector,
/// and none is connected).
fn connectors(md: &FmiModelDescription, connected: impl Fn(&str) -> bool) -> String {
    let mut s = String::from("        <ssd:Connectors>\n");
    for v in &md.model_variables.variables {
        let kind = match v.effective_causality() {
            Causality::Input if connected(&v.name) => "input",
            Causality::Output => "output",
            Causality::Parameter => "parameter",
            _ => continue,
        };
        let ty = match &v.ty {
            VariableType::Real(_) => "<ssc:Real/>",
            VariableType::Integer(_) => "<ssc:Integer/>",
            VariableType::Boolean(_) => "<ssc:Boolean/>",
            VariableType::String(_) => continue,
            VariableType::Enumeration(_) => "<ssc:Integer/>",
        };
        let _ = writeln!(
            s,
            "          <ssd:Connector name=\"{}\" kind=\"{kind}\">{ty}</ssd:Connector>",
            esc(&v.name)
        );
    }
    s.push_str("        </ssd:Connectors>\n");
    s
}

/// A parameter set: (name, value as `<ssv:Real value=..>` etc.).
fn bindings(set_name: &str, params: &[(String, String)]) -> String {
    if params.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n              <ssv:ParameterSet version=\"1.0\" name=\"{}\">\n                <ssv:Parameters>\n",
        esc(set_name)
    );
    for (name, value) in params {
        let _ = writeln!(
            s,
            "                  <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>",
            esc(name)
        );
    }
    s.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
    s
}

/// The OpenModelica annotation's namespace, as OMSimulator writes it (`Snapshot.cpp`).
pub const OMS_NAMESPACE: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// The relative tolerance the SSD gives OMSimulator's master, which passes it to
/// `fmi2SetupExperiment`. Neither FMU uses a tolerance (fixed steps, a discrete controller);
/// the value is OMSimulator's own default (its `--tolerance`), so that a run of the SSD through
/// its API sets up the FMUs as its command line does.
pub const OMS_RELATIVE_TOLERANCE: f64 = 1e-4;

/// `SystemStructure.ssd` for a configuration, given both FMUs' model descriptions. The default
/// experiment (start, stop, step) is the controller's `<DefaultExperiment>`: the system's step
/// is the FMUs' step, in the OSP and the OpenModelica annotations alike.
pub fn system_structure(
    cfg: &Config,
    ctrl_defaults: &dg_controller::ControllerDefaults,
    ctrl: &FmiModelDescription,
    net: &FmiModelDescription,
    r_load_ohm: f64,
    l_load_h: f64,
) -> Result<String, String> {
    let de = ctrl
        .default_experiment
        .ok_or("DgController's modelDescription.xml has no DefaultExperiment")?;
    let (Some(start), Some(stop), Some(step)) = (de.start_time, de.stop_time, de.step_size) else {
        return Err(
            "DgController's DefaultExperiment lacks startTime, stopTime or stepSize".into(),
        );
    };
    let names: Vec<String> = cfg.dg.iter().map(|d| d.name.clone()).collect();
    let connections: Vec<((String, String), (String, String))> =
        cascaded_network::connections(&names, "network")
            .into_iter()
            .map(|(from, to)| {
                let split = |x: &str| {
                    let (a, b) = x.split_once('.').expect("instance.variable");
                    (a.to_string(), b.to_string())
                };
                (split(&from), split(&to))
            })
            .collect();
    let driven = |element: &str| {
        let ends: Vec<String> = connections
            .iter()
            .filter(|(_, (e, _))| e == element)
            .map(|(_, (_, c))| c.clone())
            .collect();
        move |v: &str| ends.iter().any(|c| c == v)
    };
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\" ",
    );
    let _ = writeln!(
        s,
        "xmlns:oms=\"{OMS_NAMESPACE}\" version=\"1.0\" name=\"microgrid\" generationTool=\"cascade-fmu\">"
    );
    let _ = writeln!(
        s,
        "  <ssd:System name=\"microgrid\" description=\"{} cascaded DG controllers and their string network\">\n    <ssd:Elements>",
        names.len()
    );
    for (i, name) in names.iter().enumerate() {
        let _ = writeln!(
            s,
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/DgController.fmu\">",
            esc(name)
        );
        s.push_str(&connectors(ctrl, driven(name)));
        let mut params = vec![(
            "dg_index".to_string(),
            format!("<ssv:Integer value=\"{}\"/>", i + 1),
        )];
        params.extend(
            crate::fmu::unit_parameters(cfg, ctrl_defaults, i)
                .into_iter()
                .map(|(var, x)| (var.to_string(), format!("<ssv:Real value=\"{x:?}\"/>"))),
        );
        s.push_str(&bindings(name, &params));
        s.push_str("      </ssd:Component>\n");
    }
    s.push_str("      <ssd:Component name=\"network\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/CascadedNetwork.fmu\">\n");
    s.push_str(&connectors(net, driven("network")));
    s.push_str(&bindings(
        "network",
        &[
            (
                "R_load".into(),
                format!("<ssv:Real value=\"{r_load_ohm:?}\"/>"),
            ),
            (
                "L_load".into(),
                format!("<ssv:Real value=\"{l_load_h:?}\"/>"),
            ),
        ],
    ));
    s.push_str("      </ssd:Component>\n    </ssd:Elements>\n    <ssd:Connections>\n");
    for ((a, av), (b, bv)) in &connections {
        let _ = writeln!(
            s,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
            esc(a),
            esc(av),
            esc(b),
            esc(bv)
        );
    }
    s.push_str("    </ssd:Connections>\n");
    // OMSimulator: a weakly coupled system with its fixed-step master at the FMUs' step.
    let _ = writeln!(
        s,
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"org.openmodelica\">\n        \
         <oms:Annotations>\n          <oms:SimulationInformation>\n            \
         <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{step:?}\" relativeTolerance=\"{OMS_RELATIVE_TOLERANCE:?}\"/>\n          \
         </oms:SimulationInformation>\n        </oms:Annotations>\n      </ssc:Annotation>\n    \
         </ssd:Annotations>\n  </ssd:System>"
    );
    // libcosim: the OSP fixed-step algorithm at the same step.
    let _ = writeln!(
        s,
        "  <ssd:DefaultExperiment startTime=\"{start:?}\" stopTime=\"{stop:?}\">\n    <ssd:Annotations>\n      \
         <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n          \
         <osp:FixedStepAlgorithm baseStepSize=\"{step:?}\"/>\n        </osp:Algorithm>\n      \
         </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n\
         </ssd:SystemStructureDescription>"
    );
    Ok(s)
}

/// `SystemStructure.ssd` for a configuration: [`system_structure`] of the model descriptions
/// and network start values the FMUs are built with (what [`crate::fmu::build_all`] writes).
pub fn system_structure_of(cfg: &Config) -> Result<String, String> {
    let ctrl_defaults = dg_controller::ControllerDefaults::from_config(cfg)?;
    let ctrl = dg_controller::model_description(&ctrl_defaults)?;
    let net_defaults = cascaded_network::NetworkDefaults::from_config(cfg)?;
    let net = cascaded_network::model_description(&net_defaults)?;
    system_structure(
        cfg,
        &ctrl_defaults,
        &ctrl,
        &net,
        net_defaults.r_load_ohm,
        net_defaults.l_load_h,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_ssd() -> String {
        let cfg = Config::from_toml_str(include_str!("../../examples/paper.toml")).unwrap();
        system_structure_of(&cfg).unwrap()
    }

    type Ports = Vec<(String, String)>;

    /// (element, connector) of every input connector, and of every connection's end.
    fn inputs_and_ends(ssd: &str) -> (Ports, Ports) {
        let attr = |line: &str, key: &str| {
            let start = line.find(&format!("{key}=\"")).map(|i| i + key.len() + 2)?;
            let len = line[start..].find('"')?;
            Some(line[start..start + len].to_string())
        };
        let (mut inputs, mut ends, mut element) = (Vec::new(), Vec::new(), String::new());
        for line in ssd.lines() {
            if line.contains("<ssd:Component ") {
                element = attr(line, "name").unwrap();
            } else if line.contains("kind=\"input\"") {
                inputs.push((element.clone(), attr(line, "name").unwrap()));
            } else if line.contains("<ssd:Connection ") {
                ends.push((
                    attr(line, "endElement").unwrap(),
                    attr(line, "endConnector").unwrap(),
                ));
            }
        }
        (inputs, ends)
    }

    #[test]
    fn every_input_connector_is_driven_and_the_load_is_a_binding() {
        let ssd = paper_ssd();
        let (mut inputs, mut ends) = inputs_and_ends(&ssd);
        assert!(!inputs.is_empty());
        inputs.sort();
        ends.sort();
        assert_eq!(inputs, ends);
        assert!(!ssd.contains("<ssd:Connector name=\"R_load\""));
        assert!(ssd.contains("<ssv:Parameter name=\"R_load\">"));
        assert!(ssd.contains("<ssv:Parameter name=\"L_load\">"));
    }
}
