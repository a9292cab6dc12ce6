//! Stepping: the initialisation sequence, the Gauss–Seidel and Jacobi macro steps and
//! termination (see the [module docs](super) for the exact semantics), and how the inputs of
//! one instance are set before its `fmi2DoStep`.

use super::cache::ReadCache;
use super::error::{MasterError, Result};
use super::plan::{Buf, InputBatch, Transfer};
use super::value::{Kind, Value};
use super::wiring::{InputFn, InputFnBox, Node, Port};
use super::{Algorithm, Phase, System};
use crate::error::FmiError;
use fmi2::rules::positive_and_finite;

impl System {
    pub(super) fn set_value(&self, port: Port, value: &Value, path: &str) -> Result<()> {
        self.touched(port.node);
        let inst = &self.nodes[port.node].instance;
        let vr = [port.vr];
        let r = match (value, port.kind) {
            (Value::Real(x), Kind::Real) => inst.set_real(&vr, &[*x]),
            (Value::Integer(x), Kind::Integer) => inst.set_integer(&vr, &[*x]),
            (Value::Boolean(x), Kind::Boolean) => inst.set_boolean(&vr, &[*x]),
            (Value::String(x), Kind::String) => inst.set_string(&vr, &[x.as_str()]),
            (v, k) => {
                return Err(MasterError::BadVariable {
                    path: path.into(),
                    reason: format!("is {}, got the value {v:?}", k.name()),
                })
            }
        };
        r.map(|_| ())
            .map_err(|e| self.fmi(port.node, &format!("setting \"{path}\""), e))
    }

    pub(super) fn apply_inputs(&mut self, node: usize, t: f64) -> Result<()> {
        for k in 0..self.inputs_of[node].len() {
            let i = self.inputs_of[node][k];
            let value = self.inputs[i].f.value(t);
            let input = &self.inputs[i];
            self.set_value(input.to, &value, &input.path)?;
        }
        Ok(())
    }

    /// Sets every input of `node` for the step from `t` (see the module docs): input functions
    /// evaluated at `t`, connected inputs from the transfer buffers (read just before by the
    /// caller), one `fmi2Set*` call per type.
    pub(super) fn set_batched(&mut self, node: usize, t: f64, read_now: bool) -> Result<()> {
        self.fill_batch(node, t, read_now)?;
        self.write_batch(node, &self.batches[node])
    }

    /// Fills `node`'s batch in place (indexing it, not moving it out and back: it is a dozen
    /// vectors, and this runs for every instance at every step).
    pub(super) fn fill_batch(&mut self, node: usize, t: f64, read_now: bool) -> Result<()> {
        if read_now && self.batches[node].plain {
            return self
                .parts()
                .fill_plain(node, t)
                .map_err(|(src, e)| self.fmi(src, "reading connected outputs", *e));
        }
        for j in 0..self.batches[node].fn_slots.len() {
            let (i, slot) = self.batches[node].fn_slots[j];
            let input = &mut self.inputs[i];
            let b = &mut self.batches[node];
            // A Real input function into a Real slot: the number, straight into the batch.
            if let (InputFnBox::Real(f), Some(s), Kind::Real) = (&mut input.f, slot, input.to.kind)
            {
                b.real[s] = f(t);
                continue;
            }
            let value = input.f.value(t);
            let input = &self.inputs[i];
            match (slot, &value, input.to.kind) {
                (Some(s), Value::Real(x), Kind::Real) => b.real[s] = *x,
                (Some(s), Value::Integer(x), Kind::Integer) => b.int[s] = *x,
                (Some(s), Value::Boolean(x), Kind::Boolean) => b.boolean[s] = *x,
                // String inputs, and values of the wrong type (refused there).
                _ => self.set_value(input.to, &value, &input.path)?,
            }
        }
        for j in 0..self.batches[node].transfer_slots.len() {
            let (i, s) = self.batches[node].transfer_slots[j];
            let src = self.transfers[i].src;
            if read_now && matches!(self.transfers[i].buf, Buf::Real(_)) {
                // Gauss–Seidel, Real: from the source's read cache straight into the batch
                // (the transfer's own buffer is for Jacobi and the initial propagation).
                self.refresh_cache(src)?;
                let (t, cache) = (&self.transfers[i], &self.read_cache[src]);
                let dst = &mut self.batches[node].real[s..s + t.at.len()];
                for (slot, &p) in dst.iter_mut().zip(&t.at) {
                    *slot = cache.values[p];
                }
                continue;
            }
            if read_now {
                self.read_transfer(i)?;
            }
            let b = &mut self.batches[node];
            match &self.transfers[i].buf {
                Buf::Real(v) => b.real[s..s + v.len()].copy_from_slice(v),
                Buf::Integer(v) => b.int[s..s + v.len()].copy_from_slice(v),
                Buf::Boolean(v) => b.boolean[s..s + v.len()].copy_from_slice(v),
            }
        }
        Ok(())
    }

    /// The system's vectors, borrowed apart.
    fn parts(&mut self) -> Parts<'_> {
        Parts {
            nodes: &self.nodes,
            inputs: &mut self.inputs,
            transfers: &self.transfers,
            read_cache: &mut self.read_cache,
            batches: &mut self.batches,
        }
    }

    pub(super) fn write_batch(&self, node: usize, b: &InputBatch) -> Result<()> {
        self.touched(node);
        let inst = &self.nodes[node].instance;
        let e = |e| self.fmi(node, "setting inputs", e);
        if !b.real_vrs.is_empty() {
            inst.set_real(&b.real_vrs, &b.real).map_err(e)?;
        }
        if !b.int_vrs.is_empty() {
            inst.set_integer(&b.int_vrs, &b.int).map_err(e)?;
        }
        if !b.bool_vrs.is_empty() {
            inst.set_boolean(&b.bool_vrs, &b.boolean).map_err(e)?;
        }
        Ok(())
    }

    /// Runs the initialisation sequence of the module docs at `t_0 = start_time` with
    /// `stopTime = stop_time` (`f64::INFINITY`: no stop time, `stopTimeDefined` false), and
    /// records the first row.
    pub fn initialize(&mut self, start_time: f64, stop_time: f64) -> Result<()> {
        self.require_setup("initialize()")?;
        self.plan();
        self.time = start_time;
        self.steps = 0;
        let result = self.initialize_inner(start_time, stop_time);
        self.phase = if result.is_ok() {
            Phase::Running
        } else {
            Phase::Failed
        };
        result
    }

    pub(super) fn initialize_inner(&mut self, start_time: f64, stop_time: f64) -> Result<()> {
        let stop = stop_time.is_finite().then_some(stop_time);
        for k in 0..self.nodes.len() {
            for s in self.starts.iter().filter(|s| s.port.node == k) {
                self.set_value(s.port, &s.value, &s.path)?;
            }
            self.nodes[k]
                .instance
                .setup_experiment(self.tolerance, start_time, stop)
                .map_err(|e| self.fmi(k, "fmi2SetupExperiment", e))?;
        }
        for k in 0..self.nodes.len() {
            self.nodes[k]
                .instance
                .enter_initialization_mode()
                .map_err(|e| self.fmi(k, "fmi2EnterInitializationMode", e))?;
        }
        for k in 0..self.nodes.len() {
            self.apply_inputs(k, start_time)?;
        }
        self.forget_reads();
        match self.algorithm {
            Algorithm::GaussSeidel => {
                for k in 0..self.nodes.len() {
                    for i in self.transfers_into[k].clone() {
                        self.read_transfer(i)?;
                        self.write_transfer(i)?;
                    }
                }
            }
            Algorithm::Jacobi => {
                for i in 0..self.transfers.len() {
                    self.read_transfer(i)?;
                }
                for i in 0..self.transfers.len() {
                    self.write_transfer(i)?;
                }
            }
        }
        for k in 0..self.nodes.len() {
            self.nodes[k]
                .instance
                .exit_initialization_mode()
                .map_err(|e| self.fmi(k, "fmi2ExitInitializationMode", e))?;
        }
        self.observed()
    }

    /// One macro step `t → t + h` with the chosen algorithm (see the module docs).
    pub fn step(&mut self, h: f64) -> Result<()> {
        match self.phase {
            Phase::Running => {}
            Phase::Setup => return Err(MasterError::Phase("step() before initialize()".into())),
            Phase::Failed => {
                return Err(MasterError::Phase(
                    "step() after a failed step or initialisation".into(),
                ))
            }
            Phase::Terminated => return Err(MasterError::Phase("step() after terminate()".into())),
            Phase::Stopped(k) => {
                return Err(MasterError::Phase(format!(
                    "step() after instance \"{}\" asked to terminate the simulation at t = {} (terminateSimulation of fmi3DoStep)",
                    self.nodes[k].name, self.time
                )))
            }
        }
        if !positive_and_finite(h) {
            return Err(MasterError::Phase(format!(
                "step size must be positive and finite, got {h}"
            )));
        }
        let result = self.step_inner(h);
        if result.is_err() {
            self.phase = Phase::Failed;
        }
        result
    }

    pub(super) fn step_inner(&mut self, h: f64) -> Result<()> {
        let t = self.time;
        let n = self.nodes.len();
        let gauss_seidel = self.algorithm == Algorithm::GaussSeidel;
        let mut stop = None;
        if let (true, Some(flat)) = (gauss_seidel, &mut self.flat) {
            // The flat step does not use the read caches: it worked out their freshness
            // once (`flat`), from a step's start, where every cache is stale.
            stop = flat
                .step(&self.nodes, &mut self.inputs, t, h)
                .map_err(|(k, what, e)| self.fmi(k, what, *e))?;
        } else {
            self.forget_reads();
            if self.algorithm == Algorithm::Jacobi {
                for i in 0..self.transfers.len() {
                    self.read_transfer(i)?;
                }
            }
            for k in 0..n {
                if self.batches[k].self_fed {
                    self.apply_inputs(k, t)?;
                    for i in self.transfers_into[k].clone() {
                        if gauss_seidel {
                            self.read_transfer(i)?;
                        }
                        self.write_transfer(i)?;
                    }
                } else {
                    self.set_batched(k, t, gauss_seidel)?;
                }
                self.touched(k);
                self.nodes[k]
                    .instance
                    .do_step(t, h, true)
                    .map_err(|e| self.fmi(k, "fmi2DoStep", e))?;
                let outcome = self.nodes[k].instance.last_step_outcome();
                if stop.is_none() && outcome.is_some_and(|o| o.terminate_simulation) {
                    stop = Some(k);
                }
            }
        }
        self.time = t + h;
        self.steps += 1;
        if let Some(k) = stop {
            self.phase = Phase::Stopped(k);
        }
        self.observed()
    }

    /// Steps with `h` until `t_end`: `round((t_end − t) / h)` steps (none if negative).
    pub fn run_until(&mut self, t_end: f64, h: f64) -> Result<()> {
        let n = ((t_end - self.time) / h).round();
        let n = if n.is_finite() && n > 0.0 {
            n as u64
        } else {
            0
        };
        for _ in 0..n {
            self.step(h)?;
        }
        Ok(())
    }

    /// [`System::initialize`]`(t_0, t_end)` then [`System::run_until`]`(t_end, h)`.
    pub fn simulate(&mut self, start_time: f64, stop_time: f64, h: f64) -> Result<()> {
        self.initialize(start_time, stop_time)?;
        self.run_until(stop_time, h)
    }

    /// `fmi2Terminate` on every instance in order (after a failure: nothing is called; after
    /// an FMI 3.0 instance's `terminateSimulation`: every instance is terminated). The
    /// instances are freed when the system is dropped.
    pub fn terminate(&mut self) -> Result<()> {
        let was = self.phase;
        self.phase = Phase::Terminated;
        if !matches!(was, Phase::Running | Phase::Stopped(_)) {
            return Ok(());
        }
        for k in 0..self.nodes.len() {
            self.nodes[k]
                .instance
                .terminate()
                .map_err(|e| self.fmi(k, "fmi2Terminate", e))?;
        }
        Ok(())
    }
}

/// The parts of a [`System`] one step of plain batches uses, borrowed apart so that nothing is
/// looked up again after each call out of the master (into an FMU or an input function).
struct Parts<'a> {
    nodes: &'a [Node],
    inputs: &'a mut [InputFn],
    transfers: &'a [Transfer],
    read_cache: &'a mut [ReadCache],
    batches: &'a mut [InputBatch],
}

impl Parts<'_> {
    /// Fills `node`'s plain batch (`InputBatch::plain`) for Gauss–Seidel: the input
    /// functions at `t`, then every transfer from its source's read cache, read anew if the
    /// source changed; the same values in the same order as `System::fill_batch`. An error
    /// names the instance whose outputs could not be read.
    #[inline(always)]
    fn fill_plain(
        &mut self,
        node: usize,
        t: f64,
    ) -> std::result::Result<(), (usize, Box<FmiError>)> {
        let InputBatch {
            real,
            fn_slots,
            transfer_slots,
            ..
        } = &mut self.batches[node];
        for &(i, slot) in fn_slots.iter() {
            if let (InputFnBox::Real(f), Some(s)) = (&mut self.inputs[i].f, slot) {
                real[s] = f(t);
            }
        }
        for &(i, s) in transfer_slots.iter() {
            let tr = &self.transfers[i];
            let cache = &mut self.read_cache[tr.src];
            if !cache.fresh.get() {
                cache
                    .read(&self.nodes[tr.src].instance)
                    .map_err(|e| (tr.src, e))?;
            }
            let (dst, values) = (&mut real[s..s + tr.at.len()], &cache.values[..]);
            for (slot, &p) in dst.iter_mut().zip(&tr.at) {
                *slot = values[p];
            }
        }
        Ok(())
    }
}
