//! Recording: the [`Recorder`], the system's observer — stepping does not record; after
//! initialisation and after every step the system shows its state to the recorder, which reads
//! the recorded variables when it wants that step (the first, and every `m`-th) — and its CSV.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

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

/// Recorded results: one row per recorded time, one column per recorded variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorder {
    names: Vec<String>,
    times: Vec<f64>,
    rows: Vec<Vec<f64>>,
    /// The recorded variables grouped per instance and type (one `fmi2Get*` per group).
    groups: Vec<RecGroup>,
    /// Records after every `every`-th step.
    every: u64,
}

impl Default for Recorder {
    fn default() -> Self {
        Recorder {
            names: Vec::new(),
            times: Vec::new(),
            rows: Vec::new(),
            groups: Vec::new(),
            every: 1,
        }
    }
}

impl Recorder {
    /// An empty recorder of the variables `recorded` (in column order), every `every`-th step.
    pub(super) fn new(recorded: &[(String, Port)], every: u64) -> Recorder {
        let mut groups: Vec<RecGroup> = Vec::new();
        for (col, (_, p)) in recorded.iter().enumerate() {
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
        Recorder {
            names: recorded.iter().map(|(n, _)| n.clone()).collect(),
            groups,
            every,
            ..Recorder::default()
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
    pub(super) fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    /// Reads every recorded variable of `nodes` into a row at `time`; on failure, the
    /// instance that failed.
    fn observe(&mut self, nodes: &[Node], time: f64) -> std::result::Result<(), (usize, FmiError)> {
        if self.groups.is_empty() {
            // Nothing recorded (a system driven by another observer): only the time.
            self.times.push(time);
            self.rows.push(Vec::new());
            return Ok(());
        }
        let mut row = vec![0.0; self.names.len()];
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
            let values = values.map_err(|e| (grp.node, e))?;
            for (&col, v) in grp.cols.iter().zip(values) {
                row[col] = v;
            }
        }
        self.times.push(time);
        self.rows.push(row);
        Ok(())
    }

    /// Column names (`instance.variable`), without the time column.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The recorded times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The rows (values in [`Recorder::names`] order; Integer as `f64`, Boolean as 0/1).
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The column `name` (`"t"` gives the times).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        if name == "t" {
            return Some(self.times.clone());
        }
        let i = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// CSV: a header `t,<instance.variable>,...` (names quoted per RFC 4180 when needed), then
    /// one line per row; numbers in the shortest form that reads back bit for bit (`INF`,
    /// `-INF`, `NaN` for the non-finite values).
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        w.write_all(b"t")?;
        for n in &self.names {
            w.write_all(b",")?;
            w.write_all(csv_field(n).as_bytes())?;
        }
        w.write_all(b"\n")?;
        for (t, row) in self.times.iter().zip(&self.rows) {
            w.write_all(model_description::format_f64(*t).as_bytes())?;
            for v in row {
                w.write_all(b",")?;
                w.write_all(model_description::format_f64(*v).as_bytes())?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    }

    /// [`Recorder::write_csv`] into a string.
    pub fn to_csv(&self) -> String {
        let mut out = Vec::new();
        self.write_csv(&mut out)
            .expect("writing into a Vec cannot fail");
        String::from_utf8(out).expect("CSV is built from UTF-8 strings")
    }

    /// [`Recorder::write_csv`] into a file.
    pub fn save_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        self.write_csv(BufWriter::new(File::create(path)?))
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl System {
    /// Shows the state after `self.steps` steps to the recorder.
    pub(super) fn observed(&mut self) -> Result<()> {
        if !self.recorder.wants(self.steps) {
            return Ok(());
        }
        let (nodes, time) = (&self.nodes, self.time);
        self.recorder
            .observe(nodes, time)
            .map_err(|(node, e)| self.fmi(node, "recording", e))
    }

    /// The results so far.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// Writes the results as CSV (see [`Recorder::write_csv`]).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        self.recorder.save_csv(path).map_err(MasterError::Io)
    }
}
