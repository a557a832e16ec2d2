/* LinearGain's equation computed only in the step, as some exporters do (pythonfmu's
 * Gain among them):
 *     y(t + h) = k·u + c + r·(t + h),  u the input held over the step,
 * while the description still declares y's direct feedthrough on u. Set at a
 * communication point, u changes nothing until the next step, so a loop of two of them
 * cannot be solved at a point; with FMU state offered, a master can solve it on the
 * step (roll back, set u, step again) and gets LinearGain's closed form at every point
 * after the first. y at the start is the equation at the initial input. */
#include <stddef.h>

#include "../slave.h"

typedef struct {
    fmi2Real u, y, k, c, r, time;
} StepGain;

const char MODEL_GUID[] = "{0c4e7a92-6b3d-4f15-8e2a-5d9b1c7f3e60}";
const double MODEL_FIXED_STEP = 0.0;
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 1;
const size_t MODEL_DATA_SIZE = sizeof(StepGain);

#define VAR(vr, name, type, settable) {vr, #name, type, settable, offsetof(StepGain, name)}
const VarInfo MODEL_VARIABLES[] = {
    VAR(1, u, VT_REAL, SET_INPUT),
    VAR(2, y, VT_REAL, SET_NEVER),
    VAR(3, k, VT_REAL, SET_INITIAL),
    VAR(4, c, VT_REAL, SET_INITIAL),
    VAR(5, r, VT_REAL, SET_INITIAL),
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    StepGain *m = data;
    m->k = 0.5;
    m->c = 1.0;
    m->r = 0.0;
}

static void output(StepGain *m) {
    m->y = m->k * m->u + m->c + m->r * m->time;
}

void model_calculate(void *data) {
    (void)data; /* y changes only in the step */
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    (void)s;
    StepGain *m = data;
    m->time = start_time;
    output(m);
    return fmi2OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)s, (void)t, (void)t_end;
    StepGain *m = data;
    m->time = t_next;
    output(m);
    return STEP_CONTINUE;
}
