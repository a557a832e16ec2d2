/* A linear feedthrough FMU for algebraic loops with a closed-form answer:
 *     y = k·u + c + r·t
 * at every communication point t (y follows the input set at t, declared as direct
 * feedthrough), so two of them coupled y_a → u_b, y_b → u_a solve
 *     y_a = (c_a + r_a·t + k_a·(c_b + r_b·t)) / (1 − k_a·k_b),
 * unique unless k_a·k_b = 1. |k_a·k_b| < 1: plain fixed-point iteration converges;
 * |k_a·k_b| > 1: it diverges, Newton's method still solves it in one step. The time of
 * the point is the model's own (start, then each step's end), so t is exact on the
 * master's grid. No dynamics: MODEL_FIXED_STEP = 0.
 *
 * With STEP_GAIN defined (StepGain/model.c) the same equation is computed only in the
 * step, from the input held over it, while the description still declares the
 * feedthrough (as pythonfmu's Gain behaves), and FMU state is offered: a loop of two
 * cannot be solved at a point, only on the step by rollback. */
#include <stddef.h>

#include "../slave.h"

typedef struct {
    fmi2Real u, y, k, c, r, time;
} LinearGain;

#ifdef STEP_GAIN
const char MODEL_GUID[] = "{0c4e7a92-6b3d-4f15-8e2a-5d9b1c7f3e60}";
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 1;
#else
const char MODEL_GUID[] = "{5d0e8c61-2f4b-4c1a-9e37-8b1f6a2d4c55}";
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 0;
#endif
const double MODEL_FIXED_STEP = 0.0;
const size_t MODEL_DATA_SIZE = sizeof(LinearGain);

#define VAR(vr, name, type, settable) {vr, #name, type, settable, offsetof(LinearGain, name)}
const VarInfo MODEL_VARIABLES[] = {
    VAR(1, u, VT_REAL, SET_INPUT),
    VAR(2, y, VT_REAL, SET_NEVER),
    VAR(3, k, VT_REAL, SET_INITIAL),
    VAR(4, c, VT_REAL, SET_INITIAL),
    VAR(5, r, VT_REAL, SET_INITIAL),
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    LinearGain *m = data;
    m->k = 0.5;
    m->c = 1.0;
    m->r = 0.0;
}

static void output(LinearGain *m) {
    m->y = m->k * m->u + m->c + m->r * m->time;
}

void model_calculate(void *data) {
#ifdef STEP_GAIN
    (void)data; /* y changes only in the step */
#else
    output(data);
#endif
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    (void)s;
    LinearGain *m = data;
    m->time = start_time;
    output(m);
    return fmi2OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)s, (void)t, (void)t_end;
    LinearGain *m = data;
    m->time = t_next;
#ifdef STEP_GAIN
    output(m);
#endif
    return STEP_CONTINUE;
}
