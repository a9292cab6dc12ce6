/* Bare-metal C firmware for the Cortex-M4F (qemu -M mps2-an386) that drives the controller
 * through the C ABI (libcascade_controller.a for thumbv7em-none-eabihf) over the embedded test
 * vectors and writes every output's raw bits to host files through semihosting, as the Rust
 * firmware does: the law (cascade_ctrl_step over meas.bin, 12 little-endian words per step and
 * DG, c-target-out.bin) and the DG unit (cascade_unit_step: law, front end, line drop, double
 * loop over emt.bin, 13 words, c-target-emt-out.bin); check.sh compares them with the Rust
 * x86_64 f32 runs. Freestanding: no libc, no heap.
 *
 * Exit status: 0 ok; 2 an init failed; 3 a step failed; 5 an output file failed; 99 a fault.
 *
 * Build: arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2
 *   -ffreestanding -nostdlib -DCV_MEAS_FILE='"…/meas.bin"' -DCV_EMT_FILE='"…/emt.bin"' -I…
 *   -T firmware/link.x … -lgcc
 * (the linker script is the Rust firmware's: same memory map and section names). */
#include <stddef.h>
#include <stdint.h>

#include "c_vector.h"
#include "cascade_controller.h"
#include "cv_params.h"

/* The measurement vector (f32 I, P, Q per step and DG), straight from the generator's file. */
__asm__(".section .rodata.cv_meas,\"a\",%progbits\n"
        ".balign 4\n"
        ".global cv_meas\n"
        "cv_meas:\n"
        ".incbin \"" CV_MEAS_FILE "\"\n"
        ".global cv_meas_end\n"
        "cv_meas_end:\n"
        ".text\n");
extern const float cv_meas[];
extern const char cv_meas_end[];

/* The EMT samples (f32 v_o, i_f, i_o per step and DG). */
__asm__(".section .rodata.cv_emt,\"a\",%progbits\n"
        ".balign 4\n"
        ".global cv_emt\n"
        "cv_emt:\n"
        ".incbin \"" CV_EMT_FILE "\"\n"
        ".global cv_emt_end\n"
        "cv_emt_end:\n"
        ".text\n");
extern const float cv_emt[];
extern const char cv_emt_end[];

/* --- semihosting ----------------------------------------------------------------------- */
static int sh_call(int op, const void *block)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = block;
    __asm__ volatile("bkpt #0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static __attribute__((noreturn)) void sh_exit(int code)
{
    const uint32_t block[2] = {0x20026u, (uint32_t)code}; /* ADP_Stopped_ApplicationExit */
    sh_call(0x20, block);                                 /* SYS_EXIT_EXTENDED */
    for (;;) {
    }
}

static size_t c_strlen(const char *s)
{
    size_t n = 0;
    while (s[n]) {
        n++;
    }
    return n;
}

static int sh_open(const char *name, int mode)
{
    const uint32_t block[3] = {(uint32_t)name, (uint32_t)mode, (uint32_t)c_strlen(name)};
    return sh_call(0x01, block); /* SYS_OPEN */
}

static int sh_write(int h, const void *buf, size_t len)
{
    const uint32_t block[3] = {(uint32_t)h, (uint32_t)buf, (uint32_t)len};
    return sh_call(0x05, block); /* SYS_WRITE: bytes not written */
}

static void sh_close(int h)
{
    const uint32_t block[1] = {(uint32_t)h};
    sh_call(0x02, block);
}

static void sh_puts(const char *s)
{
    int h = sh_open(":tt", 4);
    if (h >= 0) {
        sh_write(h, s, c_strlen(s));
        sh_close(h);
    }
}

/* --- start-up ---------------------------------------------------------------------------- */
int c_main(void);

__attribute__((naked, noreturn)) void cascade_reset(void)
{
    __asm__ volatile("ldr r0, =0xE000ED88\n" /* CPACR: enable CP10/CP11 (the FPU) */
                     "ldr r1, [r0]\n"
                     "orr r1, r1, #0x00F00000\n"
                     "str r1, [r0]\n"
                     "dsb\n"
                     "isb\n"
                     "ldr r0, =__sdata\n"
                     "ldr r1, =__edata\n"
                     "ldr r2, =__sidata\n"
                     "1: cmp r0, r1\n"
                     "bhs 2f\n"
                     "ldr r3, [r2], #4\n"
                     "str r3, [r0], #4\n"
                     "b 1b\n"
                     "2: ldr r0, =__sbss\n"
                     "ldr r1, =__ebss\n"
                     "movs r2, #0\n"
                     "3: cmp r0, r1\n"
                     "bhs 4f\n"
                     "str r2, [r0], #4\n"
                     "b 3b\n"
                     "4: bl c_main\n"
                     "bl sh_exit_from_asm\n"
                     ".ltorg\n");
}

__attribute__((used, noreturn)) void sh_exit_from_asm(int code) { sh_exit(code); }

static __attribute__((noreturn)) void fault(void)
{
    sh_puts("c-target: fault\n");
    sh_exit(99);
}

__attribute__((used, section(".vector_table.exceptions"))) void (*const CASCADE_VECTORS[15])(void) = {
    cascade_reset, fault, fault, fault, fault, fault, 0, 0, 0, 0, fault, fault, 0, fault, fault,
};

/* --- the test ---------------------------------------------------------------------------- */
static float i_a[CV_K], g_w[CV_N_DG * CV_K], g_sum_w[CV_K];
static cascade_ctrl ctrl[CV_N_DG]; /* .bss: all zero, as the ABI asks */
static cascade_unit unit[CV_N_DG];
static uint32_t buf[1300];         /* 100 records of 13 words (or 108 of 12) */

/* Not inlined: one call site of cascade_ctrl_step for the instruction-counting plugin. */
__attribute__((noinline)) static int step_one(cascade_ctrl *c, const float *m, cascade_out *o)
{
    int r = cascade_ctrl_step(c, m[0], m[1], m[2], o);
    __asm__ volatile("" ::: "memory"); /* keeps the call a call (no tail call) */
    return r;
}

/* The same for cascade_unit_step. */
__attribute__((noinline)) static int step_unit_one(cascade_ctrl *c, cascade_unit *u,
                                                   const float *x, cascade_out *o, float *cmd)
{
    int r = cascade_unit_step(c, u, x[0], x[1], x[2], o, cmd);
    __asm__ volatile("" ::: "memory");
    return r;
}

static inline cascade_inner_gains gains_of(void)
{
    cascade_inner_gains g;
    g.kp_v_a_per_v = f_of(CV_INNER_GAINS[0]);
    g.kr_v_a_per_vs = f_of(CV_INNER_GAINS[1]);
    g.w_r_rad_s = f_of(CV_INNER_GAINS[2]);
    g.kp_i_v_per_a = f_of(CV_INNER_GAINS[3]);
    g.k_ff_i = f_of(CV_INNER_GAINS[4]);
    g.k_ff_v = f_of(CV_INNER_GAINS[5]);
    g.u_max_v = f_of(CV_INNER_GAINS[6]);
    return g;
}

/* The DG unit over the EMT vector, fresh controllers. */
static int run_unit(void)
{
    const cascade_inner_gains g = gains_of();
    for (int d = 0; d < CV_N_DG; d++) {
        cascade_params p = params_of(d);
        if (cascade_ctrl_init(&ctrl[d], &p, i_a, g_w, g_sum_w, CV_K, CV_N_DG, f_of(CV_DT_S)) !=
                CASCADE_OK ||
            cascade_unit_init(&unit[d], &g, f_of(CV_LINE_DROP[d][0]), f_of(CV_LINE_DROP[d][1]),
                              f_of(CV_DT_S)) != CASCADE_OK) {
            return 2;
        }
    }
    int h = sh_open("c-target-emt-out.bin", 5); /* "wb" */
    if (h < 0) {
        return 5;
    }
    size_t records = (size_t)(cv_emt_end - (const char *)cv_emt) / 12, used = 0;
    int ok = records == (size_t)CV_N_STEPS * CV_N_DG;
    for (size_t r = 0; r < records; r++) {
        cascade_out o;
        float cmd;
        if (step_unit_one(&ctrl[r % CV_N_DG], &unit[r % CV_N_DG], &cv_emt[3 * r], &o, &cmd) !=
            CASCADE_OK) {
            return 3;
        }
        __builtin_memcpy(&buf[used], &o, sizeof o); /* field order = record order */
        __builtin_memcpy(&buf[used + sizeof o / 4], &cmd, sizeof cmd);
        used += CV_EMT_WORDS;
        if (used + CV_EMT_WORDS > sizeof buf / sizeof buf[0] || r + 1 == records) {
            ok &= sh_write(h, buf, 4 * used) == 0;
            used = 0;
        }
    }
    sh_close(h);
    sh_puts(ok ? "c-target: EMT vector done\n" : "c-target: EMT output write failed\n");
    return ok ? 0 : 5;
}

int c_main(void)
{
    cv_load_tables(i_a, g_w, g_sum_w);
    for (int d = 0; d < CV_N_DG; d++) {
        cascade_params p = params_of(d);
        if (cascade_ctrl_init(&ctrl[d], &p, i_a, g_w, g_sum_w, CV_K, CV_N_DG, f_of(CV_DT_S)) !=
            CASCADE_OK) {
            return 2;
        }
    }
    int h = sh_open("c-target-out.bin", 5); /* "wb" */
    if (h < 0) {
        return 5;
    }
    size_t records = (size_t)(cv_meas_end - (const char *)cv_meas) / 12, used = 0;
    int ok = records == (size_t)CV_N_STEPS * CV_N_DG;
    for (size_t r = 0; r < records; r++) {
        cascade_out o;
        if (step_one(&ctrl[r % CV_N_DG], &cv_meas[3 * r], &o) != CASCADE_OK) {
            return 3;
        }
        __builtin_memcpy(&buf[used], &o, sizeof o); /* field order = record order */
        used += sizeof o / 4;
        if (used + CV_WORDS > sizeof buf / sizeof buf[0] || r + 1 == records) {
            ok &= sh_write(h, buf, 4 * used) == 0;
            used = 0;
        }
    }
    sh_close(h);
    sh_puts(ok ? "c-target: vector done\n" : "c-target: output write failed\n");
    return ok ? run_unit() : 5;
}
