/* Faulty: an FMU that misbehaves on purpose, for the master's hardening and isolation
 * tests (issue 13). It does not use the shared layer (slave.c): its faults must be able
 * to strike in any function, fmi2Instantiate and fmi2FreeInstance included.
 *
 * The fault is chosen by the environment, because some faults strike before any
 * parameter could be set:
 *   TEST_FMU_FAULT = "<function>:<fault>[:<t>]"   e.g. "fmi2DoStep:segv:0.5", or several
 *     separated by commas
 *     function: fmi2Instantiate, fmi2DoStep, fmi2Terminate, fmi2GetBooleanStatus,
 *               fmi2FreeInstance (the fault strikes on that call; for fmi2DoStep at the
 *               first step whose communication point is >= t, default 0)
 *     fault:    segv (write through NULL), abort, exit (exit(0), a library that ends
 *               its host), overflow (unbounded recursion), hang (an endless loop),
 *               heap (writes over the heap past a block of its own and frees it: the C
 *               library finds its heap broken and aborts),
 *               fatal (returns fmi2Fatal), discard (fmi2DoStep returns fmi2Discard
 *               without terminating)
 *   TEST_FMU_TRACE = a file: every call is appended to it as "<instance> <function>",
 *     so a test sees which calls reached the FMU (none may follow an fmi2Fatal).
 *
 * Without TEST_FMU_FAULT it is a well-behaved FMU: output y = time, input u, y2 = u. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../fmi2_abi.h"

/* The refused functions ignore their arguments, and the overflow is meant. */
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Winfinite-recursion"

typedef struct {
    char name[128];
    fmi2CallbackFunctions callbacks;
    double time, u;
} Faulty;

static void trace(const char *instance, const char *function) {
    const char *path = getenv("TEST_FMU_TRACE");
    if (!path) return;
    FILE *f = fopen(path, "a");
    if (!f) return;
    fprintf(f, "%s %s\n", instance ? instance : "?", function);
    fclose(f);
}

static volatile int sink;

static int recurse(int depth) {
    volatile char frame[4096];
    frame[0] = (char)depth;
    return recurse(depth + 1) + frame[0];
}

/* The fault planned for `function` at time `t`, or NULL. TEST_FMU_FAULT may list
 * several, separated by commas. */
static const char *fault_for(const char *function, double t) {
    static char spec[256];
    const char *env = getenv("TEST_FMU_FAULT");
    if (!env) return NULL;
    strncpy(spec, env, sizeof spec - 1);
    for (char *item = strtok(spec, ","); item; item = strtok(NULL, ",")) {
        char *what = strchr(item, ':');
        if (!what) continue;
        *what++ = '\0';
        if (strcmp(item, function) != 0) continue;
        char *at = strchr(what, ':');
        if (at) {
            *at++ = '\0';
            if (t < atof(at)) continue;
        }
        return what;
    }
    return NULL;
}

/* Strikes the fault: crashes, exits or hangs, or returns the status to answer. */
static fmi2Status strike(const char *fault) {
    if (!fault) return fmi2OK;
    if (strcmp(fault, "segv") == 0) { *(volatile int *)(uintptr_t)0 = 1; }
    if (strcmp(fault, "abort") == 0) abort();
    if (strcmp(fault, "exit") == 0) exit(0);
    if (strcmp(fault, "overflow") == 0) sink = recurse(0);
    if (strcmp(fault, "hang") == 0) for (;;) sink++;
    if (strcmp(fault, "heap") == 0) {
        /* Past the block's end lies the next chunk's size, which free() checks. */
        volatile char *block = malloc(2048);
        if (block) {
            for (size_t i = 0; i < 2048 + 256; i++) block[i] = 0x5a;
            free((void *)block);
        }
    }
    if (strcmp(fault, "fatal") == 0) return fmi2Fatal;
    if (strcmp(fault, "discard") == 0) return fmi2Discard;
    return fmi2Error;
}

#define FAULTY(c) ((Faulty *)(c))
#define ENTER(c, fn) trace((c) ? FAULTY(c)->name : NULL, fn)
#define ANSWER(c, fn, t) do { ENTER(c, fn); fmi2Status s_ = strike(fault_for(fn, t)); if (s_ != fmi2OK) return s_; } while (0)

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                          const fmi2CallbackFunctions *callbacks, fmi2Boolean visible, fmi2Boolean logging) {
    (void)guid; (void)resources; (void)visible; (void)logging;
    trace(name, "fmi2Instantiate");
    if (strike(fault_for("fmi2Instantiate", 0.0)) != fmi2OK) return NULL;
    if (type != fmi2CoSimulation || !callbacks || !name) return NULL;
    Faulty *f = calloc(1, sizeof *f);
    if (!f) return NULL;
    strncpy(f->name, name, sizeof f->name - 1);
    f->callbacks = *callbacks;
    return f;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
    ENTER(c, "fmi2FreeInstance");
    strike(fault_for("fmi2FreeInstance", 0.0));
    free(c);
}

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { (void)on; (void)n; (void)cats; ENTER(c, "fmi2SetDebugLogging"); return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd, fmi2Real stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    ENTER(c, "fmi2SetupExperiment");
    FAULTY(c)->time = start;
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { ENTER(c, "fmi2EnterInitializationMode"); return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { ENTER(c, "fmi2ExitInitializationMode"); return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { ANSWER(c, "fmi2Terminate", 0.0); return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) { ENTER(c, "fmi2Reset"); FAULTY(c)->time = 0; return fmi2OK; }

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    ENTER(c, "fmi2GetReal");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) value[i] = FAULTY(c)->time;
        else if (vr[i] == 1) value[i] = FAULTY(c)->u;
        else if (vr[i] == 2) value[i] = FAULTY(c)->u;
        else return fmi2Error;
    }
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    ENTER(c, "fmi2SetReal");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 1) return fmi2Error;
        FAULTY(c)->u = value[i];
    }
    return fmi2OK;
}
#define UNUSED_GET(fn, T) FMI2_EXPORT fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t n, T value[]) { (void)vr; (void)value; ENTER(c, #fn); return n ? fmi2Error : fmi2OK; }
#define UNUSED_SET(fn, T) FMI2_EXPORT fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t n, const T value[]) { (void)vr; (void)value; ENTER(c, #fn); return n ? fmi2Error : fmi2OK; }
UNUSED_GET(fmi2GetInteger, fmi2Integer)
UNUSED_GET(fmi2GetBoolean, fmi2Boolean)
UNUSED_GET(fmi2GetString, fmi2String)
UNUSED_SET(fmi2SetInteger, fmi2Integer)
UNUSED_SET(fmi2SetBoolean, fmi2Boolean)
UNUSED_SET(fmi2SetString, fmi2String)

#define REFUSED(fn, ...) FMI2_EXPORT fmi2Status fn(fmi2Component c, __VA_ARGS__) { ENTER(c, #fn); return fmi2Error; }
REFUSED(fmi2GetFMUstate, fmi2FMUstate *s)
REFUSED(fmi2SetFMUstate, fmi2FMUstate s)
REFUSED(fmi2FreeFMUstate, fmi2FMUstate *s)
REFUSED(fmi2SerializedFMUstateSize, fmi2FMUstate s, size_t *n)
REFUSED(fmi2SerializeFMUstate, fmi2FMUstate s, fmi2Byte b[], size_t n)
REFUSED(fmi2DeSerializeFMUstate, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
REFUSED(fmi2GetDirectionalDerivative, const fmi2ValueReference a[], size_t na, const fmi2ValueReference b[], size_t nb, const fmi2Real dv[], fmi2Real df[])
REFUSED(fmi2SetRealInputDerivatives, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[])
REFUSED(fmi2GetRealOutputDerivatives, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[])
REFUSED(fmi2GetStatus, const fmi2StatusKind k, fmi2Status *v)
REFUSED(fmi2GetIntegerStatus, const fmi2StatusKind k, fmi2Integer *v)
REFUSED(fmi2GetStringStatus, const fmi2StatusKind k, fmi2String *v)

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { ENTER(c, "fmi2CancelStep"); return fmi2Error; }

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set) {
    (void)no_set;
    ANSWER(c, "fmi2DoStep", t);
    FAULTY(c)->time = t + h;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    ENTER(c, "fmi2GetRealStatus");
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = FAULTY(c)->time;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    ANSWER(c, "fmi2GetBooleanStatus", 0.0);
    if (k != fmi2Terminated) return fmi2Discard;
    *v = fmi2False;
    return fmi2OK;
}

/* For the lazy-binding test: built with -DUNRESOLVED, the library needs a symbol nothing
 * defines, which only immediate binding notices at load time. */
#ifdef UNRESOLVED
extern void tunnel_cosim_test_symbol_nobody_defines(void);
FMI2_EXPORT void faulty_needs_a_missing_symbol(void) { tunnel_cosim_test_symbol_nobody_defines(); }
#endif

/* For validate --isolate: built with -DCRASH_ON_LOAD, the library segfaults in a
 * constructor, when it is loaded, before any FMI function is called. */
#ifdef CRASH_ON_LOAD
/* A real invalid write (raise(SIGSEGV) would only reach the host's handler, which may
 * return), through a pointer the compiler cannot prove NULL: getenv of an unset name. */
__attribute__((constructor)) static void faulty_crash_on_load(void) {
    volatile int *nowhere = (volatile int *)getenv("TUNNEL_COSIM_TEST_NEVER_SET");
    *nowhere = 1;
}
#endif
