/* One generic FMI 2.0 co-simulation slave for the C test FMUs: the 34 functions of the
 * common and co-simulation API, written once and linked with one model file (see
 * slave.h for the contract). It exists so that our master and fmpy can be compared on
 * FMUs that neither our Rust FMU framework nor pythonfmu produced, with the
 * behaviours the Reference FMUs exercise: continuous states with declared derivatives,
 * a model ending itself with fmi2Discard + fmi2Terminated inside a step, and every
 * variable type.
 *
 * What it checks, because a master under test must meet these answers:
 * - the state machine: which calls are allowed in which mode (instantiated,
 *   initialization mode, step mode, terminated), an error with a message otherwise;
 * - NULL arrays and unknown value references (or one of another type) give fmi2Error
 *   and say which;
 * - fmi2DoStep at a communication point other than where the last step ended (beyond
 *   rounding) is refused, as are steps after the model terminated;
 * - fmi2GetRealStatus(fmi2LastSuccessfulTime) and fmi2GetBooleanStatus(fmi2Terminated)
 *   answer; the other status kinds answer fmi2Discard ("not available"), as FMI 2.0
 *   §4.2.3 allows for a slave that never runs asynchronously;
 * - FMU state (get, set, free) copies the layer's time keeping and the model data, for a
 *   model that offers it (MODEL_CAN_GET_AND_SET_FMU_STATE); its serialization, directional derivatives and input/output derivatives exist as symbols
 *   and answer fmi2Error "not supported", as the modelDescription's capability flags
 *   announce. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "slave.h"

typedef enum { ST_INSTANTIATED, ST_INITIALIZATION, ST_STEP, ST_TERMINATED } Mode;

struct Slave {
    fmi2CallbackFunctions cb;
    char *name;
    int logging_on;
    unsigned categories; /* bit per entry of CATEGORIES; all set when none were named */
    Mode mode;
    void *data;
    int dirty; /* outputs need model_calculate before the next get */
    double start_time;
    double comm_time; /* where the last communication step ended: the next must start here */
    uint64_t grid_steps; /* internal solver steps taken: the model's time is start_time + n·dt */
    int terminated;
    double last_successful_time;
};

static const char *const CATEGORIES[] = {"logEvents", "logStatusWarning", "logStatusError", "logCalls"};
#define CATEGORY_COUNT (sizeof CATEGORIES / sizeof CATEGORIES[0])

static unsigned category_bit(const char *category) {
    for (unsigned i = 0; i < CATEGORY_COUNT; i++)
        if (strcmp(category, CATEGORIES[i]) == 0) return 1u << i;
    return 0;
}

void slave_log(Slave *s, fmi2Status status, const char *category, const char *format, ...) {
    if (!s || !s->cb.logger) return;
    int always = status == fmi2Warning || status == fmi2Error || status == fmi2Fatal || status == fmi2Discard;
    if (!always && !(s->logging_on && (s->categories & category_bit(category)))) return;
    char text[1024], escaped[2048];
    va_list ap;
    va_start(ap, format);
    vsnprintf(text, sizeof text, format, ap);
    va_end(ap);
    /* The logger's message is itself a printf format: a '%' in the text must not be read
     * as a conversion by the master. */
    size_t j = 0;
    for (size_t i = 0; text[i] && j + 2 < sizeof escaped; i++) {
        if (text[i] == '%') escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    s->cb.logger(s->cb.componentEnvironment, s->name, status, category, escaped);
}

static const char *mode_name(Mode m) {
    switch (m) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INITIALIZATION: return "initialization mode";
    case ST_STEP: return "step mode";
    case ST_TERMINATED: return "terminated";
    }
    return "?";
}

/* fmi2Error unless the instance is in one of the modes in `allowed` (a bit mask of 1 << Mode). */
static fmi2Status require(Slave *s, const char *function, unsigned allowed) {
    if (allowed & (1u << s->mode)) return fmi2OK;
    slave_log(s, fmi2Error, "logStatusError", "%s is not allowed in %s", function, mode_name(s->mode));
    return fmi2Error;
}

#define IN(m) (1u << (m))

static const VarInfo *lookup(fmi2ValueReference vr, VarType type) {
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++)
        if (MODEL_VARIABLES[i].vr == vr && MODEL_VARIABLES[i].type == type) return &MODEL_VARIABLES[i];
    return NULL;
}

static const char *type_name(VarType t) {
    switch (t) {
    case VT_REAL: return "Real";
    case VT_INTEGER: return "Integer";
    case VT_BOOLEAN: return "Boolean";
    case VT_STRING: return "String";
    }
    return "?";
}

static void *field(Slave *s, const VarInfo *v) { return (char *)s->data + v->offset; }

/* ---------------------------------------------------------------- common functions */

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[]) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (nCategories > 0 && !categories) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2SetDebugLogging: categories is NULL with nCategories = %zu", nCategories);
        return fmi2Error;
    }
    unsigned bits = 0;
    for (size_t i = 0; i < nCategories; i++) {
        unsigned b = categories[i] ? category_bit(categories[i]) : 0;
        if (!b) {
            slave_log(s, fmi2Error, "logStatusError", "fmi2SetDebugLogging: unknown log category \"%s\"",
                      categories[i] ? categories[i] : "(NULL)");
            return fmi2Error;
        }
        bits |= b;
    }
    s->logging_on = loggingOn != fmi2False;
    s->categories = nCategories == 0 ? ~0u : bits;
    return fmi2OK;
}

static void reset_values(Slave *s) {
    memset(s->data, 0, MODEL_DATA_SIZE);
    model_set_start_values(s->data);
    s->dirty = 1;
    s->start_time = 0.0;
    s->comm_time = 0.0;
    s->grid_steps = 0;
    s->terminated = 0;
    s->last_successful_time = 0.0;
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->logger || !functions->allocateMemory || !functions->freeMemory) return NULL;
    /* A temporary slave, so that the refusals below reach the master's logger. */
    Slave probe = {.cb = *functions, .name = (char *)(instanceName ? instanceName : "?")};
    if (!instanceName || !*instanceName) {
        slave_log(&probe, fmi2Error, "logStatusError", "fmi2Instantiate: the instance name is missing");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        slave_log(&probe, fmi2Error, "logStatusError", "fmi2Instantiate: this FMU supports co-simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        slave_log(&probe, fmi2Error, "logStatusError", "fmi2Instantiate: GUID %s does not match this binary's %s",
                  fmuGUID ? fmuGUID : "(NULL)", MODEL_GUID);
        return NULL;
    }
    Slave *s = functions->allocateMemory(1, sizeof(Slave));
    char *name = functions->allocateMemory(strlen(instanceName) + 1, 1);
    void *data = functions->allocateMemory(1, MODEL_DATA_SIZE);
    if (!s || !name || !data) {
        if (s) functions->freeMemory(s);
        if (name) functions->freeMemory(name);
        if (data) functions->freeMemory(data);
        slave_log(&probe, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory");
        return NULL;
    }
    memset(s, 0, sizeof *s);
    strcpy(name, instanceName);
    s->cb = *functions;
    s->name = name;
    s->data = data;
    s->logging_on = loggingOn != fmi2False;
    s->categories = ~0u;
    s->mode = ST_INSTANTIATED;
    reset_values(s);
    slave_log(s, fmi2OK, "logCalls", "fmi2Instantiate");
    return s;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
    Slave *s = c;
    if (!s) return;
    fmi2CallbackFreeMemory release = s->cb.freeMemory;
    release(s->data);
    release(s->name);
    release(s);
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance; /* a fixed-step solver has no tolerance to honour */
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2SetupExperiment", IN(ST_INSTANTIATED))) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2SetupExperiment: start %g, stop %g", startTime, stopTime);
        return fmi2Error;
    }
    s->start_time = startTime;
    s->comm_time = startTime;
    s->last_successful_time = startTime;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2EnterInitializationMode", IN(ST_INSTANTIATED))) return fmi2Error;
    s->mode = ST_INITIALIZATION;
    s->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2ExitInitializationMode", IN(ST_INITIALIZATION))) return fmi2Error;
    if (model_initialize(s, s->data, s->start_time) != fmi2OK) return fmi2Error;
    s->mode = ST_STEP;
    s->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2Terminate", IN(ST_STEP))) return fmi2Error;
    s->mode = ST_TERMINATED;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Slave *s = c;
    if (!s) return fmi2Error;
    s->mode = ST_INSTANTIATED;
    reset_values(s);
    return fmi2OK;
}

/* ---------------------------------------------------------------- getters and setters */

static fmi2Status check_access(Slave *s, const char *function, const fmi2ValueReference vr[], size_t nvr,
                               const void *values, int setting) {
    if (setting) {
        if (require(s, function, IN(ST_INSTANTIATED) | IN(ST_INITIALIZATION) | IN(ST_STEP))) return fmi2Error;
    } else if (require(s, function, IN(ST_INITIALIZATION) | IN(ST_STEP) | IN(ST_TERMINATED))) {
        return fmi2Error;
    }
    if (nvr > 0 && (!vr || !values)) {
        slave_log(s, fmi2Error, "logStatusError", "%s: %s is NULL with nvr = %zu", function, !vr ? "vr" : "value", nvr);
        return fmi2Error;
    }
    return fmi2OK;
}

/* The variable for vr[i] of `type`, or NULL after logging why not. */
static const VarInfo *variable(Slave *s, const char *function, fmi2ValueReference vr, VarType type, int setting) {
    const VarInfo *v = lookup(vr, type);
    if (!v) {
        slave_log(s, fmi2Error, "logStatusError", "%s: no %s variable has value reference %u", function, type_name(type), vr);
        return NULL;
    }
    if (setting) {
        int ok = v->settable == SET_INPUT || (v->settable == SET_INITIAL && s->mode != ST_STEP);
        if (!ok) {
            slave_log(s, fmi2Error, "logStatusError", "%s: %s (value reference %u) cannot be set in %s", function, v->name, vr,
                      mode_name(s->mode));
            return NULL;
        }
    }
    return v;
}

static void refresh(Slave *s) {
    if (s->dirty) {
        model_calculate(s->data);
        s->dirty = 0;
    }
}

#define GETTER(fn, T, TYPE)                                                                                    \
    FMI2_EXPORT fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T value[]) {        \
        Slave *s = c;                                                                                          \
        if (!s) return fmi2Error;                                                                              \
        if (check_access(s, #fn, vr, nvr, value, 0)) return fmi2Error;                                         \
        refresh(s);                                                                                            \
        for (size_t i = 0; i < nvr; i++) {                                                                     \
            const VarInfo *v = variable(s, #fn, vr[i], TYPE, 0);                                               \
            if (!v) return fmi2Error;                                                                          \
            value[i] = *(T *)field(s, v);                                                                      \
        }                                                                                                      \
        return fmi2OK;                                                                                         \
    }

GETTER(fmi2GetReal, fmi2Real, VT_REAL)
GETTER(fmi2GetInteger, fmi2Integer, VT_INTEGER)
GETTER(fmi2GetBoolean, fmi2Boolean, VT_BOOLEAN)

FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (check_access(s, "fmi2GetString", vr, nvr, value, 0)) return fmi2Error;
    refresh(s);
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = variable(s, "fmi2GetString", vr[i], VT_STRING, 0);
        if (!v) return fmi2Error;
        value[i] = (const char *)field(s, v); /* valid until the next call that changes it */
    }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (check_access(s, "fmi2SetReal", vr, nvr, value, 1)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = variable(s, "fmi2SetReal", vr[i], VT_REAL, 1);
        if (!v) return fmi2Error;
        *(fmi2Real *)field(s, v) = value[i];
    }
    s->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Integer value[]) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (check_access(s, "fmi2SetInteger", vr, nvr, value, 1)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = variable(s, "fmi2SetInteger", vr[i], VT_INTEGER, 1);
        if (!v) return fmi2Error;
        *(fmi2Integer *)field(s, v) = value[i];
    }
    s->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[]) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (check_access(s, "fmi2SetBoolean", vr, nvr, value, 1)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = variable(s, "fmi2SetBoolean", vr[i], VT_BOOLEAN, 1);
        if (!v) return fmi2Error;
        *(fmi2Boolean *)field(s, v) = value[i] != fmi2False; /* any non-zero C int is true */
    }
    s->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[]) {
    Slave *s = c;
    if (!s) return fmi2Error;
    if (check_access(s, "fmi2SetString", vr, nvr, value, 1)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = variable(s, "fmi2SetString", vr[i], VT_STRING, 1);
        if (!v) return fmi2Error;
        if (!value[i]) {
            slave_log(s, fmi2Error, "logStatusError", "fmi2SetString: value[%zu] (%s) is NULL", i, v->name);
            return fmi2Error;
        }
        if (strlen(value[i]) >= MODEL_STRING_CAPACITY) {
            slave_log(s, fmi2Error, "logStatusError", "fmi2SetString: %s takes at most %d bytes", v->name,
                      MODEL_STRING_CAPACITY - 1);
            return fmi2Error;
        }
        strcpy((char *)field(s, v), value[i]);
    }
    s->dirty = 1;
    return fmi2OK;
}

/* ---------------------------------------------------------------- not supported */

static fmi2Status unsupported(fmi2Component c, const char *function, const char *flag) {
    Slave *s = c;
    if (s) slave_log(s, fmi2Error, "logStatusError", "%s is not supported (%s)", function, flag);
    return fmi2Error;
}

/* FMU state: a copy of the layer's time keeping and the model data (plain data by the
 * contract of slave.h), in memory from the master's allocator; for the models that set
 * MODEL_CAN_GET_AND_SET_FMU_STATE, as their descriptions announce. */
#define STATE_MAGIC 0x53544154u
typedef struct {
    uint32_t magic;
    Mode mode;
    int dirty, terminated;
    double comm_time, last_successful_time;
    uint64_t grid_steps;
    /* MODEL_DATA_SIZE bytes of model data follow */
} SavedState;

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    if (!MODEL_CAN_GET_AND_SET_FMU_STATE) return unsupported(c, "fmi2GetFMUstate", "canGetAndSetFMUstate=\"false\"");
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2GetFMUstate", IN(ST_INITIALIZATION) | IN(ST_STEP) | IN(ST_TERMINATED))) return fmi2Error;
    if (!state) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2GetFMUstate: state is NULL");
        return fmi2Error;
    }
    SavedState *saved = *state;
    if (saved && saved->magic != STATE_MAGIC) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2GetFMUstate: *state is no state of this FMU");
        return fmi2Error;
    }
    if (!saved) {
        saved = s->cb.allocateMemory(1, sizeof(SavedState) + MODEL_DATA_SIZE);
        if (!saved) {
            slave_log(s, fmi2Error, "logStatusError", "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    saved->magic = STATE_MAGIC;
    saved->mode = s->mode;
    saved->dirty = s->dirty;
    saved->terminated = s->terminated;
    saved->comm_time = s->comm_time;
    saved->last_successful_time = s->last_successful_time;
    saved->grid_steps = s->grid_steps;
    memcpy(saved + 1, s->data, MODEL_DATA_SIZE);
    *state = saved;
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    if (!MODEL_CAN_GET_AND_SET_FMU_STATE) return unsupported(c, "fmi2SetFMUstate", "canGetAndSetFMUstate=\"false\"");
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2SetFMUstate", IN(ST_INITIALIZATION) | IN(ST_STEP) | IN(ST_TERMINATED))) return fmi2Error;
    const SavedState *saved = state;
    if (!saved || saved->magic != STATE_MAGIC) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2SetFMUstate: no state of this FMU");
        return fmi2Error;
    }
    s->mode = saved->mode;
    s->dirty = saved->dirty;
    s->terminated = saved->terminated;
    s->comm_time = saved->comm_time;
    s->last_successful_time = saved->last_successful_time;
    s->grid_steps = saved->grid_steps;
    memcpy(s->data, saved + 1, MODEL_DATA_SIZE);
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    if (!MODEL_CAN_GET_AND_SET_FMU_STATE) return unsupported(c, "fmi2FreeFMUstate", "canGetAndSetFMUstate=\"false\"");
    Slave *s = c;
    if (!s || !state) return fmi2Error;
    SavedState *saved = *state;
    if (saved) {
        if (saved->magic != STATE_MAGIC) {
            slave_log(s, fmi2Error, "logStatusError", "fmi2FreeFMUstate: no state of this FMU");
            return fmi2Error;
        }
        saved->magic = 0;
        s->cb.freeMemory(saved);
    }
    *state = NULL;
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)state;
    (void)size;
    return unsupported(c, "fmi2SerializedFMUstateSize", "canSerializeFMUstate=\"false\"");
}
FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    (void)state;
    (void)bytes;
    (void)size;
    return unsupported(c, "fmi2SerializeFMUstate", "canSerializeFMUstate=\"false\"");
}
FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    (void)bytes;
    (void)size;
    (void)state;
    return unsupported(c, "fmi2DeSerializeFMUstate", "canSerializeFMUstate=\"false\"");
}
FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[], size_t nUnknown,
                                                    const fmi2ValueReference vKnown[], size_t nKnown,
                                                    const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown, (void)nUnknown, (void)vKnown, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative=\"false\"");
}
FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs=\"false\"");
}
FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder=\"0\"");
}
FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep", "fmi2DoStep never returns fmi2Pending");
}

/* ---------------------------------------------------------------- stepping */

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    Slave *s = c;
    if (!s) return fmi2Error;
    if (require(s, "fmi2DoStep", IN(ST_STEP))) return fmi2Error;
    if (s->terminated) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2DoStep: the model terminated at t = %.17g", s->last_successful_time);
        return fmi2Error;
    }
    const double t = currentCommunicationPoint, h = communicationStepSize;
    if (!isfinite(t) || !isfinite(h) || !(h > 0.0)) {
        slave_log(s, fmi2Error, "logStatusError", "fmi2DoStep: point %.17g, step %.17g", t, h);
        return fmi2Error;
    }
    /* The master's clock may round (fmpy's simulate_ssp accumulates t += h): a point
     * within a few ulps of the time scale, or a millionth of the step, is where the
     * last step ended. */
    const double tolerance = fmax(64 * 2.220446049250313e-16 * fmax(1.0, fabs(s->comm_time)), 1e-6 * h);
    if (fabs(t - s->comm_time) > tolerance) {
        slave_log(s, fmi2Error, "logStatusError",
                  "fmi2DoStep: communication point %.17g, but the last step ended at %.17g", t, s->comm_time);
        return fmi2Error;
    }
    /* Re-anchored at the master's point: its clock is the reference, the check above
     * only absorbs its rounding. */
    const double target = t + h;
    s->dirty = 1;
    double t_end = target;
    if (MODEL_FIXED_STEP > 0.0) {
        const double dt = MODEL_FIXED_STEP;
        /* Solver steps whose end lies within the communication step (a millionth of dt
         * of slack absorbs rounding of the master's points). */
        while (s->start_time + (double)(s->grid_steps + 1) * dt <= target + 1e-6 * dt) {
            const double a = s->start_time + (double)s->grid_steps * dt;
            const double b = s->start_time + (double)(s->grid_steps + 1) * dt;
            if (model_step(s, s->data, a, b, &t_end) == STEP_TERMINATE) goto terminated;
            s->grid_steps++;
        }
    } else if (model_step(s, s->data, t, target, &t_end) == STEP_TERMINATE) {
        goto terminated;
    }
    s->comm_time = target;
    s->last_successful_time = target;
    return fmi2OK;

terminated:
    s->terminated = 1;
    s->last_successful_time = t_end;
    s->comm_time = t_end;
    slave_log(s, fmi2Discard, "logEvents", "the model ended itself at t = %.17g, inside the step from %.17g", t_end, t);
    return fmi2Discard;
}

static fmi2Status status_check(Slave *s, const char *function, const void *value) {
    if (!s) return fmi2Error;
    if (!value) {
        slave_log(s, fmi2Error, "logStatusError", "%s: value is NULL", function);
        return fmi2Error;
    }
    return require(s, function, IN(ST_STEP) | IN(ST_TERMINATED));
}

static fmi2Status not_available(Slave *s, const char *function, int kind) {
    slave_log(s, fmi2Discard, "logStatusError", "%s: status kind %d is not available from this slave", function, kind);
    return fmi2Discard;
}

FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value) {
    Slave *s = c;
    if (status_check(s, "fmi2GetStatus", value)) return fmi2Error;
    return not_available(s, "fmi2GetStatus", kind);
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value) {
    Slave *s = c;
    if (status_check(s, "fmi2GetRealStatus", value)) return fmi2Error;
    if (kind != fmi2LastSuccessfulTime) return not_available(s, "fmi2GetRealStatus", kind);
    *value = s->last_successful_time;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value) {
    Slave *s = c;
    if (status_check(s, "fmi2GetIntegerStatus", value)) return fmi2Error;
    return not_available(s, "fmi2GetIntegerStatus", kind);
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value) {
    Slave *s = c;
    if (status_check(s, "fmi2GetBooleanStatus", value)) return fmi2Error;
    if (kind != fmi2Terminated) return not_available(s, "fmi2GetBooleanStatus", kind);
    *value = s->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value) {
    Slave *s = c;
    if (status_check(s, "fmi2GetStringStatus", value)) return fmi2Error;
    return not_available(s, "fmi2GetStringStatus", kind);
}
