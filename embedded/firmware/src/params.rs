//! The f32 fields that the test vector also carries as bit patterns, in that order: the eight
//! of `controller::Params` (`PARAMS_BITS` in `vector.rs`, `CV_PARAMS` in `c_vector.h`), the
//! seven of `controller::InnerGains` (`INNER_GAINS_BITS`, `CV_INNER_GAINS`) and the two of
//! `controller::LineDrop` (`LINE_DROP_BITS`, `CV_LINE_DROP`). The firmware checks its literals
//! with them, and the host generator (`host/`, which includes this file) writes the bit
//! patterns with them.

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

/// `g`'s floats in the order of `INNER_GAINS_BITS` (the fields' order).
pub fn gain_floats(g: &controller::InnerGains<f32>) -> [f32; 7] {
    [
        g.kp_v_a_per_v,
        g.kr_v_a_per_vs,
        g.w_r_rad_s,
        g.kp_i_v_per_a,
        g.k_ff_i,
        g.k_ff_v,
        g.u_max_v,
    ]
}

/// `l`'s floats in the order of `LINE_DROP_BITS`.
pub fn line_floats(l: &controller::LineDrop<f32>) -> [f32; 2] {
    [l.r_ohm, l.l_h]
}
