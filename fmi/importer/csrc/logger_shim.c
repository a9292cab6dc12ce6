/*
 * The FMI 2.0 logger callback of the `importer` crate.
 *
 * fmi2CallbackLogger is C-variadic, which stable Rust cannot define. This shim formats the
 * message with vsnprintf and hands the finished text to a non-variadic Rust function that the
 * Rust side registers once (cascade_importer_set_sink) before the first fmi2Instantiate.
 *
 * Messages of any length are formatted completely: a first vsnprintf into a stack buffer tells
 * the length, and a longer message is formatted again into a heap buffer of that size. If that
 * allocation fails the truncated stack text is passed on. NULL pointers are passed on as NULL
 * (the Rust side handles them); a NULL format string is not given to vsnprintf.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*cascade_importer_sink_fn)(void *env, const char *instance_name, int status,
                                         const char *category, const char *message);

static cascade_importer_sink_fn g_sink = NULL;

void cascade_importer_set_sink(cascade_importer_sink_fn sink) {
    __atomic_store_n(&g_sink, sink, __ATOMIC_RELEASE);
}

/* The fmi2CallbackLogger handed to every FMU instance. */
void cascade_importer_logger(void *env, const char *instance_name, int status,
                             const char *category, const char *message, ...) {
    cascade_importer_sink_fn sink = __atomic_load_n(&g_sink, __ATOMIC_ACQUIRE);
    char small[1024];
    va_list args;
    va_list again;
    int needed;

    if (sink == NULL) {
        return;
    }
    if (message == NULL) {
        sink(env, instance_name, status, category, NULL);
        return;
    }
    va_start(args, message);
    va_copy(again, args);
    needed = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (needed < 0) {
        /* An encoding error in the format: pass the raw format text on. */
        va_end(again);
        sink(env, instance_name, status, category, message);
        return;
    }
    if ((size_t)needed < sizeof small) {
        va_end(again);
        sink(env, instance_name, status, category, small);
        return;
    }
    {
        size_t size = (size_t)needed + 1;
        char *big = (char *)malloc(size);
        if (big == NULL) {
            va_end(again);
            sink(env, instance_name, status, category, small); /* truncated, NUL-terminated */
            return;
        }
        vsnprintf(big, size, message, again);
        va_end(again);
        sink(env, instance_name, status, category, big);
        free(big);
    }
}
