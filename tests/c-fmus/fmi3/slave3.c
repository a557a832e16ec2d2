/* One generic FMI 3.0 co-simulation layer for the C test FMUs (see slave3.h for the
 * contract): the FMI 3.0 counterpart of ../slave.c, written against FMI 3.0 itself.
 *
 * What it checks, because a master under test must meet these answers:
 * - the state machine (FMI 3.0 §4.2, co-simulation): which calls are allowed in which
 *   mode, fmi3Error with a message otherwise; after fmi3ExitInitializationMode the
 *   instance is in event mode when eventModeUsed, else in step mode;
 * - NULL arrays, unknown value references, a variable of another type, nValues other
 *   than the number of scalars: fmi3Error naming the reason;
 * - fmi3DoStep from another point than where the last step ended (beyond rounding), or
 *   after the model terminated, is refused;
 * - FMU state, derivatives, clocks, model exchange and scheduled execution answer
 *   fmi3Error "not supported", as the capability flags announce. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "slave3.h"

typedef enum { ST_INSTANTIATED = 1, ST_INIT = 2, ST_EVENT = 4, ST_STEP = 8, ST_TERMINATED = 16 } Mode;
#define ST_ANY_AFTER_INIT (ST_INIT | ST_EVENT | ST_STEP | ST_TERMINATED)

struct Slave {
    char *name;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    int logging_on, event_mode_used, early_return_allowed;
    Mode mode;
    void *data;
    int dirty;
    double start_time, comm_time, model_time;
    uint64_t grid_steps;
    int terminated, event_pending;
    /* TEST_FMU3_FAULT */
    char fault_function[64];
    fmi3Status fault_status;
    double fault_time;
};

static void trace(Slave *s, const char *function) {
    const char *path = getenv("TEST_FMU_TRACE");
    if (!path) return;
    FILE *f = fopen(path, "a");
    if (!f) return;
    fprintf(f, "%s %s\n", s && s->name ? s->name : "?", function);
    fclose(f);
}

void slave_log(Slave *s, fmi3Status status, const char *category, const char *format, ...) {
    if (!s || !s->logger) return;
    if (status == fmi3OK && !s->logging_on) return;
    char text[1024];
    va_list ap;
    va_start(ap, format);
    vsnprintf(text, sizeof text, format, ap);
    va_end(ap);
    s->logger(s->env, status, category, text);
}

static const char *mode_name(Mode m) {
    switch (m) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INIT: return "initialization mode";
    case ST_EVENT: return "event mode";
    case ST_STEP: return "step mode";
    default: return "terminated";
    }
}

/* Whether `function` may be called in the instance's mode; logs why not. */
static int allowed(Slave *s, const char *function, unsigned modes) {
    trace(s, function);
    if (!s) return 0;
    if (s->mode & modes) return 1;
    slave_log(s, fmi3Error, "logStatusError", "%s is not allowed in %s", function, mode_name(s->mode));
    return 0;
}

static const VarInfo *variable(fmi3ValueReference vr) {
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++)
        if (MODEL_VARIABLES[i].vr == vr) return &MODEL_VARIABLES[i];
    return NULL;
}

static const char *TYPE_NAMES[] = {"Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32",
                                   "UInt32", "Int64", "UInt64", "Boolean", "String", "Binary"};

/* The checks every getter and setter shares; the variable of vr[i] or NULL (logged). */
static const VarInfo *checked(Slave *s, const char *function, const fmi3ValueReference vr[], size_t nvr,
                              const void *values, size_t nValues, VarType3 type, size_t i) {
    if (i == 0 && nvr > 0 && (!vr || !values)) {
        slave_log(s, fmi3Error, "logStatusError", "%s: NULL array with nValueReferences = %zu", function, nvr);
        return NULL;
    }
    if (i == 0 && nValues != nvr) {
        slave_log(s, fmi3Error, "logStatusError",
                  "%s: nValues = %zu for %zu scalar variables (no arrays here)", function, nValues, nvr);
        return NULL;
    }
    const VarInfo *v = variable(vr[i]);
    if (!v || v->type != type) {
        slave_log(s, fmi3Error, "logStatusError", "%s: no %s variable has value reference %u", function,
                  TYPE_NAMES[type], (unsigned)vr[i]);
        return NULL;
    }
    return v;
}

static fmi3Status get_values(Slave *s, const char *function, VarType3 type, size_t size,
                             const fmi3ValueReference vr[], size_t nvr, void *values, size_t nValues) {
    if (!allowed(s, function, ST_ANY_AFTER_INIT)) return fmi3Error;
    if (nvr == 0) return fmi3OK;
    if (s->dirty) {
        model_calculate(s->data);
        s->dirty = 0;
    }
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = checked(s, function, vr, nvr, values, nValues, type, i);
        if (!v) return fmi3Error;
        memcpy((char *)values + i * size, (char *)s->data + v->offset, size);
    }
    return fmi3OK;
}

static int settable(Slave *s, const VarInfo *v, const char *function) {
    int ok = v->settable == SET_INPUT ||
             (v->settable == SET_INITIAL && (s->mode & (ST_INSTANTIATED | ST_INIT)));
    if (!ok)
        slave_log(s, fmi3Error, "logStatusError", "%s: %s (value reference %u) cannot be set in %s", function,
                  v->name, (unsigned)v->vr, mode_name(s->mode));
    return ok;
}

static fmi3Status set_values(Slave *s, const char *function, VarType3 type, size_t size,
                             const fmi3ValueReference vr[], size_t nvr, const void *values, size_t nValues) {
    if (!allowed(s, function, ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_STEP)) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = checked(s, function, vr, nvr, values, nValues, type, i);
        if (!v || !settable(s, v, function)) return fmi3Error;
        if (type == VT_FLOAT64 || type == VT_FLOAT32) {
            double x = type == VT_FLOAT64 ? ((const double *)values)[i] : ((const float *)values)[i];
            if (!isfinite(x)) {
                slave_log(s, fmi3Error, "logStatusError", "%s: %s = %g is not finite", function, v->name, x);
                return fmi3Error;
            }
        }
        if (type == VT_STRING) {
            const char *text = ((const fmi3String *)values)[i];
            char *to = (char *)s->data + v->offset;
            snprintf(to, MODEL_STRING_CAPACITY, "%s", text ? text : "");
        } else {
            memcpy((char *)s->data + v->offset, (const char *)values + i * size, size);
        }
    }
    s->dirty = 1;
    return fmi3OK;
}

#define ACCESSORS(T, Type, VT)                                                                           \
    fmi3Status fmi3Get##T(fmi3Instance c, VRS, Type values[], size_t nValues) {                          \
        return get_values(c, "fmi3Get" #T, VT, sizeof(Type), valueReferences, nValueReferences, values,  \
                          nValues);                                                                      \
    }                                                                                                    \
    fmi3Status fmi3Set##T(fmi3Instance c, VRS, const Type values[], size_t nValues) {                    \
        return set_values(c, "fmi3Set" #T, VT, sizeof(Type), valueReferences, nValueReferences, values,  \
                          nValues);                                                                      \
    }
ACCESSORS(Float32, fmi3Float32, VT_FLOAT32)
ACCESSORS(Float64, fmi3Float64, VT_FLOAT64)
ACCESSORS(Int8, fmi3Int8, VT_INT8)
ACCESSORS(UInt8, fmi3UInt8, VT_UINT8)
ACCESSORS(Int16, fmi3Int16, VT_INT16)
ACCESSORS(UInt16, fmi3UInt16, VT_UINT16)
ACCESSORS(Int32, fmi3Int32, VT_INT32)
ACCESSORS(UInt32, fmi3UInt32, VT_UINT32)
ACCESSORS(Int64, fmi3Int64, VT_INT64)
ACCESSORS(UInt64, fmi3UInt64, VT_UINT64)
ACCESSORS(Boolean, fmi3Boolean, VT_BOOLEAN)

fmi3Status fmi3GetString(fmi3Instance c, VRS, fmi3String values[], size_t nValues) {
    Slave *s = c;
    if (!allowed(s, "fmi3GetString", ST_ANY_AFTER_INIT)) return fmi3Error;
    if (s->dirty) {
        model_calculate(s->data);
        s->dirty = 0;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const VarInfo *v = checked(s, "fmi3GetString", valueReferences, nValueReferences, values, nValues,
                                   VT_STRING, i);
        if (!v) return fmi3Error;
        values[i] = (const char *)s->data + v->offset;
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance c, VRS, const fmi3String values[], size_t nValues) {
    return set_values(c, "fmi3SetString", VT_STRING, sizeof(fmi3String), valueReferences, nValueReferences,
                      values, nValues);
}

fmi3Status fmi3GetBinary(fmi3Instance c, VRS, size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    Slave *s = c;
    if (!allowed(s, "fmi3GetBinary", ST_ANY_AFTER_INIT)) return fmi3Error;
    if (nValueReferences > 0 && !valueSizes) return fmi3Error;
    if (s->dirty) {
        model_calculate(s->data);
        s->dirty = 0;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const VarInfo *v = checked(s, "fmi3GetBinary", valueReferences, nValueReferences, values, nValues,
                                   VT_BINARY, i);
        if (!v) return fmi3Error;
        const ModelBinary *b = (const ModelBinary *)((char *)s->data + v->offset);
        values[i] = b->bytes;
        valueSizes[i] = b->size;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance c, VRS, const size_t valueSizes[], const fmi3Binary values[],
                         size_t nValues) {
    Slave *s = c;
    if (!allowed(s, "fmi3SetBinary", ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_STEP)) return fmi3Error;
    if (nValueReferences > 0 && !valueSizes) return fmi3Error;
    for (size_t i = 0; i < nValueReferences; i++) {
        const VarInfo *v = checked(s, "fmi3SetBinary", valueReferences, nValueReferences, values, nValues,
                                   VT_BINARY, i);
        if (!v || !settable(s, v, "fmi3SetBinary")) return fmi3Error;
        if (valueSizes[i] > MODEL_STRING_CAPACITY || (valueSizes[i] > 0 && !values[i])) {
            slave_log(s, fmi3Error, "logStatusError", "fmi3SetBinary: %s: %zu bytes, at most %d", v->name,
                      valueSizes[i], MODEL_STRING_CAPACITY);
            return fmi3Error;
        }
        ModelBinary *b = (ModelBinary *)((char *)s->data + v->offset);
        b->size = valueSizes[i];
        if (b->size) memcpy(b->bytes, values[i], b->size);
    }
    s->dirty = 1;
    return fmi3OK;
}

const char *fmi3GetVersion(void) { return "3.0"; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t n, const fmi3String categories[]) {
    Slave *s = c;
    (void)n;
    (void)categories;
    if (!allowed(s, "fmi3SetDebugLogging", ST_INSTANTIATED | ST_ANY_AFTER_INIT)) return fmi3Error;
    s->logging_on = loggingOn;
    return fmi3OK;
}

static void plan_fault(Slave *s) {
    const char *spec = getenv("TEST_FMU3_FAULT");
    s->fault_status = fmi3OK;
    if (!spec) return;
    const char *kind = strchr(spec, ':');
    if (!kind) return;
    size_t length = (size_t)(kind - spec);
    if (length >= sizeof s->fault_function) return;
    memcpy(s->fault_function, spec, length);
    s->fault_function[length] = '\0';
    kind++;
    const char *at = strchr(kind, ':');
    s->fault_time = at ? atof(at + 1) : 0.0;
    if (strncmp(kind, "error", 5) == 0) s->fault_status = fmi3Error;
    if (strncmp(kind, "fatal", 5) == 0) s->fault_status = fmi3Fatal;
    if (strncmp(kind, "discard", 7) == 0) s->fault_status = fmi3Discard;
}

/* The status TEST_FMU3_FAULT plans for `function` at time t (logged), or fmi3OK. */
static fmi3Status fault(Slave *s, const char *function, double t) {
    if (s->fault_status == fmi3OK || strcmp(s->fault_function, function) != 0 || t < s->fault_time) return fmi3OK;
    slave_log(s, s->fault_status, "logStatusError", "%s: failing at t = %g as TEST_FMU3_FAULT asks", function, t);
    return s->fault_status;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath, (void)visible, (void)requiredIntermediateVariables, (void)intermediateUpdate;
    Slave probe = {.name = (char *)(instanceName ? instanceName : "?"), .env = env, .logger = logMessage};
    trace(&probe, "fmi3InstantiateCoSimulation");
    if (!instanceName || !*instanceName || !instantiationToken || strcmp(instantiationToken, MODEL_TOKEN) != 0 ||
        nRequiredIntermediateVariables > 0) {
        slave_log(&probe, fmi3Error, "logStatusError",
                  "fmi3InstantiateCoSimulation: the instance name is empty, or the instantiationToken %s does "
                  "not match this binary's %s, or intermediate variables were asked for",
                  instantiationToken ? instantiationToken : "(NULL)", MODEL_TOKEN);
        return NULL;
    }
    Slave *s = calloc(1, sizeof *s);
    void *data = calloc(1, MODEL_DATA_SIZE);
    char *name = malloc(strlen(instanceName) + 1);
    if (!s || !data || !name) {
        free(s), free(data), free(name);
        return NULL;
    }
    strcpy(name, instanceName);
    *s = (Slave){.name = name, .env = env, .logger = logMessage, .logging_on = loggingOn,
                 .event_mode_used = eventModeUsed, .early_return_allowed = earlyReturnAllowed,
                 .mode = ST_INSTANTIATED, .data = data, .dirty = 1};
    model_set_start_values(data);
    plan_fault(s);
    return s;
}

void fmi3FreeInstance(fmi3Instance c) {
    Slave *s = c;
    trace(s, "fmi3FreeInstance");
    if (!s) return;
    free(s->data);
    free(s->name);
    free(s);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    Slave *s = c;
    (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
    if (!allowed(s, "fmi3EnterInitializationMode", ST_INSTANTIATED)) return fmi3Error;
    s->start_time = s->comm_time = s->model_time = startTime;
    s->mode = ST_INIT;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Slave *s = c;
    if (!allowed(s, "fmi3ExitInitializationMode", ST_INIT)) return fmi3Error;
    fmi3Status status = model_initialize(s, s->data, s->start_time);
    if (status != fmi3OK) return status;
    s->dirty = 1;
    s->mode = s->event_mode_used ? ST_EVENT : ST_STEP;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    Slave *s = c;
    if (!allowed(s, "fmi3EnterEventMode", ST_STEP)) return fmi3Error;
    if (!s->event_mode_used) {
        slave_log(s, fmi3Error, "logStatusError", "fmi3EnterEventMode: instantiated without eventModeUsed");
        return fmi3Error;
    }
    s->mode = ST_EVENT;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *needUpdate, fmi3Boolean *terminate,
                                    fmi3Boolean *nominalsChanged, fmi3Boolean *valuesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    Slave *s = c;
    if (!allowed(s, "fmi3UpdateDiscreteStates", ST_EVENT)) return fmi3Error;
    if (!needUpdate || !terminate || !nominalsChanged || !valuesChanged || !nextEventTimeDefined ||
        !nextEventTime) {
        slave_log(s, fmi3Error, "logStatusError", "fmi3UpdateDiscreteStates: a NULL out-argument");
        return fmi3Error;
    }
    *valuesChanged = s->event_pending;
    if (s->event_pending) {
        model_event(s, s->data, s->comm_time);
        s->event_pending = 0;
        s->dirty = 1;
    }
    *needUpdate = *terminate = *nominalsChanged = *nextEventTimeDefined = false;
    *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    Slave *s = c;
    if (!allowed(s, "fmi3EnterStepMode", ST_EVENT)) return fmi3Error;
    s->mode = ST_STEP;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    Slave *s = c;
    if (!allowed(s, "fmi3Terminate", ST_EVENT | ST_STEP | ST_TERMINATED)) return fmi3Error;
    fmi3Status f = fault(s, "fmi3Terminate", s->comm_time);
    if (f != fmi3OK) return f;
    s->mode = ST_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance c) {
    Slave *s = c;
    if (!allowed(s, "fmi3Reset", ST_INSTANTIATED | ST_ANY_AFTER_INIT)) return fmi3Error;
    memset(s->data, 0, MODEL_DATA_SIZE);
    model_set_start_values(s->data);
    s->mode = ST_INSTANTIATED;
    s->dirty = 1;
    s->grid_steps = 0;
    s->terminated = s->event_pending = 0;
    return fmi3OK;
}

/* Advances the model from where its state is (s->model_time: a grid point, or an event
 * inside a grid step) towards t_next: on its grid start + n·dt, each grid step from the
 * model's time to the grid point (so the bits do not depend on the master's time
 * arithmetic, only the number of grid steps a communication step covers, with a
 * millionth of dt of slack), or in one go without a grid. The time it got to in *reached. */
static StepOutcome advance(Slave *s, double t_next, double *reached) {
    double dt = MODEL_FIXED_STEP;
    if (dt <= 0.0) {
        StepOutcome o = model_step(s, s->data, s->model_time, t_next, reached);
        if (o == STEP_CONTINUE) *reached = t_next;
        s->model_time = *reached;
        return o;
    }
    for (;;) {
        double b = s->start_time + (double)(s->grid_steps + 1) * dt;
        if (b > t_next + 1e-6 * dt) break;
        StepOutcome o = model_step(s, s->data, s->model_time, b, reached);
        if (o != STEP_CONTINUE) {
            s->model_time = *reached;
            return o;
        }
        s->model_time = b;
        s->grid_steps++;
    }
    *reached = t_next;
    return STEP_CONTINUE;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Slave *s = c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(s, "fmi3DoStep", ST_STEP)) return fmi3Error;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime) {
        slave_log(s, fmi3Error, "logStatusError", "fmi3DoStep: a NULL out-argument");
        return fmi3Error;
    }
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = false;
    *lastSuccessfulTime = s->comm_time;
    if (s->terminated) {
        slave_log(s, fmi3Error, "logStatusError", "fmi3DoStep: the model terminated at t = %.17g", s->comm_time);
        return fmi3Error;
    }
    if (!(h > 0.0) || fabs(t - s->comm_time) > 1e-9 * fmax(1.0, fabs(t))) {
        slave_log(s, fmi3Error, "logStatusError",
                  "fmi3DoStep: communication point %.17g of step %.17g, but the last step ended at %.17g", t, h,
                  s->comm_time);
        return fmi3Error;
    }
    fmi3Status f = fault(s, "fmi3DoStep", t);
    if (f != fmi3OK) return f;
    double t_next = t + h;
    for (;;) {
        double reached = t_next;
        StepOutcome o = advance(s, t_next, &reached);
        s->dirty = 1;
        s->comm_time = reached;
        *lastSuccessfulTime = reached;
        if (o == STEP_CONTINUE) return fmi3OK;
        if (o == STEP_TERMINATE) {
            s->terminated = 1;
            *terminateSimulation = *earlyReturn = true;
            slave_log(s, fmi3OK, "logEvents", "the model ends at t = %.17g", reached);
            return fmi3OK;
        }
        if (s->event_mode_used && s->early_return_allowed) {
            s->event_pending = 1;
            *eventHandlingNeeded = *earlyReturn = true;
            return fmi3OK;
        }
        model_event(s, s->data, reached);
        if (reached >= t_next) return fmi3OK;
    }
}

/* What this layer does not offer: the functions exist (importers resolve them all) and
 * answer fmi3Error with the reason. */
#pragma GCC diagnostic ignored "-Wunused-parameter"
#define UNSUPPORTED(name, ...)                                                                           \
    fmi3Status name(fmi3Instance instance_, ##__VA_ARGS__) {                                             \
        trace(instance_, #name);                                                                         \
        slave_log(instance_, fmi3Error, "logStatusError", "%s is not supported by this FMU", #name);     \
        return fmi3Error;                                                                                \
    }
UNSUPPORTED(fmi3GetClock, VRS, fmi3Clock values[])
UNSUPPORTED(fmi3SetClock, VRS, const fmi3Clock values[])
UNSUPPORTED(fmi3GetNumberOfVariableDependencies, fmi3ValueReference vr, size_t *n)
UNSUPPORTED(fmi3GetVariableDependencies, fmi3ValueReference d, size_t e[], fmi3ValueReference i[], size_t ei[],
            fmi3DependencyKind k[], size_t n)
UNSUPPORTED(fmi3GetFMUState, fmi3FMUState *state)
UNSUPPORTED(fmi3SetFMUState, fmi3FMUState state)
UNSUPPORTED(fmi3FreeFMUState, fmi3FMUState *state)
UNSUPPORTED(fmi3SerializedFMUStateSize, fmi3FMUState state, size_t *size)
UNSUPPORTED(fmi3SerializeFMUState, fmi3FMUState state, fmi3Byte bytes[], size_t size)
UNSUPPORTED(fmi3DeserializeFMUState, const fmi3Byte bytes[], size_t size, fmi3FMUState *state)
UNSUPPORTED(fmi3GetDirectionalDerivative, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
            size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 out[], size_t no)
UNSUPPORTED(fmi3GetAdjointDerivative, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
            size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 out[], size_t no)
UNSUPPORTED(fmi3EnterConfigurationMode)
UNSUPPORTED(fmi3ExitConfigurationMode)
UNSUPPORTED(fmi3GetIntervalDecimal, VRS, fmi3Float64 i[], fmi3IntervalQualifier q[])
UNSUPPORTED(fmi3GetIntervalFraction, VRS, fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[])
UNSUPPORTED(fmi3GetShiftDecimal, VRS, fmi3Float64 shifts[])
UNSUPPORTED(fmi3GetShiftFraction, VRS, fmi3UInt64 c[], fmi3UInt64 r[])
UNSUPPORTED(fmi3SetIntervalDecimal, VRS, const fmi3Float64 i[])
UNSUPPORTED(fmi3SetIntervalFraction, VRS, const fmi3UInt64 c[], const fmi3UInt64 r[])
UNSUPPORTED(fmi3SetShiftDecimal, VRS, const fmi3Float64 shifts[])
UNSUPPORTED(fmi3SetShiftFraction, VRS, const fmi3UInt64 c[], const fmi3UInt64 r[])
UNSUPPORTED(fmi3EvaluateDiscreteStates)
UNSUPPORTED(fmi3EnterContinuousTimeMode)
UNSUPPORTED(fmi3CompletedIntegratorStep, fmi3Boolean no, fmi3Boolean *e, fmi3Boolean *t)
UNSUPPORTED(fmi3SetTime, fmi3Float64 time)
UNSUPPORTED(fmi3SetContinuousStates, const fmi3Float64 x[], size_t n)
UNSUPPORTED(fmi3GetContinuousStateDerivatives, fmi3Float64 dx[], size_t n)
UNSUPPORTED(fmi3GetEventIndicators, fmi3Float64 z[], size_t n)
UNSUPPORTED(fmi3GetContinuousStates, fmi3Float64 x[], size_t n)
UNSUPPORTED(fmi3GetNominalsOfContinuousStates, fmi3Float64 x[], size_t n)
UNSUPPORTED(fmi3GetNumberOfEventIndicators, size_t *n)
UNSUPPORTED(fmi3GetNumberOfContinuousStates, size_t *n)
UNSUPPORTED(fmi3GetOutputDerivatives, VRS, const fmi3Int32 orders[], fmi3Float64 values[], size_t n)
UNSUPPORTED(fmi3ActivateModelPartition, fmi3ValueReference clock, fmi3Float64 t)

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logMessage) {
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", "this FMU offers co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", "this FMU offers co-simulation only");
    return NULL;
}
