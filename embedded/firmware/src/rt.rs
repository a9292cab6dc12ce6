//! Minimal Cortex-M4F start-up: vector table, a reset handler that enables the FPU and sets
//! up `.data`/`.bss` before any Rust code runs, and fault handlers that end the run with a
//! distinctive exit status.

use crate::sh;

// The reset handler is assembly so that no Rust code (which may use the FPU or statics)
// runs before CP10/CP11 are enabled and RAM is initialised.
core::arch::global_asm!(
    ".section .text.cascade_reset,\"ax\",%progbits",
    ".global cascade_reset",
    ".type cascade_reset,%function",
    ".thumb_func",
    "cascade_reset:",
    // CPACR (0xE000ED88): full access to CP10 and CP11, i.e. the FPU.
    "ldr r0, =0xE000ED88",
    "ldr r1, [r0]",
    "orr r1, r1, #0x00F00000",
    "str r1, [r0]",
    "dsb",
    "isb",
    // Copy .data from its load address in flash.
    "ldr r0, =__sdata",
    "ldr r1, =__edata",
    "ldr r2, =__sidata",
    "1:",
    "cmp r0, r1",
    "bhs 2f",
    "ldr r3, [r2], #4",
    "str r3, [r0], #4",
    "b 1b",
    "2:",
    // Zero .bss.
    "ldr r0, =__sbss",
    "ldr r1, =__ebss",
    "movs r2, #0",
    "3:",
    "cmp r0, r1",
    "bhs 4f",
    "str r2, [r0], #4",
    "b 3b",
    "4:",
    "bl cascade_main",
    "5:",
    "b 5b",
    ".ltorg",
    ".size cascade_reset, . - cascade_reset",
);

extern "C" {
    fn cascade_reset() -> !;
}

/// One entry of the vector table: a handler or a reserved (zero) word.
#[repr(C)]
pub union Vector {
    handler: unsafe extern "C" fn() -> !,
    reserved: usize,
}

/// Exit status of a run that ended in a fault (e.g. an FPU instruction with CP10 disabled).
pub const EXIT_FAULT: u32 = 99;

extern "C" fn fault() -> ! {
    sh::write_str("cascade-firmware: fault\n");
    sh::exit(EXIT_FAULT)
}

/// Entries 1..=15 of the vector table (entry 0, the initial stack pointer, comes from the
/// linker script).
#[link_section = ".vector_table.exceptions"]
#[no_mangle]
#[used]
pub static CASCADE_VECTORS: [Vector; 15] = [
    Vector {
        handler: cascade_reset,
    }, // Reset
    Vector { handler: fault }, // NMI
    Vector { handler: fault }, // HardFault
    Vector { handler: fault }, // MemManage
    Vector { handler: fault }, // BusFault
    Vector { handler: fault }, // UsageFault
    Vector { reserved: 0 },
    Vector { reserved: 0 },
    Vector { reserved: 0 },
    Vector { reserved: 0 },
    Vector { handler: fault }, // SVCall
    Vector { handler: fault }, // DebugMonitor
    Vector { reserved: 0 },
    Vector { handler: fault }, // PendSV
    Vector { handler: fault }, // SysTick
];
