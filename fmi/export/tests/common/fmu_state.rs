//! FMU state: get/set, serialisation, corrupt buffers, reset.

use std::ptr;

use super::*;

fn configured(api: &Api, name: &str) -> Fmu {
    let f = Fmu::named(api, name, false);
    assert_eq!(f.set_real(VR_K, 0.7), fmi2OK);
    assert_eq!(f.set_real(VR_X0, 2.0), fmi2OK);
    assert_eq!(f.set_string(VR_LABEL, "configured"), fmi2OK);
    f.init();
    assert_eq!(f.set_real(VR_U, 0.3), fmi2OK);
    f
}

pub fn get_set_reproduces_bitwise(api: &Api) {
    let f = configured(api, "a");
    f.run(0.0, 0.1, 5);
    let s = f.get_state();
    let first = f.run(0.5, 0.1, 5);
    let steps_first = f.integer(VR_STEPS);
    // Change inputs and parameters after the snapshot: the restore must undo them.
    assert_eq!(f.set_real(VR_U, 9.0), fmi2OK);
    assert_eq!(f.set_real(VR_GAIN, 3.0), fmi2OK);
    assert_eq!(f.set_state(s), fmi2OK);
    // The FMU time came back too: the next step must start at 0.5.
    assert_eq!(
        f.real_status(fmi2LastSuccessfulTime).1.to_bits(),
        0.5f64.to_bits()
    );
    assert_eq!(f.real(VR_GAIN), 1.0);
    let second = f.run(0.5, 0.1, 5);
    assert_eq!(first, second);
    assert_eq!(f.integer(VR_STEPS), steps_first);
    // A state taken before initialisation brings back the instantiated state.
    let g = Fmu::new(api);
    let early = g.get_state();
    g.init();
    assert_eq!(g.set_state(early), fmi2OK);
    assert_eq!(g.step(0.0, 0.1), fmi2Error);
    assert!(g.log.contains("not allowed in state instantiated"));
    assert_eq!(g.free_state(early), fmi2OK);
    assert_eq!(f.free_state(s), fmi2OK);
}

pub fn state_from_another_instance(api: &Api) {
    let a = configured(api, "a");
    a.run(0.0, 0.1, 5);
    let s = a.get_state();
    let cont_a = a.run(0.5, 0.1, 5);
    let b = Fmu::named(api, "b", false); // instantiated, different parameters
    assert_eq!(b.set_state(s), fmi2OK);
    assert_eq!(b.run(0.5, 0.1, 5), cont_a);
    assert_eq!(b.string(VR_LABEL), (fmi2OK, Some("configured".into())));
    assert_eq!(a.free_state(s), fmi2OK);
}

pub fn get_state_reuses_pointer(api: &Api) {
    let f = configured(api, "a");
    let mut s = f.get_state();
    let before = s;
    f.run(0.0, 0.1, 3);
    // SAFETY: `s` is a state of this FMU.
    assert_eq!(unsafe { (api.get_fmu_state)(f.c, &mut s) }, fmi2OK);
    assert_eq!(s, before, "a non-NULL *FMUstate is updated in place");
    let after = f.run(0.3, 0.1, 2);
    assert_eq!(f.set_state(s), fmi2OK);
    assert_eq!(f.run(0.3, 0.1, 2), after);
    assert_eq!(f.free_state(s), fmi2OK);
    // Freeing a NULL state is a no-op.
    assert_eq!(f.free_state(ptr::null_mut()), fmi2OK);
}

pub fn serialize_roundtrip_bitwise(api: &Api) {
    let a = configured(api, "a");
    a.run(0.0, 0.1, 4);
    let s = a.get_state();
    let bytes = a.serialize(s);
    assert_eq!(&bytes[..8], b"CFMU2ST\0");
    // Serialising the same state twice gives the same bytes.
    assert_eq!(a.serialize(s), bytes);
    let cont = a.run(0.4, 0.1, 6);
    // Into the same instance ...
    let (st, s2) = a.deserialize(&bytes);
    assert_eq!(st, fmi2OK, "{:?}", a.log.messages());
    assert_eq!(a.set_state(s2), fmi2OK);
    assert_eq!(a.run(0.4, 0.1, 6), cont);
    // ... and into a fresh one.
    let b = Fmu::named(api, "b", false);
    let (st, s3) = b.deserialize(&bytes);
    assert_eq!(st, fmi2OK, "{:?}", b.log.messages());
    assert_eq!(b.set_state(s3), fmi2OK);
    assert_eq!(b.run(0.4, 0.1, 6), cont);
    // The deserialised state serialises to the same bytes.
    assert_eq!(b.serialize(s3), bytes);
    // A larger buffer is fine for both directions.
    let mut big = bytes.clone();
    big.extend_from_slice(&[0xEE; 32]);
    let (st, s4) = b.deserialize(&big);
    assert_eq!(st, fmi2OK);
    for st in [s, s2] {
        assert_eq!(a.free_state(st), fmi2OK);
    }
    for st in [s3, s4] {
        assert_eq!(b.free_state(st), fmi2OK);
    }
}

pub fn serialize_buffer_too_small(api: &Api) {
    let f = Fmu::ready(api);
    let s = f.get_state();
    let n = f.serialize(s).len();
    let mut buf = vec![0u8; n - 1];
    // SAFETY: buffer of n - 1 bytes.
    let st = unsafe { (api.serialize_fmu_state)(f.c, s, buf.as_mut_ptr().cast(), n - 1) };
    assert_eq!(st, fmi2Error);
    assert!(f.log.contains(&format!(
        "the buffer has {} bytes, the serialized state needs {n}",
        n - 1
    )));
    assert!(buf.iter().all(|b| *b == 0), "nothing written");
}

pub fn corrupt_truncated_random_buffers_rejected(api: &Api) {
    let a = configured(api, "a");
    a.run(0.0, 0.1, 2);
    let s = a.get_state();
    let bytes = a.serialize(s);
    // DeSerialize is allowed in the error state, so one instance can take every attempt.
    let f = Fmu::ready(api);
    let mut rejected = 0;
    for n in 0..bytes.len() {
        let (st, p) = f.deserialize(&bytes[..n]);
        assert_eq!(st, fmi2Error, "truncated to {n}");
        assert!(p.is_null());
        rejected += 1;
    }
    for i in 0..bytes.len() {
        for bit in [0u8, 3, 7] {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            let (st, p) = f.deserialize(&b);
            assert_eq!(st, fmi2Error, "byte {i} bit {bit}");
            assert!(p.is_null());
            rejected += 1;
        }
    }
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    for len in [1usize, 16, 64, 256, 4096] {
        for _ in 0..20 {
            let b: Vec<u8> = (0..len)
                .map(|_| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    seed as u8
                })
                .collect();
            assert_eq!(f.deserialize(&b).0, fmi2Error);
            rejected += 1;
        }
    }
    assert_eq!(rejected, bytes.len() * 4 + 5 * 20);
    let msgs = f.log.messages();
    assert!(msgs.iter().any(|m| m.contains("truncated")));
    assert!(msgs.iter().any(|m| m.contains("checksum")));
    assert!(msgs.iter().any(|m| m.contains("magic")));
    // The original still works.
    let (st, p) = f.deserialize(&bytes);
    assert_eq!(st, fmi2OK);
    assert_eq!(f.free_state(p), fmi2OK);
    assert_eq!(a.free_state(s), fmi2OK);
}

/// Rewrites the CRC after an edit, to get past the checksum on purpose.
fn fix_crc(b: &mut [u8]) {
    let n = b.len();
    let crc = fmi_export::snapshot::crc32(&b[..n - 4]);
    b[n - 4..].copy_from_slice(&crc.to_le_bytes());
}

pub fn foreign_guid_and_version_rejected(api: &Api) {
    let f = Fmu::ready(api);
    let s = f.get_state();
    let bytes = f.serialize(s);
    // Another FMU's GUID (same length, one character changed), with a valid checksum.
    let guid_at = 24;
    assert_eq!(&bytes[guid_at..guid_at + GUID.len()], GUID.as_bytes());
    let mut other = bytes.clone();
    other[guid_at + 1] = if other[guid_at + 1] == b'0' {
        b'1'
    } else {
        b'0'
    };
    fix_crc(&mut other);
    assert_eq!(f.deserialize(&other).0, fmi2Error);
    assert!(
        f.log.contains("belongs to the FMU with GUID"),
        "{:?}",
        f.log.messages()
    );
    // A future format version.
    let mut v2 = bytes.clone();
    v2[8] = 2;
    fix_crc(&mut v2);
    assert_eq!(f.deserialize(&v2).0, fmi2Error);
    assert!(f.log.contains("format version 2"));
    // A model payload the model cannot parse (layer checks pass).
    let mut payload = bytes.clone();
    let n = payload.len();
    payload[n - 5] ^= 0xFF; // last byte of the payload: inside resourceDir's string or its length
    fix_crc(&mut payload);
    let (st, _) = f.deserialize(&payload);
    // Either the model rejects it or it decodes to a different, valid state; never a crash.
    assert!(st == fmi2Error || st == fmi2OK);
    // The instance is in the error state now; FreeFMUstate is allowed there.
    assert_eq!(f.free_state(s), fmi2OK);
}

pub fn foreign_state_pointers_rejected(api: &Api) {
    let f = Fmu::ready(api);
    let mut zeros = vec![0u64; 64];
    let p: fmi2FMUstate = zeros.as_mut_ptr().cast();
    assert_eq!(f.set_state(p), fmi2Error);
    assert!(f.log.contains("is not an FMU state of this FMU"));
    let mut q = p;
    // SAFETY: pointer to readable memory that is not a state.
    assert_eq!(unsafe { (api.free_fmu_state)(f.c, &mut q) }, fmi2Error);
    assert_eq!(q, p, "a foreign pointer is left alone");
    let mut size = 0usize;
    // SAFETY: as above.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.serialized_fmu_state_size)(f.c, p, &mut size) },
        fmi2Error
    );
    // GetFMUstate into a non-NULL foreign *FMUstate.
    let mut r = p;
    // SAFETY: as above.
    assert_eq!(unsafe { (api.get_fmu_state)(f.c, &mut r) }, fmi2Error);
    assert!(zeros.iter().all(|w| *w == 0));
    // A component pointer is not a state either.
    assert_eq!(f.set_state(f.c), fmi2Error);
}

pub fn restore_recovers_from_error(api: &Api) {
    let f = configured(api, "a");
    f.run(0.0, 0.1, 2);
    let s = f.get_state();
    let cont = f.run(0.2, 0.1, 3);
    assert_eq!(f.step(99.0, 0.1), fmi2Error);
    assert_eq!(f.set_state(s), fmi2OK);
    assert_eq!(f.run(0.2, 0.1, 3), cont);
    assert_eq!(f.free_state(s), fmi2OK);
}

pub fn reset_equals_fresh_instance(api: &Api) {
    let a = configured(api, "same");
    a.run(0.0, 0.1, 7);
    assert_eq!(a.terminate(), fmi2OK);
    assert_eq!(a.reset(), fmi2OK);
    let fresh = Fmu::named(api, "same", false);
    let sa = a.get_state();
    let sf = fresh.get_state();
    assert_eq!(
        a.serialize(sa),
        fresh.serialize(sf),
        "reset == fresh, byte for byte"
    );
    for f in [&a, &fresh] {
        assert_eq!(f.set_real(VR_K, 1.3), fmi2OK);
        f.init();
    }
    assert_eq!(a.run(0.0, 0.05, 20), fresh.run(0.0, 0.05, 20));
    assert_eq!(a.free_state(sa), fmi2OK);
    assert_eq!(fresh.free_state(sf), fmi2OK);
}
