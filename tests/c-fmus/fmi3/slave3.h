/* The contract between the shared FMI 3.0 co-simulation layer (slave3.c) and one model
 * file, the FMI 3.0 counterpart of ../slave.h. A model supplies its data, its variable
 * table and five small functions; the layer implements all 75 functions of the FMI 3.0
 * API (the co-simulation ones for real, the others answering fmi3Error "not supported"),
 * the state machine (instantiated, initialization, event, step, terminated), argument
 * checks with a logged reason, typed access by value reference with nValues checked,
 * event mode and early return, and the fixed solver grid of ../slave.h (a model with
 * MODEL_FIXED_STEP > 0 steps on t0 + n·dt, so two masters' results compare bit for bit).
 *
 * For the master's misuse tests every FMU on this layer can misbehave on request:
 *   TEST_FMU3_FAULT = "<fmi3DoStep|fmi3Terminate>:<error|fatal|discard>:<t>": that function,
 *     called at a time >= t (a step's communication point, or where the model is), answers
 *     that status;
 *   TEST_FMU_TRACE = a file: each call is appended to it as "<instance> <function>". */
#ifndef TEST_FMU_SLAVE3_H
#define TEST_FMU_SLAVE3_H

#include "fmi3_abi.h"

typedef enum {
    VT_FLOAT32, VT_FLOAT64, VT_INT8, VT_UINT8, VT_INT16, VT_UINT16, VT_INT32, VT_UINT32,
    VT_INT64, VT_UINT64, VT_BOOLEAN, VT_STRING, VT_BINARY
} VarType3;

/* As ../slave.h: SET_INITIAL until fmi3ExitInitializationMode, SET_INPUT always. */
typedef enum { SET_NEVER, SET_INITIAL, SET_INPUT } Settable;

#define MODEL_STRING_CAPACITY 256
typedef char ModelString[MODEL_STRING_CAPACITY];
typedef struct {
    size_t size;
    fmi3Byte bytes[MODEL_STRING_CAPACITY];
} ModelBinary;

typedef struct {
    fmi3ValueReference vr;
    const char *name;
    VarType3 type;
    Settable settable;
    size_t offset; /* of the field in the model's struct, of the C type of `type` (ModelString, ModelBinary) */
} VarInfo;

typedef struct Slave Slave;

void slave_log(Slave *s, fmi3Status status, const char *category, const char *format, ...)
    __attribute__((format(printf, 4, 5)));

extern const char MODEL_TOKEN[];
extern const VarInfo MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;
extern const size_t MODEL_DATA_SIZE;
/* Internal solver step in seconds, or 0 to step each interval in one go. */
extern const double MODEL_FIXED_STEP;

void model_set_start_values(void *data);
fmi3Status model_initialize(Slave *s, void *data, double start_time);
void model_calculate(void *data);

typedef enum { STEP_CONTINUE, STEP_EVENT, STEP_TERMINATE } StepOutcome;
/* Advances from t to t_next. STEP_EVENT: an event at *t_stop (t < *t_stop <= t_next),
 * the state advanced to it and the event not handled yet: with event mode used and
 * early return allowed the layer returns early there and the master's event mode
 * handles it (model_event), otherwise the layer handles it at once and steps on.
 * STEP_TERMINATE: the model ends at *t_stop (doStep answers terminateSimulation,
 * earlyReturn and lastSuccessfulTime = *t_stop). */
StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_stop);
/* Handles the pending event at time t (the discrete-state update). */
void model_event(Slave *s, void *data, double t);

#endif
