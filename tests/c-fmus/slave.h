/* The contract between the shared co-simulation layer (slave.c) and one model file.
 *
 * slave.c implements the 34 functions of the FMI 2.0 common and co-simulation API once:
 * the state machine, argument checks, value access through the model's variable table,
 * logging, status queries. A model supplies only its data, its variable table and four
 * small functions. Time handling is shared too: a model with an internal solver step
 * (MODEL_FIXED_STEP > 0) is stepped on its own grid t0 + n·dt, so its results depend on
 * how many grid steps a communication step covers, not on the last bits of the master's
 * time arithmetic. That is what makes the results of two masters (ours: t = k·h, fmpy's
 * simulate_ssp: t += h) comparable bit for bit, and what FMI 2.0 §4.2.2 asks of an FMU
 * whose master chooses the communication points. */
#ifndef TEST_FMU_SLAVE_H
#define TEST_FMU_SLAVE_H

#include "fmi2_abi.h"

typedef enum { VT_REAL, VT_INTEGER, VT_BOOLEAN, VT_STRING } VarType;

/* When fmi2Set* may change a variable (FMI 2.0 §3.2.3 / §4.2.4, the co-simulation table):
 * SET_INITIAL: parameters with variability fixed and start values (initial exact/approx),
 *   from instantiation until fmi2ExitInitializationMode;
 * SET_INPUT: inputs, also during stepping;
 * SET_NEVER: outputs, locals, derivatives. */
typedef enum { SET_NEVER, SET_INITIAL, SET_INPUT } Settable;

/* Strings live in fixed buffers inside the model data: no ownership to track. */
#define MODEL_STRING_CAPACITY 256
typedef char ModelString[MODEL_STRING_CAPACITY];

typedef struct {
    fmi2ValueReference vr;
    const char *name;
    VarType type;
    Settable settable;
    size_t offset; /* offsetof(the model's struct, field): fmi2Real, fmi2Integer, fmi2Boolean or ModelString */
} VarInfo;

typedef struct Slave Slave;

/* Logs through the master's logger: errors and warnings always, other statuses only
 * with loggingOn. printf-style; the text reaches the logger with '%' escaped. */
void slave_log(Slave *s, fmi2Status status, const char *category, const char *format, ...)
    __attribute__((format(printf, 4, 5)));

/* Each model file defines these. */
extern const char MODEL_GUID[];
extern const VarInfo MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;
extern const size_t MODEL_DATA_SIZE;
/* Internal solver step in seconds, or 0 for a model without dynamics (stepped in one go). */
extern const double MODEL_FIXED_STEP;
/* 1: the layer offers fmi2GetFMUstate/SetFMUstate/FreeFMUstate (the description then says
 * canGetAndSetFMUstate="true"); 0: they answer fmi2Error "not supported". */
extern const int MODEL_CAN_GET_AND_SET_FMU_STATE;

/* The start values of the modelDescription.xml, into zeroed model data. */
void model_set_start_values(void *data);
/* At fmi2ExitInitializationMode, after every start value and input is set. Returns
 * fmi2OK, or fmi2Error after logging why (e.g. a parameter out of range). */
fmi2Status model_initialize(Slave *s, void *data, double start_time);
/* Outputs and derivatives from the states, inputs and parameters. The layer calls it
 * before any fmi2Get* that follows a change (a set or a step). */
void model_calculate(void *data);

typedef enum { STEP_CONTINUE, STEP_TERMINATE } StepOutcome;
/* Advances the states from t to t_next (t_next - t = MODEL_FIXED_STEP, or the whole
 * communication step for a model without a fixed step). A model that reaches its end
 * inside the interval stops there, stores the time in *t_end and returns
 * STEP_TERMINATE: the layer then answers the step with fmi2Discard, fmi2Terminated = true
 * and fmi2LastSuccessfulTime = *t_end, and the outputs stay readable at that time. */
StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end);

#endif
