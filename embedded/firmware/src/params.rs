//! The eight f32 fields of `controller::Params` that the test vector also carries as bit
//! patterns (`PARAMS_BITS` in `vector.rs`, `CV_PARAMS` in `c_vector.h`), in that order: the
//! firmware checks its literals with it, and the host generator (`host/`, which includes this
//! file) writes the bit patterns with it.

/// `p`'s floats in the order of `PARAMS_BITS`.
pub fn param_floats(p: &controller::Params<f32>) -> [f32; 8] {
    [
        p.v_pcc_v,
        p.f_min_hz,
        p.f_max_hz,
        p.h_hz_per_pu,
        p.s_base_va,
        p.w_c_rad_s,
        p.i_min_a,
        p.phi_min,
    ]
}
