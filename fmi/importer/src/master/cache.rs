//! The read cache: the Real outputs of a source that feed any connection are read with one
//! `fmi2GetReal` and reused until the source changes; transfers read through it and write
//! their destination's inputs.

use super::error::Result;
use super::plan::Buf;
use super::System;
use crate::error::FmiError;
use crate::instance::Instance;

/// The Real outputs of one instance that feed any connection, read with one `fmi2GetReal`
/// and reused by every transfer from it until the instance changes: the master invalidates it
/// at every `fmi2Set*` and `fmi2DoStep` on the instance, and at the start of each step and of
/// the initial propagation (so nothing done between steps can make it stale).
#[derive(Default)]
pub(super) struct ReadCache {
    pub(super) vrs: Vec<u32>,
    pub(super) values: Vec<f64>,
    pub(super) fresh: std::cell::Cell<bool>,
}

impl ReadCache {
    /// Reads the outputs into the cache (one `fmi2GetReal`) and marks it fresh.
    #[inline(never)]
    pub(super) fn read(&mut self, inst: &Instance) -> std::result::Result<(), Box<FmiError>> {
        inst.get_real_boxed(&self.vrs, &mut self.values)?;
        self.fresh.set(true);
        Ok(())
    }
}

impl System {
    /// The outputs of `node` may change (an input set, a step): its cached reads are stale.
    pub(super) fn touched(&self, node: usize) {
        if let Some(c) = self.read_cache.get(node) {
            c.fresh.set(false);
        }
    }

    /// Every cached read is stale (at the start of a step or of the initial propagation).
    pub(super) fn forget_reads(&self) {
        for c in &self.read_cache {
            c.fresh.set(false);
        }
    }

    /// Reads `node`'s connected Real outputs into its read cache unless the cache is fresh.
    #[inline]
    pub(super) fn refresh_cache(&mut self, node: usize) -> Result<()> {
        let cache = &mut self.read_cache[node];
        if cache.fresh.get() {
            return Ok(());
        }
        self.read_into_cache(node)
    }

    /// The `fmi2GetReal` of [`System::refresh_cache`] (out of line: the fresh case is the
    /// common one).
    #[inline(never)]
    fn read_into_cache(&mut self, node: usize) -> Result<()> {
        self.read_cache[node]
            .read(&self.nodes[node].instance)
            .map_err(|e| self.fmi(node, "reading connected outputs", *e))
    }

    pub(super) fn read_transfer(&mut self, i: usize) -> Result<()> {
        let src = self.transfers[i].src;
        if let Buf::Real(_) = self.transfers[i].buf {
            self.refresh_cache(src)?;
            let t = &mut self.transfers[i];
            let cache = &self.read_cache[src];
            if let Buf::Real(b) = &mut t.buf {
                for (slot, &p) in b.iter_mut().zip(&t.at) {
                    *slot = cache.values[p];
                }
            }
            return Ok(());
        }
        let t = &mut self.transfers[i];
        let inst = &self.nodes[src].instance;
        let r = match &mut t.buf {
            // Read through the cache above.
            Buf::Real(_) => Ok(crate::Status::Ok),
            Buf::Integer(b) => inst.get_integer_into(&t.src_vrs, b),
            Buf::Boolean(b) => inst.get_boolean(&t.src_vrs).map(|v| {
                b.copy_from_slice(&v);
                crate::Status::Ok
            }),
        };
        r.map(|_| ())
            .map_err(|e| self.fmi(src, "reading connected outputs", e))
    }

    pub(super) fn write_transfer(&self, i: usize) -> Result<()> {
        let t = &self.transfers[i];
        self.touched(t.dst);
        let inst = &self.nodes[t.dst].instance;
        let r = match &t.buf {
            Buf::Real(b) => inst.set_real(&t.dst_vrs, b),
            Buf::Integer(b) => inst.set_integer(&t.dst_vrs, b),
            Buf::Boolean(b) => inst.set_boolean(&t.dst_vrs, b),
        };
        r.map(|_| ())
            .map_err(|e| self.fmi(t.dst, "setting connected inputs", e))
    }
}
