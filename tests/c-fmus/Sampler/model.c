/* A sampled component, as a discrete controller is: it can only step by its own sample
 * period (canHandleVariableCommunicationStepSize="false"), holds its input from one
 * instant to the next and integrates it by forward Euler,
 *     y(t_k + T) = y(t_k) + T·u(t_k),
 * so y after n steps is the sum of T·u over the inputs it was given at its instants.
 * Every step is checked against the sample grid: `off_grid` counts the steps that did not
 * start on start + steps·period or were not exactly `period` long (a master that
 * respects the period leaves it at 0); `last_point` and `last_step` are the last step's
 * arguments. No FMU state (it never needs rolling back), no direct feedthrough. */
#include <math.h>
#include <stddef.h>

#include "../slave.h"

typedef struct {
    fmi2Real u, y, last_point, last_step, period, start;
    fmi2Integer steps, off_grid;
} Sampler;

const char MODEL_GUID[] = "{3f6c1b2e-8d4a-4e7b-9a15-c0d2e4f6a8b1}";
const double MODEL_FIXED_STEP = 0.0;
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 0;
const size_t MODEL_DATA_SIZE = sizeof(Sampler);

#define VAR(vr, name, type, settable) {vr, #name, type, settable, offsetof(Sampler, name)}
const VarInfo MODEL_VARIABLES[] = {
    VAR(1, u, VT_REAL, SET_INPUT),
    VAR(2, y, VT_REAL, SET_NEVER),
    VAR(3, last_point, VT_REAL, SET_NEVER),
    VAR(4, last_step, VT_REAL, SET_NEVER),
    VAR(5, steps, VT_INTEGER, SET_NEVER),
    VAR(6, off_grid, VT_INTEGER, SET_NEVER),
    VAR(7, period, VT_REAL, SET_INITIAL),
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Sampler *m = data;
    m->period = 0.05;
}

void model_calculate(void *data) {
    (void)data; /* the outputs are the states */
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    Sampler *m = data;
    if (!(m->period > 0.0)) {
        slave_log(s, fmi2Error, "logStatusError", "period = %g must be > 0", m->period);
        return fmi2Error;
    }
    m->start = start_time;
    m->last_point = start_time;
    return fmi2OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)t_end;
    Sampler *m = data;
    const double h = t_next - t;
    const double instant = m->start + (double)m->steps * m->period;
    if (fabs(h - m->period) > 1e-12 * m->period || fabs(t - instant) > 1e-9 * m->period) {
        m->off_grid++;
        slave_log(s, fmi2OK, "logEvents", "step (%.17g, %.17g) is off the grid of %g s", t, h, m->period);
    }
    m->y += h * m->u;
    m->last_point = t;
    m->last_step = h;
    m->steps++;
    return STEP_CONTINUE;
}
