/*
 * A small FMI 2.0 Co-Simulation FMU for the importer's tests, written against the standard's
 * ABI only (the types are declared here, as in fmi2TypesPlatform.h / fmi2FunctionTypes.h).
 *
 * Model: x' = -k x + u, one explicit Euler step per fmi2DoStep:
 *     x <- x + h * (-k * x + u)          (unless the Boolean input `frozen` is true)
 * Variables (value references per type):
 *   Real    0 x        output, initial calculated (x = x0 at initialisation)
 *   Real    1 k        parameter fixed, start 1
 *   Real    2 x0       parameter fixed, start 1
 *   Real    3 u        input, start 0
 *   Real    4 y        output, y = x + u (direct feedthrough)
 *   Integer 0 steps    output, number of fmi2DoStep calls + offset
 *   Integer 1 offset   input, start 0
 *   Integer 2 resource_ok  output, 1 when resources/data.txt (found through
 *                          fmuResourceLocation) could be read, else 0
 *   Boolean 0 frozen   input, start false
 *   Boolean 1 positive output, x > 0
 *   String  0 label    parameter fixed, start "dahlquist"; setting it logs the new value
 *
 * Logging: errors are always logged (category logStatusError); with loggingOn, every
 * fmi2DoStep logs under logAll with a '%%' in the format. Setting `label` logs it with "%s",
 * so a label containing '%' or thousands of characters tests the importer's logger shim.
 * fmi2DoStep with h <= 0 returns fmi2Error, with an infinite h fmi2Fatal (and logs why).
 *
 * Built with -DOMIT_DOSTEP the binary lacks fmi2DoStep (for the missing-function test).
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define GUID "{5b3e1c9a-7d2f-4e8b-9a61-0c4d2e7f8a10}"

typedef enum { M_INSTANTIATED, M_INIT, M_STEP, M_TERMINATED, M_ERROR } Mode;

/* Everything that fmi2GetFMUstate saves (plain data, no pointers). */
typedef struct {
    unsigned magic;
    int mode;
    double time, x, k, x0, u;
    int count, offset, frozen, resource_ok;
} Snapshot;

#define MAGIC 0xD4A1C157u

typedef struct {
    Snapshot s;
    char *label; /* allocated with allocateMemory */
    char *resource_dir;
    char *instance_name;
    int logging_on;
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory alloc;
    fmi2CallbackFreeMemory dealloc;
    fmi2ComponentEnvironment env;
} Model;

static char *dup_str(Model *m, const char *s) {
    size_t n = strlen(s) + 1;
    char *p = (char *)m->alloc(n, 1);
    if (p) memcpy(p, s, n);
    return p;
}

#define LOG_ERROR(m, ...)                                                                      \
    do {                                                                                       \
        if ((m)->logger)                                                                       \
            (m)->logger((m)->env, (m)->instance_name, fmi2Error, "logStatusError", __VA_ARGS__); \
    } while (0)
#define LOG_INFO(m, ...)                                                                    \
    do {                                                                                    \
        if ((m)->logger && (m)->logging_on)                                                 \
            (m)->logger((m)->env, (m)->instance_name, fmi2OK, "logAll", __VA_ARGS__);       \
    } while (0)

static void defaults(Model *m) {
    m->s.magic = MAGIC;
    m->s.mode = M_INSTANTIATED;
    m->s.time = 0.0;
    m->s.k = 1.0;
    m->s.x0 = 1.0;
    m->s.x = 1.0;
    m->s.u = 0.0;
    m->s.count = 0;
    m->s.offset = 0;
    m->s.frozen = 0;
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Decodes file:///path or file:/path (percent-escapes) into an allocated path, NULL if not. */
static char *uri_to_path(Model *m, const char *uri) {
    const char *p;
    char *out, *o;
    if (uri == NULL) return NULL;
    if (strncmp(uri, "file:///", 8) == 0) p = uri + 7;
    else if (strncmp(uri, "file://localhost/", 17) == 0) p = uri + 16;
    else if (strncmp(uri, "file:/", 6) == 0) p = uri + 5;
    else return NULL;
    out = (char *)m->alloc(strlen(p) + 1, 1);
    if (!out) return NULL;
    for (o = out; *p; p++) {
        if (*p == '%' && hexval(p[1]) >= 0 && hexval(p[2]) >= 0) {
            *o++ = (char)(hexval(p[1]) * 16 + hexval(p[2]));
            p += 2;
        } else {
            *o++ = *p;
        }
    }
    *o = 0;
    return out;
}

static void read_resource(Model *m) {
    char path[4096];
    FILE *f;
    double v;
    m->s.resource_ok = 0;
    if (!m->resource_dir) return;
    snprintf(path, sizeof path, "%s/data.txt", m->resource_dir);
    f = fopen(path, "r");
    if (!f) return;
    if (fscanf(f, "%lf", &v) == 1) m->s.resource_ok = 1;
    fclose(f);
}

static int bad_args(Model *m, const char *fn, const fmi2ValueReference vr[], size_t nvr,
                    const void *values) {
    if (m == NULL) return 1;
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        LOG_ERROR(m, "%s: NULL array with nvr = %u", fn, (unsigned)nvr);
        return 1;
    }
    return 0;
}

static fmi2Status fail(Model *m, const char *fn, const char *why, unsigned vr) {
    LOG_ERROR(m, "%s: %s (value reference %u)", fn, why, vr);
    return fmi2Error;
}

/* ---- common functions ------------------------------------------------------------------- */

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n,
                                      const fmi2String categories[]) {
    Model *m = (Model *)c;
    size_t i;
    if (!m) return fmi2Error;
    if (n > 0 && categories == NULL) {
        LOG_ERROR(m, "fmi2SetDebugLogging: categories is NULL with n = %u", (unsigned)n);
        return fmi2Error;
    }
    for (i = 0; i < n; i++) {
        if (!categories[i] ||
            (strcmp(categories[i], "logAll") != 0 && strcmp(categories[i], "logStatusError") != 0)) {
            LOG_ERROR(m, "fmi2SetDebugLogging: unknown category \"%s\"",
                      categories[i] ? categories[i] : "(NULL)");
            return fmi2Error;
        }
    }
    m->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                     fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                     const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                                     fmi2Boolean loggingOn) {
    Model *m;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (!instanceName || !instanceName[0]) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, "?", fmi2Error, "logStatusError",
                              "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError",
                              "fmi2Instantiate: this FMU supports Co-Simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, GUID) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "fmi2Instantiate: wrong GUID \"%s\"",
                              fmuGUID ? fmuGUID : "(NULL)");
        return NULL;
    }
    m = (Model *)functions->allocateMemory(1, sizeof(Model));
    if (!m) return NULL;
    m->logger = functions->logger;
    m->alloc = functions->allocateMemory;
    m->dealloc = functions->freeMemory;
    m->env = functions->componentEnvironment;
    m->logging_on = loggingOn ? 1 : 0;
    m->instance_name = dup_str(m, instanceName);
    m->label = dup_str(m, "dahlquist");
    m->resource_dir = uri_to_path(m, fmuResourceLocation);
    if (!m->instance_name || !m->label) {
        if (m->instance_name) m->dealloc(m->instance_name);
        if (m->label) m->dealloc(m->label);
        if (m->resource_dir) m->dealloc(m->resource_dir);
        m->dealloc(m);
        return NULL;
    }
    defaults(m);
    read_resource(m);
    LOG_INFO(m, "instantiated with resources at %s",
             fmuResourceLocation ? fmuResourceLocation : "(NULL)");
    return m;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return;
    m->dealloc(m->instance_name);
    m->dealloc(m->label);
    if (m->resource_dir) m->dealloc(m->resource_dir);
    m->dealloc(m);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                      fmi2Real tolerance, fmi2Real startTime,
                                      fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Model *m = (Model *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!m) return fmi2Error;
    if (m->s.mode != M_INSTANTIATED) {
        LOG_ERROR(m, "fmi2SetupExperiment: only allowed after fmi2Instantiate");
        return fmi2Error;
    }
    m->s.time = startTime;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->s.mode != M_INSTANTIATED) {
        LOG_ERROR(m, "fmi2EnterInitializationMode: wrong state");
        return fmi2Error;
    }
    m->s.mode = M_INIT;
    m->s.x = m->s.x0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->s.mode != M_INIT) {
        LOG_ERROR(m, "fmi2ExitInitializationMode: not in initialization mode");
        return fmi2Error;
    }
    m->s.x = m->s.x0;
    m->s.mode = M_STEP;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->s.mode != M_STEP) {
        LOG_ERROR(m, "fmi2Terminate: wrong state");
        return fmi2Error;
    }
    m->s.mode = M_TERMINATED;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    char *label;
    if (!m) return fmi2Error;
    label = dup_str(m, "dahlquist");
    if (!label) return fmi2Error;
    m->dealloc(m->label);
    m->label = label;
    defaults(m);
    read_resource(m);
    return fmi2OK;
}

/* ---- getters and setters ---------------------------------------------------------------- */

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                              fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2GetReal", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: value[i] = m->s.mode == M_INSTANTIATED ? m->s.x0 : m->s.x; break;
        case 1: value[i] = m->s.k; break;
        case 2: value[i] = m->s.x0; break;
        case 3: value[i] = m->s.u; break;
        case 4: value[i] = (m->s.mode == M_INSTANTIATED ? m->s.x0 : m->s.x) + m->s.u; break;
        default: return fail(m, "fmi2GetReal", "unknown value reference", vr[i]);
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 fmi2Integer value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2GetInteger", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: value[i] = m->s.count + m->s.offset; break;
        case 1: value[i] = m->s.offset; break;
        case 2: value[i] = m->s.resource_ok; break;
        default: return fail(m, "fmi2GetInteger", "unknown value reference", vr[i]);
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 fmi2Boolean value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2GetBoolean", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: value[i] = m->s.frozen ? fmi2True : fmi2False; break;
        case 1: value[i] = m->s.x > 0.0 ? fmi2True : fmi2False; break;
        default: return fail(m, "fmi2GetBoolean", "unknown value reference", vr[i]);
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                fmi2String value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2GetString", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 0) return fail(m, "fmi2GetString", "unknown value reference", vr[i]);
        value[i] = m->label;
    }
    return fmi2OK;
}

static int parameters_settable(Model *m) {
    return m->s.mode == M_INSTANTIATED || m->s.mode == M_INIT;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                              const fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2SetReal", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 1:
        case 2:
            if (!parameters_settable(m))
                return fail(m, "fmi2SetReal", "fixed parameter set after initialization", vr[i]);
            if (vr[i] == 1) m->s.k = value[i];
            else m->s.x0 = value[i];
            break;
        case 3:
            if (m->s.mode == M_TERMINATED || m->s.mode == M_ERROR)
                return fail(m, "fmi2SetReal", "input set in a wrong state", vr[i]);
            m->s.u = value[i];
            break;
        default: return fail(m, "fmi2SetReal", "variable cannot be set", vr[i]);
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Integer value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2SetInteger", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 1) return fail(m, "fmi2SetInteger", "variable cannot be set", vr[i]);
        m->s.offset = value[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Boolean value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (bad_args(m, "fmi2SetBoolean", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 0) return fail(m, "fmi2SetBoolean", "variable cannot be set", vr[i]);
        m->s.frozen = value[i] ? 1 : 0;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                const fmi2String value[]) {
    Model *m = (Model *)c;
    size_t i;
    char *copy;
    if (bad_args(m, "fmi2SetString", vr, nvr, value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 0) return fail(m, "fmi2SetString", "variable cannot be set", vr[i]);
        if (!parameters_settable(m))
            return fail(m, "fmi2SetString", "fixed parameter set after initialization", vr[i]);
        if (!value[i]) return fail(m, "fmi2SetString", "NULL string", vr[i]);
        copy = dup_str(m, value[i]);
        if (!copy) return fmi2Error;
        m->dealloc(m->label);
        m->label = copy;
        LOG_INFO(m, "label set to \"%s\" (%u bytes)", m->label, (unsigned)strlen(m->label));
    }
    return fmi2OK;
}

/* ---- FMU state -------------------------------------------------------------------------- */

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Model *m = (Model *)c;
    if (!m || !state) return fmi2Error;
    if (*state == NULL) {
        *state = m->alloc(1, sizeof(Snapshot));
        if (*state == NULL) return fmi2Error;
    }
    memcpy(*state, &m->s, sizeof(Snapshot));
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (!state || ((Snapshot *)state)->magic != MAGIC) {
        LOG_ERROR(m, "fmi2SetFMUstate: not a state of this FMU");
        return fmi2Error;
    }
    memcpy(&m->s, state, sizeof(Snapshot));
    return fmi2OK;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Model *m = (Model *)c;
    if (!m || !state) return fmi2Error;
    if (*state) m->dealloc(*state);
    *state = NULL;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    Model *m = (Model *)c;
    if (!m || !state || !size) return fmi2Error;
    *size = sizeof(Snapshot);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                        size_t size) {
    Model *m = (Model *)c;
    if (!m || !state || !bytes) return fmi2Error;
    if (size < sizeof(Snapshot)) {
        LOG_ERROR(m, "fmi2SerializeFMUstate: buffer of %u bytes is too small", (unsigned)size);
        return fmi2Error;
    }
    memcpy(bytes, state, sizeof(Snapshot));
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                          fmi2FMUstate *state) {
    Model *m = (Model *)c;
    Snapshot s;
    if (!m || !bytes || !state) return fmi2Error;
    if (size != sizeof(Snapshot)) {
        LOG_ERROR(m, "fmi2DeSerializeFMUstate: %u bytes, expected %u", (unsigned)size,
                  (unsigned)sizeof(Snapshot));
        return fmi2Error;
    }
    memcpy(&s, bytes, sizeof s);
    if (s.magic != MAGIC) {
        LOG_ERROR(m, "fmi2DeSerializeFMUstate: bad magic number");
        return fmi2Error;
    }
    if (*state == NULL) {
        *state = m->alloc(1, sizeof(Snapshot));
        if (*state == NULL) return fmi2Error;
    }
    memcpy(*state, &s, sizeof s);
    return fmi2OK;
}

/* d(unknown)/d(known) for the Real outputs x (vr 0), y (vr 4) and the input u (vr 3). */
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                               const fmi2ValueReference vUnknown_ref[],
                                               size_t nUnknown,
                                               const fmi2ValueReference vKnown_ref[],
                                               size_t nKnown, const fmi2Real dvKnown[],
                                               fmi2Real dvUnknown[]) {
    Model *m = (Model *)c;
    size_t i, j;
    if (!m) return fmi2Error;
    if ((nUnknown > 0 && (!vUnknown_ref || !dvUnknown)) || (nKnown > 0 && (!vKnown_ref || !dvKnown)))
        return fmi2Error;
    for (j = 0; j < nKnown; j++)
        if (vKnown_ref[j] != 3)
            return fail(m, "fmi2GetDirectionalDerivative", "not a known", vKnown_ref[j]);
    for (i = 0; i < nUnknown; i++) {
        if (vUnknown_ref[i] != 0 && vUnknown_ref[i] != 4)
            return fail(m, "fmi2GetDirectionalDerivative", "not an unknown", vUnknown_ref[i]);
        dvUnknown[i] = 0.0;
        for (j = 0; j < nKnown; j++)
            if (vUnknown_ref[i] == 4) dvUnknown[i] += dvKnown[j];
    }
    return fmi2OK;
}

/* ---- Co-Simulation ---------------------------------------------------------------------- */

EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t nvr, const fmi2Integer order[],
                                              const fmi2Real value[]) {
    Model *m = (Model *)c;
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (!m) return fmi2Error;
    LOG_ERROR(m, "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                               size_t nvr, const fmi2Integer order[],
                                               fmi2Real value[]) {
    Model *m = (Model *)c;
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (!m) return fmi2Error;
    LOG_ERROR(m, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

#ifndef OMIT_DOSTEP
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                             fmi2Real communicationStepSize,
                             fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Model *m = (Model *)c;
    double h = communicationStepSize;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m) return fmi2Error;
    if (m->s.mode != M_STEP) {
        LOG_ERROR(m, "fmi2DoStep: not in step mode");
        return fmi2Error;
    }
    if (isinf(h)) {
        if (m->logger)
            m->logger(m->env, m->instance_name, fmi2Fatal, "logStatusFatal",
                      "fmi2DoStep: infinite step size, giving up");
        m->s.mode = M_ERROR;
        return fmi2Fatal;
    }
    if (!(h > 0.0)) {
        LOG_ERROR(m, "fmi2DoStep: invalid communication step size h = %g (must be > 0)", h);
        m->s.mode = M_ERROR;
        return fmi2Error;
    }
    if (!m->s.frozen) m->s.x = m->s.x + h * (-m->s.k * m->s.x + m->s.u);
    m->s.count += 1;
    m->s.time = currentCommunicationPoint + h;
    LOG_INFO(m, "step %d to t = %.17g: x = %.17g (100%% explicit Euler)", m->s.count, m->s.time,
             m->s.x);
    return fmi2OK;
}
#endif

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    LOG_ERROR(m, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending here");
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    Model *m = (Model *)c;
    if (!m || !value) return fmi2Error;
    if (s != fmi2DoStepStatus) return fmi2Discard;
    *value = fmi2OK;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Model *m = (Model *)c;
    if (!m || !value) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = m->s.time;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                       fmi2Integer *value) {
    Model *m = (Model *)c;
    (void)s;
    (void)value;
    if (!m) return fmi2Error;
    return fmi2Discard;
}

EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                       fmi2Boolean *value) {
    Model *m = (Model *)c;
    if (!m || !value) return fmi2Error;
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    Model *m = (Model *)c;
    if (!m || !value) return fmi2Error;
    if (s != fmi2PendingStatus) return fmi2Discard;
    *value = "no asynchronous step in progress";
    return fmi2OK;
}
