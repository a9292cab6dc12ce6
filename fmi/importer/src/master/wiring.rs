//! The system's wiring: instances, connections, start values, input functions and recorded
//! variables, each checked against the FMUs' model descriptions when it is declared.

use model_description::{Causality, TypeKind, Variability};

use super::error::{MasterError, Result};
use super::value::{Kind, Value};
use super::{Phase, System};
use crate::instance::Instance;

#[derive(Debug, Clone, Copy)]
pub(super) struct Port {
    pub(super) node: usize,
    pub(super) vr: u32,
    pub(super) kind: Kind,
}

pub(super) struct Resolved {
    pub(super) port: Port,
    pub(super) causality: Causality,
    pub(super) variability: Variability,
}

pub(super) struct Node {
    pub(super) name: String,
    pub(super) instance: Instance,
}

pub(super) struct Connection {
    pub(super) from: Port,
    pub(super) to: Port,
}

/// An input function: a Real one returns the number itself (no [`Value`] to build, match
/// and drop at every step), any other a [`Value`].
pub(super) enum InputFnBox {
    Real(Box<dyn FnMut(f64) -> f64 + Send>),
    Value(Box<dyn FnMut(f64) -> Value + Send>),
}

impl InputFnBox {
    pub(super) fn value(&mut self, t: f64) -> Value {
        match self {
            InputFnBox::Real(f) => Value::Real(f(t)),
            InputFnBox::Value(f) => f(t),
        }
    }
}

pub(super) struct InputFn {
    pub(super) to: Port,
    pub(super) path: String,
    pub(super) f: InputFnBox,
}

pub(super) struct Start {
    pub(super) port: Port,
    pub(super) path: String,
    pub(super) value: Value,
}

impl System {
    pub(super) fn require_setup(&self, what: &str) -> Result<()> {
        if self.phase == Phase::Setup {
            Ok(())
        } else {
            Err(MasterError::Phase(format!(
                "{what} is only possible before initialize()"
            )))
        }
    }

    /// Adds an instance under `name` (non-empty, without `.`). It is stepped after every
    /// instance added before it.
    pub fn add(&mut self, name: &str, instance: Instance) -> Result<()> {
        self.require_setup("add()")?;
        if name.is_empty() || name.contains('.') {
            return Err(MasterError::InvalidInstanceName(name.into()));
        }
        if self.nodes.iter().any(|n| n.name == name) {
            return Err(MasterError::DuplicateInstance(name.into()));
        }
        self.nodes.push(Node {
            name: name.into(),
            instance,
        });
        Ok(())
    }

    pub(super) fn resolve(&self, path: &str) -> Result<Resolved> {
        let unknown = || MasterError::UnknownInstance { path: path.into() };
        let (inst, var) = path.split_once('.').ok_or_else(unknown)?;
        let node = self
            .nodes
            .iter()
            .position(|n| n.name == inst)
            .ok_or_else(unknown)?;
        let r = self.nodes[node].instance.fmu().vr(var).map_err(|source| {
            MasterError::UnknownVariable {
                path: path.into(),
                source,
            }
        })?;
        Ok(Resolved {
            port: Port {
                node,
                vr: r.value_reference,
                kind: Kind::of(r.kind),
            },
            causality: r.causality,
            variability: r.variability,
        })
    }

    pub(super) fn driven_by(&self, to: Port) -> Option<String> {
        let same = |p: &Port| p.node == to.node && p.vr == to.vr && p.kind == to.kind;
        if let Some(c) = self.connections.iter().find(|c| same(&c.to)) {
            return Some(format!(
                "a connection from instance \"{}\"",
                self.nodes[c.from.node].name
            ));
        }
        self.inputs
            .iter()
            .find(|i| same(&i.to))
            .map(|_| "an input function".to_string())
    }

    pub(super) fn resolve_input(&self, path: &str) -> Result<Resolved> {
        let r = self.resolve(path)?;
        if r.causality != Causality::Input {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!("has causality {:?}, not Input", r.causality),
            });
        }
        if let Some(by) = self.driven_by(r.port) {
            return Err(MasterError::AlreadyDriven {
                input: path.into(),
                by,
            });
        }
        Ok(r)
    }

    /// Connects the output `from` to the input `to` (both `"instance.variable"`; the variable
    /// name may itself contain dots). Types must agree (Enumeration counts as Integer); String
    /// connections are not supported. An input takes at most one connection or input function.
    pub fn connect(&mut self, from: &str, to: &str) -> Result<()> {
        self.require_setup("connect()")?;
        let src = self.resolve(from)?;
        if src.causality != Causality::Output {
            return Err(MasterError::BadVariable {
                path: from.into(),
                reason: format!(
                    "has causality {:?}; only outputs can be connected from",
                    src.causality
                ),
            });
        }
        let dst = self.resolve_input(to)?;
        if src.port.kind == Kind::String {
            return Err(MasterError::BadVariable {
                path: from.into(),
                reason: "String connections are not supported".into(),
            });
        }
        if src.port.kind != dst.port.kind {
            return Err(MasterError::BadVariable {
                path: to.into(),
                reason: format!(
                    "is {} but \"{from}\" is {}",
                    dst.port.kind.name(),
                    src.port.kind.name()
                ),
            });
        }
        self.connections.push(Connection {
            from: src.port,
            to: dst.port,
        });
        Ok(())
    }

    /// Sets `path` to `value` before initialisation (after instantiation, before
    /// `fmi2SetupExperiment`); for parameters and start values of inputs.
    pub fn set_start(&mut self, path: &str, value: impl Into<Value>) -> Result<()> {
        self.require_setup("set_start()")?;
        let value = value.into();
        let r = self.resolve(path)?;
        if r.variability == Variability::Constant || r.causality == Causality::Independent {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!(
                    "cannot be set (causality {:?}, variability {:?})",
                    r.causality, r.variability
                ),
            });
        }
        if value.kind() != r.port.kind {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!(
                    "is {}, the start value given is {}",
                    r.port.kind.name(),
                    value.kind().name()
                ),
            });
        }
        self.starts.push(Start {
            port: r.port,
            path: path.into(),
            value,
        });
        Ok(())
    }

    /// Feeds the Real input `path` with `f(t)`, evaluated at `t_0` during initialisation and at
    /// the start `t` of every step (held constant over the step).
    pub fn set_input_fn(
        &mut self,
        path: &str,
        f: impl FnMut(f64) -> f64 + Send + 'static,
    ) -> Result<()> {
        let r = self.resolve(path)?;
        if r.port.kind != Kind::Real {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: format!(
                    "is {}; use set_input_value_fn for non-Real inputs",
                    r.port.kind.name()
                ),
            });
        }
        self.push_input_fn(path, InputFnBox::Real(Box::new(f)))
    }

    /// Like [`System::set_input_fn`] for an input of any type; the function must return a
    /// value of the input's type (checked at every evaluation).
    pub fn set_input_value_fn(
        &mut self,
        path: &str,
        f: impl FnMut(f64) -> Value + Send + 'static,
    ) -> Result<()> {
        self.push_input_fn(path, InputFnBox::Value(Box::new(f)))
    }

    fn push_input_fn(&mut self, path: &str, f: InputFnBox) -> Result<()> {
        self.require_setup("set_input_fn()")?;
        let r = self.resolve_input(path)?;
        self.inputs.push(InputFn {
            to: r.port,
            path: path.into(),
            f,
        });
        Ok(())
    }

    /// Adds `path` (Real, Integer, Enumeration or Boolean) as a recorder column, named `path`.
    pub fn record(&mut self, path: &str) -> Result<()> {
        self.require_setup("record()")?;
        let r = self.resolve(path)?;
        if r.port.kind == Kind::String {
            return Err(MasterError::BadVariable {
                path: path.into(),
                reason: "String variables cannot be recorded".into(),
            });
        }
        self.recorded.push((path.into(), r.port));
        Ok(())
    }

    /// Records every non-String output of every instance, in instance then ModelVariables
    /// order.
    pub fn record_all_outputs(&mut self) -> Result<()> {
        let mut paths = Vec::new();
        for n in &self.nodes {
            for v in n.instance.fmu().model_description().variables() {
                if v.effective_causality() == Causality::Output && v.type_kind() != TypeKind::String
                {
                    paths.push(format!("{}.{}", n.name, v.name));
                }
            }
        }
        for p in paths {
            self.record(&p)?;
        }
        Ok(())
    }
}
