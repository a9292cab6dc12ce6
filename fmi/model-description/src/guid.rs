//! The GUID as a hash of the interface.
//!
//! The hash covers a canonical, length-prefixed serialisation (independent of the XML writer, so
//! it does not change with formatting) of everything an importer relies on: `fmiVersion`,
//! `modelName`, the naming convention, `numberOfEventIndicators`, the `<ModelExchange>` (when
//! present: a description without one hashes as before it was modelled) and `<CoSimulation>`
//! identifiers and capability flags, units, types, log categories, every variable with every
//! attribute (causality, variability and initial as effective values, so that writing a default
//! explicitly does not change the GUID; reals by their bit patterns) and the model structure.
//! It does not cover the guid itself, the model's `description`, `author`, `version`,
//! `copyright`, `license`, `generationTool`, `generationDateAndTime` or `<DefaultExperiment>`.

use sha2::{Digest, Sha256};

use crate::model::{
    FmiModelDescription, ScalarVariable, SimpleTypeKind, UnknownList, VariableType,
};

/// Collects the canonical bytes: every item is `tag` `=` `len` `:` `bytes` `;`.
struct Canon(Vec<u8>);

impl Canon {
    fn item(&mut self, tag: &str, value: &[u8]) {
        self.0.extend_from_slice(tag.as_bytes());
        self.0.push(b'=');
        self.0.extend_from_slice(value.len().to_string().as_bytes());
        self.0.push(b':');
        self.0.extend_from_slice(value);
        self.0.push(b';');
    }
    fn s(&mut self, tag: &str, v: &str) {
        self.item(tag, v.as_bytes());
    }
    fn os(&mut self, tag: &str, v: Option<&str>) {
        match v {
            Some(x) => self.item(tag, format!("+{x}").as_bytes()),
            None => self.item(tag, b"-"),
        }
    }
    fn disp<T: ToString>(&mut self, tag: &str, v: T) {
        self.item(tag, v.to_string().as_bytes());
    }
    fn odisp<T: ToString>(&mut self, tag: &str, v: Option<T>) {
        self.os(tag, v.map(|x| x.to_string()).as_deref());
    }
    fn f(&mut self, tag: &str, v: f64) {
        self.item(tag, format!("{:016x}", v.to_bits()).as_bytes());
    }
    fn of(&mut self, tag: &str, v: Option<f64>) {
        self.os(tag, v.map(|x| format!("{:016x}", x.to_bits())).as_deref());
    }
}

fn variable(c: &mut Canon, v: &ScalarVariable) {
    c.s("var", &v.name);
    c.disp("vr", v.value_reference);
    c.os("description", v.description.as_deref());
    c.disp("causality", v.effective_causality());
    c.disp("variability", v.effective_variability());
    c.odisp("initial", v.effective_initial());
    c.odisp(
        "canHandleMultipleSetPerTimeInstant",
        v.can_handle_multiple_set_per_time_instant,
    );
    c.disp("type", v.type_kind());
    match &v.ty {
        VariableType::Real(r) => {
            c.os("declaredType", r.declared_type.as_deref());
            c.os("quantity", r.quantity.as_deref());
            c.os("unit", r.unit.as_deref());
            c.os("displayUnit", r.display_unit.as_deref());
            c.odisp("relativeQuantity", r.relative_quantity);
            c.of("min", r.min);
            c.of("max", r.max);
            c.of("nominal", r.nominal);
            c.odisp("unbounded", r.unbounded);
            c.of("start", r.start);
            c.odisp("derivative", r.derivative);
            c.odisp("reinit", r.reinit);
        }
        VariableType::Integer(x) => {
            c.os("declaredType", x.declared_type.as_deref());
            c.os("quantity", x.quantity.as_deref());
            c.odisp("min", x.min);
            c.odisp("max", x.max);
            c.odisp("start", x.start);
        }
        VariableType::Boolean(x) => {
            c.os("declaredType", x.declared_type.as_deref());
            c.odisp("start", x.start);
        }
        VariableType::String(x) => {
            c.os("declaredType", x.declared_type.as_deref());
            c.os("start", x.start.as_deref());
        }
        VariableType::Enumeration(x) => {
            c.os("declaredType", x.declared_type.as_deref());
            c.os("quantity", x.quantity.as_deref());
            c.odisp("min", x.min);
            c.odisp("max", x.max);
            c.odisp("start", x.start);
        }
    }
}

fn unknowns(c: &mut Canon, tag: &str, list: &UnknownList) {
    c.disp(tag, list.unknowns.len());
    for u in &list.unknowns {
        c.disp("index", u.index);
        c.os(
            "dependencies",
            u.dependencies
                .as_ref()
                .map(|d| {
                    d.iter()
                        .map(|i| i.to_string())
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .as_deref(),
        );
        c.os(
            "dependenciesKind",
            u.dependencies_kind
                .as_ref()
                .map(|d| d.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(" "))
                .as_deref(),
        );
    }
}

/// The canonical bytes the GUID is the hash of (exposed for debugging a GUID change).
pub fn interface_canonical_form(md: &FmiModelDescription) -> Vec<u8> {
    let mut c = Canon(Vec::new());
    c.s("cascade-fmu interface", "1");
    c.s("fmiVersion", &md.fmi_version);
    c.s("modelName", &md.model_name);
    c.disp("variableNamingConvention", md.naming_convention());
    c.odisp("numberOfEventIndicators", md.number_of_event_indicators);
    // Only when present, so that the GUIDs of Co-Simulation-only descriptions stay those of
    // before <ModelExchange> was modelled; the tag cannot be mistaken for the next one.
    if let Some(me) = &md.model_exchange {
        c.s("ModelExchange", "+");
        c.s("modelIdentifier", &me.model_identifier);
        for (name, value) in me.capabilities.attributes() {
            c.disp(name, value);
        }
    }
    match &md.co_simulation {
        None => c.s("CoSimulation", "-"),
        Some(cs) => {
            c.s("CoSimulation", "+");
            c.s("modelIdentifier", &cs.model_identifier);
            for (name, value) in cs.capabilities.attributes() {
                c.disp(name, value);
            }
        }
    }
    c.disp("units", md.unit_definitions.units.len());
    for u in &md.unit_definitions.units {
        c.s("unit", &u.name);
        match &u.base_unit {
            None => c.s("BaseUnit", "-"),
            Some(b) => {
                c.s("BaseUnit", "+");
                for (tag, e) in [
                    ("kg", b.kg),
                    ("m", b.m),
                    ("s", b.s),
                    ("A", b.a),
                    ("K", b.k),
                    ("mol", b.mol),
                    ("cd", b.cd),
                    ("rad", b.rad),
                ] {
                    c.disp(tag, e);
                }
                c.f("factor", b.factor);
                c.f("offset", b.offset);
            }
        }
        c.disp("displayUnits", u.display_units.len());
        for d in &u.display_units {
            c.s("displayUnit", &d.name);
            c.f("factor", d.factor);
            c.f("offset", d.offset);
        }
    }
    c.disp("types", md.type_definitions.types.len());
    for t in &md.type_definitions.types {
        c.s("simpleType", &t.name);
        c.os("description", t.description.as_deref());
        c.disp("kind", t.kind.type_kind());
        match &t.kind {
            SimpleTypeKind::Real(r) => {
                c.os("quantity", r.quantity.as_deref());
                c.os("unit", r.unit.as_deref());
                c.os("displayUnit", r.display_unit.as_deref());
                c.odisp("relativeQuantity", r.relative_quantity);
                c.of("min", r.min);
                c.of("max", r.max);
                c.of("nominal", r.nominal);
                c.odisp("unbounded", r.unbounded);
            }
            SimpleTypeKind::Integer(i) => {
                c.os("quantity", i.quantity.as_deref());
                c.odisp("min", i.min);
                c.odisp("max", i.max);
            }
            SimpleTypeKind::Enumeration(e) => {
                c.os("quantity", e.quantity.as_deref());
                c.disp("items", e.items.len());
                for it in &e.items {
                    c.s("item", &it.name);
                    c.disp("value", it.value);
                    c.os("description", it.description.as_deref());
                }
            }
            SimpleTypeKind::Boolean | SimpleTypeKind::String => {}
        }
    }
    c.disp("logCategories", md.log_categories.categories.len());
    for cat in &md.log_categories.categories {
        c.s("category", &cat.name);
        c.os("description", cat.description.as_deref());
    }
    c.disp("variables", md.model_variables.variables.len());
    for v in &md.model_variables.variables {
        variable(&mut c, v);
    }
    unknowns(&mut c, "Outputs", &md.model_structure.outputs);
    unknowns(&mut c, "Derivatives", &md.model_structure.derivatives);
    unknowns(
        &mut c,
        "InitialUnknowns",
        &md.model_structure.initial_unknowns,
    );
    c.0
}

/// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: the first 128 bits of the SHA-256 of
/// [`interface_canonical_form`], lower-case hex, with the version (8, "custom") and RFC 4122
/// variant bits set so that the result is also a well-formed UUID.
pub fn interface_guid(md: &FmiModelDescription) -> String {
    uuid_form(&Sha256::digest(interface_canonical_form(md)))
}

/// The UUID form of a digest's first 128 bits, with the version and variant bits set.
pub(crate) fn uuid_form(digest: &[u8]) -> String {
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80;
    b[8] = (b[8] & 0x3f) | 0x80;
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

/// `md` with its `guid` set to [`interface_guid`].
pub fn finalize(mut md: FmiModelDescription) -> FmiModelDescription {
    md.guid = interface_guid(&md);
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builder::{build, units, ModelInfo, VarDef, VarType};
    use crate::model::*;

    static VARS: &[VarDef] = &[
        VarDef::input("u", 0, VarType::real(Some("V"), Some(1.0))),
        VarDef::parameter("k", 1, VarType::real(None, Some(2.0))),
        VarDef::output("y", 2, VarType::real(Some("V"), None)).depends_on(&[0]),
    ];

    fn md() -> FmiModelDescription {
        let info = ModelInfo {
            units: units::ALL,
            description: Some("a gain"),
            ..ModelInfo::new("Gain", "Gain")
        };
        build(&info, VARS).unwrap()
    }

    fn real(md: &mut FmiModelDescription, i: usize) -> &mut RealVariable {
        match &mut md.model_variables.variables[i].ty {
            VariableType::Real(r) => r,
            _ => panic!(),
        }
    }

    #[test]
    fn format() {
        let g = interface_guid(&md());
        assert_eq!(g.len(), 38);
        let b = g.as_bytes();
        assert_eq!(
            (b[0], b[9], b[14], b[19], b[24], b[37]),
            (b'{', b'-', b'-', b'-', b'-', b'}')
        );
        assert!(g[1..37]
            .chars()
            .all(|c| c == '-' || c.is_ascii_hexdigit() && !c.is_ascii_uppercase()));
        assert_eq!(&g[15..16], "8", "version nibble");
        assert!("89ab".contains(&g[20..21]), "variant bits");
    }

    #[test]
    fn golden_value() {
        // changes only if the canonical form changes: that must be a deliberate decision,
        // since it changes the GUID of every FMU built with this crate (or if the test's model
        // does: its units, `units::ALL`, gained display units with issue 17)
        assert_eq!(
            interface_guid(&md()),
            "{e56a07d7-b72d-8ccf-ae66-16f3a64f11a0}"
        );
    }

    #[test]
    fn identical_interface_identical_guid() {
        assert_eq!(interface_guid(&md()), interface_guid(&md()));
        let m = md();
        assert_eq!(finalize(m.clone()).guid, m.guid);
        // through XML and back
        let back = crate::from_xml(&crate::to_xml(&m).unwrap()).unwrap();
        assert_eq!(interface_guid(&back), m.guid);
        // writing a default explicitly is no interface change
        let mut m2 = m.clone();
        m2.model_variables.variables[2].initial = Some(Initial::Calculated);
        m2.variable_naming_convention = None;
        assert_eq!(interface_guid(&m2), m.guid);
    }

    #[test]
    fn non_interface_fields_do_not_change_the_guid() {
        let base = interface_guid(&md());
        let changes: Vec<fn(&mut FmiModelDescription)> = vec![
            |m| m.description = Some("another text".into()),
            |m| m.description = None,
            |m| m.author = Some("someone".into()),
            |m| m.version = Some("9.9".into()),
            |m| m.copyright = Some("(c)".into()),
            |m| m.license = Some("MIT".into()),
            |m| m.generation_tool = Some("tool".into()),
            |m| m.generation_date_and_time = Some("2024-01-01T00:00:00Z".into()),
            |m| {
                m.default_experiment = Some(DefaultExperiment {
                    stop_time: Some(5.0),
                    ..Default::default()
                })
            },
            |m| m.guid = "{whatever}".into(),
        ];
        for (i, change) in changes.into_iter().enumerate() {
            let mut m = md();
            change(&mut m);
            assert_eq!(interface_guid(&m), base, "change {i}");
        }
    }

    #[test]
    fn interface_changes_change_the_guid() {
        let base = interface_guid(&md());
        let changes: Vec<fn(&mut FmiModelDescription)> = vec![
            |m| m.model_variables.variables[0].name = "u2".into(),
            |m| m.model_variables.variables[0].value_reference = 7,
            |m| m.model_variables.variables[0].causality = Some(Causality::Parameter),
            |m| m.model_variables.variables[1].variability = Some(Variability::Tunable),
            |m| m.model_variables.variables[0].description = Some("input".into()),
            |m| real(m, 0).unit = Some("A".into()),
            |m| real(m, 0).start = Some(1.0000000000000002),
            |m| real(m, 1).start = Some(-2.0),
            |m| real(m, 1).max = Some(3.0),
            |m| m.model_variables.variables.truncate(2),
            |m| m.model_name = "Gain2".into(),
            |m| m.co_simulation.as_mut().unwrap().model_identifier = "Gain2".into(),
            |m| m.co_simulation.as_mut().unwrap().can_get_and_set_fmu_state = true,
            |m| {
                m.co_simulation
                    .as_mut()
                    .unwrap()
                    .max_output_derivative_order = 1
            },
            |m| m.co_simulation = None,
            |m| m.variable_naming_convention = Some(VariableNamingConvention::Structured),
            |m| m.unit_definitions.units[0].base_unit.as_mut().unwrap().m = 1,
            |m| m.unit_definitions.units[0].name = "volt".into(),
            |m| {
                m.log_categories.categories.push(Category {
                    name: "logAll".into(),
                    description: None,
                })
            },
            |m| m.model_structure.outputs.unknowns[0].dependencies = None,
            |m| m.model_structure.outputs.unknowns[0].dependencies = Some(vec![]),
            |m| {
                m.model_structure.outputs.unknowns[0].dependencies_kind =
                    Some(vec![DependencyKind::Constant])
            },
            |m| {
                m.type_definitions.types.push(SimpleType {
                    name: "T".into(),
                    description: None,
                    kind: SimpleTypeKind::Boolean,
                })
            },
        ];
        let mut seen = std::collections::HashSet::new();
        for (i, change) in changes.into_iter().enumerate() {
            let mut m = md();
            change(&mut m);
            let g = interface_guid(&m);
            assert_ne!(g, base, "change {i}");
            assert!(seen.insert(g), "change {i} collides with another change");
        }
    }

    #[test]
    fn model_exchange_is_hashed_only_when_present() {
        let base = md();
        let mut with_me = md();
        with_me.model_exchange = Some(ModelExchange::new("Gain"));
        let g = interface_guid(&with_me);
        assert_ne!(g, base.guid);
        let mut flag = with_me.clone();
        flag.model_exchange
            .as_mut()
            .unwrap()
            .completed_integrator_step_not_needed = true;
        let mut id = with_me.clone();
        id.model_exchange.as_mut().unwrap().model_identifier = "Gain2".into();
        let mut me_only = with_me.clone();
        me_only.co_simulation = None;
        let all = [
            g,
            interface_guid(&flag),
            interface_guid(&id),
            interface_guid(&me_only),
        ];
        let distinct: std::collections::HashSet<_> = all.iter().collect();
        assert_eq!(distinct.len(), all.len(), "{all:?}");
        // absent, the canonical form is the one of before <ModelExchange> was modelled
        with_me.model_exchange = None;
        assert_eq!(
            interface_canonical_form(&with_me),
            interface_canonical_form(&base)
        );
        assert!(
            !String::from_utf8_lossy(&interface_canonical_form(&base)).contains("ModelExchange")
        );
    }

    #[test]
    fn canonical_form_is_unambiguous() {
        // moving text between adjacent fields must not give the same bytes
        let mut a = md();
        a.model_variables.variables[0].name = "ab".into();
        a.model_variables.variables[0].description = Some("c".into());
        let mut b = md();
        b.model_variables.variables[0].name = "a".into();
        b.model_variables.variables[0].description = Some("bc".into());
        assert_ne!(interface_canonical_form(&a), interface_canonical_form(&b));
        assert_ne!(interface_guid(&a), interface_guid(&b));
    }
}
