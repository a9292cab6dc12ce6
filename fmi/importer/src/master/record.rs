//! Recording: the `Recorder`, the system's observer — stepping does not record; after
//! initialisation and after every step the system shows its state to the recorder, which reads
//! the recorded variables when it wants that step (the first, and every `m`-th) into a
//! [`Trace`] (crate `trace`, the simulation's trace type), with its CSV.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use trace::Trace;

use super::error::{MasterError, Result};
use super::value::Kind;
use super::wiring::{Node, Port};
use super::System;
use crate::error::FmiError;

/// Recorded variables of one instance and one type.
#[derive(Debug, Clone, PartialEq)]
struct RecGroup {
    node: usize,
    kind: Kind,
    vrs: Vec<u32>,
    cols: Vec<usize>,
}

/// The system's observer: which variables it reads, how often, and the [`Trace`] it records
/// them in (column `t`, then one column per recorded variable).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Recorder {
    trace: Trace,
    /// The recorded variables grouped per instance and type (one `fmi2Get*` per group).
    groups: Vec<RecGroup>,
    /// Records after every `every`-th step.
    every: u64,
}

impl Default for Recorder {
    fn default() -> Self {
        Recorder::new(&[], 1)
    }
}

impl Recorder {
    /// An empty recorder of the variables `recorded` (in column order), every `every`-th step.
    pub(super) fn new(recorded: &[(String, Port)], every: u64) -> Recorder {
        let mut groups: Vec<RecGroup> = Vec::new();
        for (i, (_, p)) in recorded.iter().enumerate() {
            // Column 0 is the time.
            let col = i + 1;
            match groups
                .iter_mut()
                .find(|g| g.node == p.node && g.kind == p.kind)
            {
                Some(g) => {
                    g.vrs.push(p.vr);
                    g.cols.push(col);
                }
                None => groups.push(RecGroup {
                    node: p.node,
                    kind: p.kind,
                    vrs: vec![p.vr],
                    cols: vec![col],
                }),
            }
        }
        let names = std::iter::once("t".to_string())
            .chain(recorded.iter().map(|(n, _)| n.clone()))
            .collect();
        Recorder {
            trace: Trace::new(names),
            groups,
            every,
        }
    }

    /// Records after every `m`-th step from now on (`m = 0` is taken as 1).
    pub(super) fn set_every(&mut self, m: u64) {
        self.every = m.max(1);
    }

    /// Records after every `every()`-th step.
    pub(super) fn every(&self) -> u64 {
        self.every
    }

    /// Whether the state after `step` steps (0: the initial state) is recorded.
    #[inline]
    pub(super) fn wants(&self, step: u64) -> bool {
        // Every step, the common case, without the division.
        self.every == 1 || step.is_multiple_of(self.every)
    }

    /// Reads every recorded variable of `nodes` into a row at `time`; on failure (no row
    /// recorded), the instance that failed.
    fn observe(&mut self, nodes: &[Node], time: f64) -> std::result::Result<(), (usize, FmiError)> {
        let len = self.trace.len();
        let row = self.trace.push_zeros();
        row[0] = time;
        for grp in &self.groups {
            let inst = &nodes[grp.node].instance;
            let values: std::result::Result<Vec<f64>, FmiError> = match grp.kind {
                Kind::Real => inst.get_real(&grp.vrs),
                Kind::Integer => inst
                    .get_integer(&grp.vrs)
                    .map(|v| v.into_iter().map(f64::from).collect()),
                Kind::Boolean => inst
                    .get_boolean(&grp.vrs)
                    .map(|v| v.into_iter().map(|b| if b { 1.0 } else { 0.0 }).collect()),
                Kind::String => Ok(vec![f64::NAN; grp.vrs.len()]),
            };
            match values {
                Ok(values) => {
                    for (&col, v) in grp.cols.iter().zip(values) {
                        row[col] = v;
                    }
                }
                Err(e) => {
                    self.trace.truncate(len);
                    return Err((grp.node, e));
                }
            }
        }
        Ok(())
    }
}

impl System {
    /// Shows the state after `self.steps` steps to the recorder.
    #[inline]
    pub(super) fn observed(&mut self) -> Result<()> {
        if !self.recorder.wants(self.steps) {
            return Ok(());
        }
        if self.recorder.groups.is_empty() {
            // Nothing recorded (a system driven by another observer): only the time.
            self.recorder.trace.push(&[self.time]);
            return Ok(());
        }
        self.record_row()
    }

    /// The row of a step [`System::observed`] records (out of line).
    #[inline(never)]
    fn record_row(&mut self) -> Result<()> {
        let (nodes, time) = (&self.nodes, self.time);
        self.recorder
            .observe(nodes, time)
            .map_err(|(node, e)| self.fmi(node, "recording", e))
    }

    /// The results so far: column `t` (the time), then one column per recorded variable
    /// (`instance.variable`; Integer as `f64`, Boolean as 0/1), one row per recorded step.
    pub fn trace(&self) -> &Trace {
        &self.recorder.trace
    }

    /// Writes the results as CSV (see [`Trace::write_csv`]).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        let file = File::create(path).map_err(MasterError::Io)?;
        self.recorder
            .trace
            .write_csv(BufWriter::new(file))
            .map_err(MasterError::Io)
    }
}
