/*
 * cascade_controller.h — C ABI of the cascade-fmu controller core: one DG's control law of
 * the cascaded-inverter economic sharing scheme (Li et al., eqs. 8–9, 17–19), in single
 * precision, for firmware written in C. Link with libcascade_controller.a (the controller-ffi
 * crate; no heap, no global state, no libc needed).
 *
 * Hand-written; embedded/check.sh checks it against the Rust side (struct sizes,
 * alignments, field offsets and types, constants, every function's type).
 *
 * Contract:
 *  - A cascade_ctrl is caller-owned storage. Until cascade_ctrl_init has succeeded on it, it
 *    must be all zero (static storage, or `cascade_ctrl c = {0};`), so that the other calls
 *    can return CASCADE_ERR_NOT_INIT instead of reading garbage.
 *  - The tables given to cascade_ctrl_init are borrowed, not copied: keep them valid and
 *    unchanged while the controller is in use (typically `static const` in flash).
 *  - Calls on one cascade_ctrl must not overlap (one controller per DG, no locking).
 *  - Every pointer is checked for NULL and alignment; no call panics, allocates or blocks.
 *  - Units are SI and in the names: A RMS, W, var, V RMS, Hz, rad/s, turns (1 turn = 2π rad).
 *
 * Two paths per sample (one DG, one cascade_ctrl):
 *  - phasor-style: cascade_ctrl_step with the measured I (A RMS), P, Q;
 *  - EMT / firmware: cascade_unit_step with the instantaneous samples v_o, i_f, i_o: the law
 *    through its front end (SOGIs), then the line-drop compensation and the double loop
 *    (PR voltage loop, P current loop, one-sample computation delay), whose bridge voltage
 *    command it returns. A cascade_unit (caller-owned, all zero until cascade_unit_init
 *    succeeded, same rules as a cascade_ctrl) holds that path's states.
 */
#ifndef CASCADE_CONTROLLER_H
#define CASCADE_CONTROLLER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CASCADE_ABI_VERSION 2

/* Return codes. */
#define CASCADE_OK 0
#define CASCADE_ERR_NULL (-1)     /* a required pointer is NULL */
#define CASCADE_ERR_ALIGN (-2)    /* a pointer is not aligned for its type */
#define CASCADE_ERR_NOT_INIT (-3) /* the cascade_ctrl was not set up by cascade_ctrl_init */
#define CASCADE_ERR_TABLE (-4)    /* tables refused: k < 2, currents not increasing, values
                                     negative or not finite, sums not the row sums */
#define CASCADE_ERR_PARAM (-5)    /* a parameter or dt_s not finite or out of range */
#define CASCADE_ERR_INDEX (-6)    /* index is not a row of the tables (optimal scheme) */
#define CASCADE_ERR_SIZE (-7)     /* k * n floats do not fit in memory */
#define CASCADE_ERR_SCHEME (-8)   /* scheme is not a CASCADE_SCHEME_* value */
/* cascade_unit_init: the value refused, by name (dt_s: CASCADE_ERR_PARAM). */
#define CASCADE_ERR_KP_V (-9)    /* kp_v_a_per_v not finite or negative */
#define CASCADE_ERR_KR_V (-10)   /* kr_v_a_per_vs not finite or negative (or 2 kr overflows) */
#define CASCADE_ERR_W_R (-11)    /* w_r_rad_s not finite or negative (or w_r dt overflows) */
#define CASCADE_ERR_KP_I (-12)   /* kp_i_v_per_a not finite or not positive */
#define CASCADE_ERR_K_FF_I (-13) /* k_ff_i not in [0, 1] */
#define CASCADE_ERR_K_FF_V (-14) /* k_ff_v not in [0, 1] */
#define CASCADE_ERR_U_MAX (-15)  /* u_max_v NaN or not positive (+Inf: no limit) */
#define CASCADE_ERR_R_LINE (-16) /* r_line_ohm not finite or negative */
#define CASCADE_ERR_L_LINE (-17) /* l_line_h not finite or negative */

/* cascade_params.scheme */
#define CASCADE_SCHEME_OPTIMAL 0      /* phi_i = g_i(I) / sum_j g_j(I): the paper's scheme */
#define CASCADE_SCHEME_PROPORTIONAL 1 /* fixed share phi_fixed (the baseline) */

/* Bits of cascade_out.flags / cascade_state.flags: what the guards did in the last step. */
#define CASCADE_FLAG_LOW_CURRENT 1    /* I < i_min_a: phi evaluated at i_min_a */
#define CASCADE_FLAG_ABOVE_TABLE 2    /* I above the last table point: units at their limits */
#define CASCADE_FLAG_BAD_CURRENT 4    /* I negative or not finite: last valid value held */
#define CASCADE_FLAG_BAD_POWER 8      /* P or Q not finite: filter held */
#define CASCADE_FLAG_POWER_CLAMPED 16 /* |P| or |Q| above 1e12: clamped */
#define CASCADE_FLAG_PHI_FLOOR 32     /* phi < phi_min: the frequency law used phi_min */
#define CASCADE_FLAG_FREQ_HIGH 64     /* frequency law above f_max_hz: clamped */
#define CASCADE_FLAG_FREQ_LOW 128     /* frequency law below f_min_hz: clamped */

/* One DG's law parameters. */
typedef struct cascade_params {
    uint32_t index;    /* position of this DG in the string, 0-based: its row of g_w */
    uint32_t scheme;   /* CASCADE_SCHEME_OPTIMAL or CASCADE_SCHEME_PROPORTIONAL */
    float phi_fixed;   /* share for CASCADE_SCHEME_PROPORTIONAL, in (0, 1]; else ignored */
    float v_pcc_v;     /* rated PCC voltage, V RMS */
    float f_min_hz;    /* lowest frequency, Hz */
    float f_max_hz;    /* highest frequency, Hz */
    float h_hz_per_pu; /* frequency gain h, Hz per unit of s_base_va (paper: 0.1) */
    float s_base_va;   /* base power of the per-unit frequency law, VA (paper: 1000) */
    float w_c_rad_s;   /* cut-off of the power filters, rad/s (paper: 100 pi) */
    float i_min_a;     /* minimum-current guard, A RMS */
    float phi_min;     /* floor of phi in the frequency law, in (0, 1] */
    float k_psi;       /* optional phase-rate term: gain in [0, 1); 0 = off (paper's law) */
    float w_psi_rad_s; /* phase-rate term: angle filter cut-off, rad/s (ignored when off) */
} cascade_params;

/* The law's whole state: save and restore it with get/set_state. */
typedef struct cascade_state {
    float theta_turns;    /* phase of the reference, turns in [0, 1) */
    float theta_lo_turns; /* rounding error of theta carried to the next step */
    float p_f_w;          /* filtered active power, W */
    float q_f_w;          /* filtered reactive power, var */
    float i_a;            /* last valid current measurement, A RMS */
    float phi;            /* share in force */
    uint32_t flags;       /* CASCADE_FLAG_* of the last step's measurements */
    float psi_f_rad;      /* phase-rate term: filtered power angle, rad (0 when off) */
    float psi_err_rad;    /* phase-rate term: last angle error, rad (0 when off) */
    uint32_t psi_valid;   /* phase-rate term: 1 when psi_f_rad holds an angle */
} cascade_state;

/* Outputs of a step. */
typedef struct cascade_out {
    float f_hz;        /* frequency, within [f_min_hz, f_max_hz] */
    float omega_rad_s; /* 2 pi f */
    float theta_turns; /* phase, turns in [0, 1) */
    float theta_rad;   /* phase, rad in [0, 2 pi) */
    float v_ref_rms_v; /* amplitude of the voltage reference phi * V_PCC, V RMS */
    float v_ref_v;     /* instantaneous reference sqrt(2) V_ref sin(theta), V */
    float sin_theta;   /* sin and cos of the phase */
    float cos_theta;
    float phi;         /* share phi_i */
    float p_f_w;       /* filtered powers, W and var */
    float q_f_w;
    uint32_t flags;    /* CASCADE_FLAG_* */
} cascade_out;

/* Opaque storage for one controller (all zero until cascade_ctrl_init succeeded). */
#define CASCADE_CTRL_SIZE 256
typedef struct cascade_ctrl {
    uint64_t opaque[CASCADE_CTRL_SIZE / 8];
} cascade_ctrl;

/* CASCADE_ABI_VERSION of the linked library. */
uint32_t cascade_abi_version(void);

/* Sets up *ctrl for one DG: *params, the dispatch tables and the step dt_s (s). The tables
 * are i_a[k] (string current at the breakpoints, A RMS, increasing), g_w[n * k] (n rows of k
 * powers, W; row j = DG j) and g_sum_w[k] (the row sums, W), all borrowed (see above). The
 * phase starts at 0 (use cascade_ctrl_set_state for another one). On failure *ctrl is left
 * not set up. */
int cascade_ctrl_init(cascade_ctrl *ctrl, const cascade_params *params, const float *i_a,
                      const float *g_w, const float *g_sum_w, size_t k, size_t n, float dt_s);

/* One sample: the measured string current (A RMS), own active (W) and reactive (var) power,
 * held over the step; the new outputs go to *out. Any input values, NaN and Inf included,
 * give finite outputs. */
int cascade_ctrl_step(cascade_ctrl *ctrl, float i_rms_a, float p_w, float q_var, cascade_out *out);

/* The outputs of the present state, without a step. */
int cascade_ctrl_output(const cascade_ctrl *ctrl, cascade_out *out);

/* Copies the whole state out (save) / replaces it (restore). Any values are accepted by
 * set_state: the next step replaces non-finite filter, phase and current values by zero. */
int cascade_ctrl_get_state(const cascade_ctrl *ctrl, cascade_state *state);
int cascade_ctrl_set_state(cascade_ctrl *ctrl, const cascade_state *state);

/* --- The DG unit: EMT / firmware path --------------------------------------------------- */

/* The double loop's gains (controller::InnerGains):
 *   i_ref = kp_v e + 2 kr x1 + k_ff_i i_o,  x1 = s/(s^2 + 2 w_r s + w^2) e,  e = v_ref - v_o
 *   u     = kp_i (i_ref - i_f) + k_ff_v v_o,  limited to +-u_max_v
 * with the resonance at the DG's own frequency w = omega_rad_s of the law. */
typedef struct cascade_inner_gains {
    float kp_v_a_per_v;  /* voltage loop, proportional, A/V, >= 0 */
    float kr_v_a_per_vs; /* voltage loop, resonant, A/(V s), >= 0 */
    float w_r_rad_s;     /* damping of the resonance, rad/s, >= 0 (0: ideal resonator) */
    float kp_i_v_per_a;  /* current loop, proportional, V/A, > 0 */
    float k_ff_i;        /* feed-forward of i_o into the current reference, [0, 1] */
    float k_ff_v;        /* feed-forward of v_o into the bridge command, [0, 1] */
    float u_max_v;       /* bridge voltage limit, V peak, > 0; INFINITY: no limit */
} cascade_inner_gains;

/* The unit's whole state: save and restore it with cascade_unit_get/set_state. */
typedef struct cascade_unit_state {
    float x1_vs;        /* resonator states, V s */
    float x2_vs;
    float u_next_v;     /* command computed at the last sample, applied over the next, V */
    uint32_t saturated; /* 1: the last command hit +-u_max_v (the resonator held) */
    float v_alpha_v;    /* front end: output voltage SOGI (signal, 90-degree-lagging copy), V */
    float v_beta_v;
    float i_alpha_a;    /* front end: output current SOGI, A */
    float i_beta_a;
} cascade_unit_state;

/* Opaque storage for one DG unit (all zero until cascade_unit_init succeeded). */
#define CASCADE_UNIT_SIZE 128
typedef struct cascade_unit {
    uint64_t opaque[CASCADE_UNIT_SIZE / 8];
} cascade_unit;

/* Sets up *unit: the double loop's gains *gains, the DG's own line (r_line_ohm, l_line_h;
 * both 0: no line-drop compensation) and the sample period dt_s (s), the same as the
 * cascade_ctrl's. States start at zero: the first step's bridge command is 0. On failure *unit
 * is left not set up and the code names the refused value (CASCADE_ERR_KP_V ...
 * CASCADE_ERR_L_LINE; CASCADE_ERR_PARAM for dt_s). */
int cascade_unit_init(cascade_unit *unit, const cascade_inner_gains *gains, float r_line_ohm,
                      float l_line_h, float dt_s);

/* One sample, taken at the same instant: the DG's output voltage v_o_v (V), filter inductor
 * current i_f_a (A) and output current i_o_a (A; in the string, the string current). The law
 * in *ctrl steps with v_o and i_o through the front end, the unit adds the line's drop to its
 * reference and runs the double loop. The law's outputs go to *out, the bridge voltage to
 * apply over the present sample (V; computed at the last sample: the one-sample computation
 * delay) to *u_v. Any input values, NaN and Inf included, give finite outputs.
 * CASCADE_ERR_PARAM (nothing changes) if unit and ctrl have different sample periods. */
int cascade_unit_step(cascade_ctrl *ctrl, cascade_unit *unit, float v_o_v, float i_f_a,
                      float i_o_a, cascade_out *out, float *u_v);

/* Copies the unit's whole state out (save) / replaces it (restore). Any values are accepted by
 * set_state: non-finite values become 0 and u_next_v is limited to +-u_max_v. */
int cascade_unit_get_state(const cascade_unit *unit, cascade_unit_state *state);
int cascade_unit_set_state(cascade_unit *unit, const cascade_unit_state *state);

#ifdef __cplusplus
}
#endif

#endif /* CASCADE_CONTROLLER_H */
