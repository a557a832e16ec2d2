/* One mass of the two-mass oscillator split into two FMUs (displacement coupling):
 *     m·x'' = −c·x − d·x' + c_c·(x_other − x) + d_c·(v_other − v)
 * with the other mass's position and speed as inputs, held over each communication
 * step, and its own position and speed as outputs (no direct feedthrough). Two of them
 * coupled both ways are the classic co-simulation test system, whose monolithic solution
 * (a linear ODE of four states) the tests compute exactly; the coupling's error then is
 * the master's alone. Inside a step the model integrates with classical RK4 in equal
 * substeps of at most 1 ms (MODEL_FIXED_STEP = 0: the whole communication step is the
 * model's), so every communication step size is taken as asked, and it offers FMU state
 * (the layer's get/set) for a master that rolls rejected steps back. */
#include <math.h>
#include <stddef.h>

#include "../slave.h"

typedef struct {
    fmi2Real x_other, v_other, x, v, m, c, d, c_c, d_c, x0, v0;
} Mass;

const char MODEL_GUID[] = "{9b3e2a70-4c1d-4f8e-a5b6-1d7c3e9f0a22}";
const double MODEL_FIXED_STEP = 0.0;
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 1;
const size_t MODEL_DATA_SIZE = sizeof(Mass);

#define VAR(vr, name, type, settable) {vr, #name, type, settable, offsetof(Mass, name)}
const VarInfo MODEL_VARIABLES[] = {
    VAR(1, x_other, VT_REAL, SET_INPUT),
    VAR(2, v_other, VT_REAL, SET_INPUT),
    VAR(3, x, VT_REAL, SET_NEVER),
    VAR(4, v, VT_REAL, SET_NEVER),
    VAR(5, m, VT_REAL, SET_INITIAL),
    VAR(6, c, VT_REAL, SET_INITIAL),
    VAR(7, d, VT_REAL, SET_INITIAL),
    VAR(8, c_c, VT_REAL, SET_INITIAL),
    VAR(9, d_c, VT_REAL, SET_INITIAL),
    VAR(10, x0, VT_REAL, SET_INITIAL),
    VAR(11, v0, VT_REAL, SET_INITIAL),
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Mass *m = data;
    m->m = 1.0;
    m->c = 10.0;
    m->d = 0.5;
    m->c_c = 100.0;
    m->d_c = 1.0;
    m->x0 = 0.0;
    m->v0 = 0.0;
}

void model_calculate(void *data) {
    (void)data; /* the outputs are the states */
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    (void)start_time;
    Mass *m = data;
    if (!(m->m > 0.0)) {
        slave_log(s, fmi2Error, "logStatusError", "m = %g must be > 0", m->m);
        return fmi2Error;
    }
    m->x = m->x0;
    m->v = m->v0;
    return fmi2OK;
}

static double acceleration(const Mass *m, double x, double v) {
    return (-m->c * x - m->d * v + m->c_c * (m->x_other - x) + m->d_c * (m->v_other - v)) / m->m;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)s, (void)t_end;
    Mass *m = data;
    const int n = (int)ceil((t_next - t) / 1e-3 - 1e-9);
    const double h = (t_next - t) / (n > 0 ? n : 1);
    for (int i = 0; i < (n > 0 ? n : 1); i++) {
        const double x = m->x, v = m->v;
        const double k1x = v, k1v = acceleration(m, x, v);
        const double k2x = v + 0.5 * h * k1v, k2v = acceleration(m, x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v, k3v = acceleration(m, x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = acceleration(m, x + h * k3x, v + h * k3v);
        m->x = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        m->v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    return STEP_CONTINUE;
}
