//! `microgrid.ssp` (SSP 1.0): `SystemStructure.ssd` with n DgController instances, one
//! CascadedNetwork, all connections and each instance's parameter values, plus the two FMUs in
//! `resources/`. Loads by libcosim (with the OSP fixed-step annotation) and by `fmpy.ssp`.
//!
//! Every input connector is the end of a connection: the inputs nothing drives (the network's
//! `R_load`, `L_load`) are left out of the connectors and get their values from the parameter
//! bindings (start values). `fmpy.ssp` 0.3.32 sets every input connector before each step and
//! wires an unconnected one to whatever connection it looked at last; libcosim applies a
//! binding to any variable of the FMU, connector or not.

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
/// `connected` is true.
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
            VariableType::String(_) => "<ssc:String/>",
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

/// `SystemStructure.ssd` for a configuration, given both FMUs' model descriptions.
pub fn system_structure(
    cfg: &Config,
    ctrl_defaults: &dg_controller::ControllerDefaults,
    ctrl: &FmiModelDescription,
    net: &FmiModelDescription,
    r_load_ohm: f64,
    l_load_h: f64,
) -> String {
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
         xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\" \
         version=\"1.0\" name=\"microgrid\" generationTool=\"cascade-fmu\">\n",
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
    s.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    s.push_str(
        "  <ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"3.0\">\n    <ssd:Annotations>\n      \
         <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n          \
         <osp:FixedStepAlgorithm baseStepSize=\"7.8125e-5\"/>\n        </osp:Algorithm>\n      \
         </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n\
         </ssd:SystemStructureDescription>\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_ssd() -> String {
        let cfg = Config::from_toml_str(include_str!("../../examples/paper.toml")).unwrap();
        let cd = dg_controller::ControllerDefaults::from_config(&cfg).unwrap();
        let ctrl = dg_controller::model_description(&cd).unwrap();
        let d = cascaded_network::NetworkDefaults::from_config(&cfg).unwrap();
        let net = cascaded_network::model_description(&d).unwrap();
        system_structure(&cfg, &cd, &ctrl, &net, d.r_load_ohm, d.l_load_h)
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
