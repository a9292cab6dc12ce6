/*
 * FMI 2.0 logger callback for tests.
 *
 * The FMI 2.0 logger is a C-variadic function (printf-like), which stable Rust cannot define.
 * This shim formats the message with vsnprintf, exactly as a C importer would, and forwards the
 * finished text, together with the raw format string, to a non-variadic Rust function whose
 * address is the first member of the componentEnvironment struct.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*fmu_test_sink_fn)(void *env, const char *instance_name, int status,
                                 const char *category, const char *message,
                                 const char *raw_format);

typedef struct {
    fmu_test_sink_fn sink;
} fmu_test_env;

void fmu_test_logger(void *env, const char *instance_name, int status, const char *category,
                     const char *format, ...) {
    fmu_test_env *e = (fmu_test_env *)env;
    va_list args;
    va_list copy;
    int len;
    char *buf;

    if (e == NULL || e->sink == NULL) {
        return;
    }
    if (format == NULL) {
        e->sink(env, instance_name, status, category, NULL, NULL);
        return;
    }

    va_start(args, format);
    va_copy(copy, args);
    len = vsnprintf(NULL, 0, format, copy);
    va_end(copy);
    if (len < 0) {
        va_end(args);
        e->sink(env, instance_name, status, category, NULL, format);
        return;
    }
    buf = (char *)malloc((size_t)len + 1);
    if (buf == NULL) {
        va_end(args);
        return;
    }
    vsnprintf(buf, (size_t)len + 1, format, args);
    va_end(args);

    e->sink(env, instance_name, status, category, buf, format);
    free(buf);
}
