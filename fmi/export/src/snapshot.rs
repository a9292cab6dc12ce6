//! FMU state snapshots (`fmi2GetFMUstate` …) and their serialised byte format.
//!
//! # Serialised format, version 1
//!
//! All integers little-endian; f64 as its IEEE-754 bits.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `b"CFMU2ST\0"` |
//! | 8 | 4 | format version `u32` = 1 |
//! | 12 | 8 | total length `u64` of the record, checksum included |
//! | 20 | 4 | GUID length `n` (`u32`) |
//! | 24 | n | the instance's GUID, UTF-8 |
//! | 24+n | 1 | FMI state code (0 instantiated, 1 initializationMode, 2 stepComplete, 4 stepFailed, 5 stepCanceled, 6 terminated, 7 error) |
//! | +1 | 1 | flags: bit 0 `fmi2SetupExperiment` called, bit 1 stop time defined, bit 2 tolerance defined, bit 3 model asked to terminate; other bits 0 |
//! | +2 | 8 | FMU time (f64) |
//! | +10 | 8 | start time (f64) |
//! | +18 | 8 | stop time (f64; 0 when not defined) |
//! | +26 | 8 | tolerance (f64; 0 when not defined) |
//! | +34 | 8 | payload length `m` (`u64`) |
//! | +42 | m | the model's payload ([`crate::Fmi2Model::serialize_state`]) |
//! | end−4 | 4 | CRC-32 (IEEE 802.3, reflected, as zlib's `crc32`) of every byte before it |
//!
//! No pointer is ever written. Decoding checks, in order: minimum length, magic, version, the
//! total length against the buffer (a shorter buffer is "truncated"; bytes after the record are
//! ignored, so a larger buffer from the importer is fine), the checksum, the GUID (a state of
//! another FMU, or of another interface type of this one, has another GUID), the state code, the
//! flags, the times, and that the payload length fills the record exactly. Only then is the
//! payload handed to the model, which must check its own structure.
//!
//! [`serialize`] and [`deserialize`] are the whole byte-level path of `fmi2SerializeFMUstate` and
//! `fmi2DeSerializeFMUstate` (the FMI functions add only the pointer handling). They are public
//! so that the fuzz targets in `fuzz/` run exactly this code on arbitrary bytes.

use crate::model::Fmi2Model;
use crate::state::{state_code, state_from_code, State};

/// The 8 magic bytes at the start of a serialised FMU state.
pub const SERIAL_MAGIC: [u8; 8] = *b"CFMU2ST\0";
/// The format version written by this crate.
pub const SERIAL_VERSION: u32 = 1;

const FLAG_SETUP: u8 = 1;
const FLAG_STOP: u8 = 2;
const FLAG_TOL: u8 = 4;
const FLAG_TERMINATE: u8 = 8;
const FLAGS_KNOWN: u8 = FLAG_SETUP | FLAG_STOP | FLAG_TOL | FLAG_TERMINATE;

/// The layer's part of an instance's state: restored by `fmi2SetFMUstate` together with the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerState {
    /// The FMI state of the instance.
    pub state: State,
    /// The FMU's time: the start time until the first step, then the end of the last
    /// (partially) completed step (= `fmi2LastSuccessfulTime`).
    pub time: f64,
    /// Start time of `fmi2SetupExperiment` (0 before it).
    pub start_time: f64,
    /// Stop time, when defined.
    pub stop_time: Option<f64>,
    /// Tolerance, when defined.
    pub tolerance: Option<f64>,
    /// Whether `fmi2SetupExperiment` was called.
    pub setup_done: bool,
    /// Whether the model asked to terminate.
    pub terminate_requested: bool,
}

impl LayerState {
    /// The state right after `fmi2Instantiate`.
    pub fn fresh() -> Self {
        LayerState {
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            setup_done: false,
            terminate_requested: false,
        }
    }
}

const fn crc32_table() -> [u32; 256] {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
}

static CRC32_TABLE: [u32; 256] = crc32_table();

/// CRC-32 (IEEE 802.3 polynomial, reflected, init and final XOR `0xFFFFFFFF`).
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c = CRC32_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

/// Writes a serialised state around a model's payload.
pub fn encode(guid: &str, layer: &LayerState, payload: &[u8]) -> Vec<u8> {
    let total = 8 + 4 + 8 + 4 + guid.len() + 1 + 1 + 8 * 4 + 8 + payload.len() + 4;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&SERIAL_MAGIC);
    out.extend_from_slice(&SERIAL_VERSION.to_le_bytes());
    out.extend_from_slice(&(total as u64).to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.push(state_code(layer.state));
    let mut flags = 0u8;
    if layer.setup_done {
        flags |= FLAG_SETUP;
    }
    if layer.stop_time.is_some() {
        flags |= FLAG_STOP;
    }
    if layer.tolerance.is_some() {
        flags |= FLAG_TOL;
    }
    if layer.terminate_requested {
        flags |= FLAG_TERMINATE;
    }
    out.push(flags);
    for v in [
        layer.time,
        layer.start_time,
        layer.stop_time.unwrap_or(0.0),
        layer.tolerance.unwrap_or(0.0),
    ] {
        out.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    debug_assert_eq!(out.len(), total);
    out
}

struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        match self.pos.checked_add(n) {
            Some(end) if end <= self.b.len() => {
                let s = &self.b[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            _ => Err(format!(
                "serialized FMU state is inconsistent: {what} ({n} bytes at offset {}) exceeds the record",
                self.pos
            )),
        }
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let s = self.take(4, what)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        let s = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64(what)?))
    }
}

/// Minimum length of a record (empty GUID, empty payload).
const MIN_LEN: usize = 8 + 4 + 8 + 4 + 1 + 1 + 32 + 8 + 4;

/// Checks a serialised state and returns the layer state and the model's payload.
pub fn decode<'a>(buf: &'a [u8], expected_guid: &str) -> Result<(LayerState, &'a [u8]), String> {
    if buf.len() < 8 || buf[..8] != SERIAL_MAGIC {
        return Err(if buf.len() < 8 {
            format!(
                "serialized FMU state too short ({} bytes): not a state of this FMU",
                buf.len()
            )
        } else {
            "serialized FMU state has a wrong magic number: not a state written by this FMU".into()
        });
    }
    if buf.len() < 20 {
        return Err(format!(
            "serialized FMU state truncated: {} bytes, the header alone needs 20",
            buf.len()
        ));
    }
    let version = u32::from_le_bytes([buf[8], buf[9], buf[10], buf[11]]);
    if version != SERIAL_VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}; this FMU reads version {SERIAL_VERSION}"
        ));
    }
    let mut total = [0u8; 8];
    total.copy_from_slice(&buf[12..20]);
    let total = u64::from_le_bytes(total);
    if total < MIN_LEN as u64 {
        return Err(format!(
            "serialized FMU state is corrupt: record length {total} is below the minimum {MIN_LEN}"
        ));
    }
    if total > buf.len() as u64 {
        return Err(format!(
            "serialized FMU state truncated: the record has {total} bytes, the buffer only {}",
            buf.len()
        ));
    }
    // total <= buf.len(), so it fits in usize.
    let rec = &buf[..total as usize];
    let body = &rec[..rec.len() - 4];
    let stored = u32::from_le_bytes([
        rec[rec.len() - 4],
        rec[rec.len() - 3],
        rec[rec.len() - 2],
        rec[rec.len() - 1],
    ]);
    let actual = crc32(body);
    if stored != actual {
        return Err(format!(
            "serialized FMU state is corrupt: checksum {stored:#010x} stored, {actual:#010x} computed"
        ));
    }
    let mut c = Cursor { b: body, pos: 20 };
    let guid_len = c.u32("GUID length")? as usize;
    let guid = c.take(guid_len, "GUID")?;
    if guid != expected_guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to the FMU with GUID \"{}\", this FMU's GUID is \"{expected_guid}\"",
            String::from_utf8_lossy(guid)
        ));
    }
    let code = c.u8("state")?;
    let state = state_from_code(code)
        .ok_or_else(|| format!("serialized FMU state is corrupt: invalid FMI state code {code}"))?;
    let flags = c.u8("flags")?;
    if flags & !FLAGS_KNOWN != 0 {
        return Err(format!(
            "serialized FMU state is corrupt: unknown flag bits {flags:#04x}"
        ));
    }
    let time = c.f64("time")?;
    let start_time = c.f64("start time")?;
    let stop = c.f64("stop time")?;
    let tol = c.f64("tolerance")?;
    if !time.is_finite() || !start_time.is_finite() {
        return Err("serialized FMU state is corrupt: non-finite time".into());
    }
    let stop_time = if flags & FLAG_STOP != 0 {
        if !stop.is_finite() {
            return Err("serialized FMU state is corrupt: non-finite stop time".into());
        }
        Some(stop)
    } else {
        None
    };
    let tolerance = if flags & FLAG_TOL != 0 {
        if !(tol.is_finite() && tol > 0.0) {
            return Err("serialized FMU state is corrupt: invalid tolerance".into());
        }
        Some(tol)
    } else {
        None
    };
    let payload_len = c.u64("payload length")?;
    let remaining = (body.len() - c.pos) as u64;
    if payload_len != remaining {
        return Err(format!(
            "serialized FMU state is inconsistent: payload length {payload_len}, {remaining} bytes present"
        ));
    }
    let payload = &body[c.pos..];
    Ok((
        LayerState {
            state,
            time,
            start_time,
            stop_time,
            tolerance,
            setup_done: flags & FLAG_SETUP != 0,
            terminate_requested: flags & FLAG_TERMINATE != 0,
        },
        payload,
    ))
}

/// The serialised form of an FMU state: `model`'s payload in a record for `guid`
/// (`fmi2SerializeFMUstate`).
pub fn serialize<M: Fmi2Model>(guid: &str, layer: &LayerState, model: &M) -> Vec<u8> {
    let mut payload = Vec::new();
    model.serialize_state(&mut payload);
    encode(guid, layer, &payload)
}

/// Reads a serialised FMU state (`fmi2DeSerializeFMUstate`): the record's checks against
/// `guid`, then the model's own parser on a clone of `current` (the instance's model). Any
/// byte sequence gives `Ok` or `Err`, never a panic.
pub fn deserialize<M: Fmi2Model>(
    buf: &[u8],
    guid: &str,
    current: &M,
) -> Result<(LayerState, M), String> {
    let (layer, payload) = decode(buf, guid)?;
    let mut model = current.clone();
    model
        .deserialize_state(payload)
        .map_err(|e| format!("the model rejected the serialized state: {e}"))?;
    Ok((layer, model))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LayerState {
        LayerState {
            state: State::StepComplete,
            time: 1.25,
            start_time: 0.5,
            stop_time: Some(10.0),
            tolerance: None,
            setup_done: true,
            terminate_requested: false,
        }
    }

    #[test]
    fn crc32_check_value() {
        // The standard check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn roundtrip() {
        let bytes = encode("{guid}", &sample(), b"payload");
        let (layer, payload) = decode(&bytes, "{guid}").unwrap();
        assert_eq!(layer, sample());
        assert_eq!(payload, b"payload");
        // Extra bytes after the record are ignored.
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0xAA; 16]);
        assert!(decode(&longer, "{guid}").is_ok());
    }

    #[test]
    fn every_truncation_and_every_bit_flip_is_rejected() {
        let bytes = encode("{guid}", &sample(), b"some model payload");
        for n in 0..bytes.len() {
            assert!(decode(&bytes[..n], "{guid}").is_err(), "truncated to {n}");
        }
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                assert!(decode(&b, "{guid}").is_err(), "flip byte {i} bit {bit}");
            }
        }
    }

    #[test]
    fn foreign_guid_and_version_rejected_even_with_valid_checksum() {
        let bytes = encode("{other}", &sample(), b"x");
        let e = decode(&bytes, "{guid}").unwrap_err();
        assert!(e.contains("{other}") && e.contains("{guid}"), "{e}");

        let mut v2 = encode("{guid}", &sample(), b"x");
        v2[8] = 2;
        let n = v2.len();
        let crc = crc32(&v2[..n - 4]);
        v2[n - 4..].copy_from_slice(&crc.to_le_bytes());
        let e = decode(&v2, "{guid}").unwrap_err();
        assert!(e.contains("version 2"), "{e}");
    }

    #[test]
    fn random_buffers_rejected() {
        // A small xorshift generator: deterministic, no dependency.
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for len in [0usize, 1, 7, 8, 19, 20, 64, 200, 1000] {
            for _ in 0..50 {
                let mut b: Vec<u8> = (0..len).map(|_| next() as u8).collect();
                assert!(decode(&b, "{guid}").is_err());
                // Even with our magic and version in front.
                if len >= 12 {
                    b[..8].copy_from_slice(&SERIAL_MAGIC);
                    b[8..12].copy_from_slice(&1u32.to_le_bytes());
                    assert!(decode(&b, "{guid}").is_err());
                }
            }
        }
    }
}
