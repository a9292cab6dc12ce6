/* Compile-time check of embedded/controller-ffi/include/cascade_controller.h against the Rust side:
 * ffi_layout.h is printed by `cargo test layout` in controller-ffi (sizes, alignments, field
 * offsets and types, constants, function types derived from the Rust signatures). Compiling
 * this file is the check; it has no code. Needs GCC (typeof, __builtin_types_compatible_p). */
#include <stddef.h>
#include <stdint.h>

#include "cascade_controller.h"
#include "ffi_layout.h"

#define CHECK_FIELD(S, F, T)                                                              \
    _Static_assert(offsetof(S, F) == RUST_OFFSETOF_##S##_##F, #S "." #F ": offset");       \
    _Static_assert(__builtin_types_compatible_p(__typeof__(((S *)0)->F), T), #S "." #F ": type");
#define CHECK_STRUCT(S)                                                                    \
    _Static_assert(sizeof(S) == RUST_SIZEOF_##S, #S ": size");                            \
    _Static_assert(_Alignof(S) == RUST_ALIGNOF_##S, #S ": alignment");
#define CHECK_CONST(C) _Static_assert((C) == RUST_##C, #C ": value");
#define CHECK_FN(F)                                                                        \
    _Static_assert(__builtin_types_compatible_p(__typeof__(&F), RUST_TYPEOF_##F), #F ": type");

RUST_CHECK_cascade_params(CHECK_FIELD)
RUST_CHECK_cascade_state(CHECK_FIELD)
RUST_CHECK_cascade_out(CHECK_FIELD)
RUST_CHECK_cascade_inner_gains(CHECK_FIELD)
RUST_CHECK_cascade_unit_state(CHECK_FIELD)
CHECK_STRUCT(cascade_params)
CHECK_STRUCT(cascade_state)
CHECK_STRUCT(cascade_out)
CHECK_STRUCT(cascade_ctrl)
CHECK_STRUCT(cascade_inner_gains)
CHECK_STRUCT(cascade_unit_state)
CHECK_STRUCT(cascade_unit)
RUST_CHECK_CONSTANTS(CHECK_CONST)
RUST_CHECK_FUNCTIONS(CHECK_FN)
_Static_assert(sizeof(int) == 4, "the ABI's int is 32 bits (Rust i32)");
_Static_assert(sizeof(float) == 4, "float is IEEE binary32 (Rust f32)");

typedef int cascade_layout_check_translation_unit_is_not_empty;
