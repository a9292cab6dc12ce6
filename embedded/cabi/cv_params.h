/* The embedded test vector (c_vector.h, bit patterns) as the C ABI takes it: floats, the
 * tables and each DG's cascade_params. Shared by the host driver (test_ffi.c) and the
 * freestanding Cortex-M4F firmware (test_ffi_target.c): no libc. Include after c_vector.h and
 * cascade_controller.h. */
#ifndef CV_PARAMS_H
#define CV_PARAMS_H

#include <stdint.h>

/* The float with bit pattern `b`. */
static inline float f_of(uint32_t b)
{
    union {
        uint32_t u;
        float f;
    } x = {b};
    return x.f;
}

/* The dispatch table: currents, per-DG curves (row-major), their sums. */
static inline void cv_load_tables(float i_a[CV_K], float g_w[CV_N_DG * CV_K], float g_sum_w[CV_K])
{
    for (int j = 0; j < CV_K; j++) {
        i_a[j] = f_of(CV_I_A[j]);
        g_sum_w[j] = f_of(CV_G_SUM_W[j]);
    }
    for (int j = 0; j < CV_N_DG * CV_K; j++) {
        g_w[j] = f_of(CV_G_W[j]);
    }
}

/* DG `dg`'s parameters (the optimal scheme, no phase-rate term; the rest zero). */
static inline cascade_params params_of(int dg)
{
    cascade_params p = {0};
    p.index = (uint32_t)dg;
    p.scheme = CASCADE_SCHEME_OPTIMAL;
    p.v_pcc_v = f_of(CV_PARAMS[dg][0]);
    p.f_min_hz = f_of(CV_PARAMS[dg][1]);
    p.f_max_hz = f_of(CV_PARAMS[dg][2]);
    p.h_hz_per_pu = f_of(CV_PARAMS[dg][3]);
    p.s_base_va = f_of(CV_PARAMS[dg][4]);
    p.w_c_rad_s = f_of(CV_PARAMS[dg][5]);
    p.i_min_a = f_of(CV_PARAMS[dg][6]);
    p.phi_min = f_of(CV_PARAMS[dg][7]);
    return p;
}

#endif
