/* Van der Pol oscillator, the continuous-state test FMU:
 *     der(x0) = x1,   der(x1) = mu·(1 − x0²)·x1 − x0
 * integrated with classical RK4 on the layer's fixed grid (1 ms), so the result of a run
 * depends only on mu, the start values and how many grid steps were taken. Its
 * modelDescription declares the states' derivatives (`derivative=`, ModelStructure/
 * Derivatives) and lists them in InitialUnknowns, as FMI 2.0 §2.2.8 requires of every
 * FMU with continuous states, co-simulation ones included. */
#include <stddef.h>

#include "../slave.h"

typedef struct {
    fmi2Real x0, der_x0, x1, der_x1, mu;
} VanDerPol;

const char MODEL_GUID[] = "{c7f3a1d2-5b4e-4f60-9a8b-7d2e1c0f3a01}";
const double MODEL_FIXED_STEP = 1e-3;
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 0;
const size_t MODEL_DATA_SIZE = sizeof(VanDerPol);

const VarInfo MODEL_VARIABLES[] = {
    {1, "x0", VT_REAL, SET_INITIAL, offsetof(VanDerPol, x0)},
    {2, "der(x0)", VT_REAL, SET_NEVER, offsetof(VanDerPol, der_x0)},
    {3, "x1", VT_REAL, SET_INITIAL, offsetof(VanDerPol, x1)},
    {4, "der(x1)", VT_REAL, SET_NEVER, offsetof(VanDerPol, der_x1)},
    {5, "mu", VT_REAL, SET_INITIAL, offsetof(VanDerPol, mu)},
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    VanDerPol *m = data;
    m->x0 = 2.0;
    m->x1 = 0.0;
    m->mu = 1.0;
}

static void rhs(double mu, double x0, double x1, double *d0, double *d1) {
    *d0 = x1;
    *d1 = mu * ((1.0 - x0 * x0) * x1) - x0;
}

void model_calculate(void *data) {
    VanDerPol *m = data;
    rhs(m->mu, m->x0, m->x1, &m->der_x0, &m->der_x1);
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    (void)s;
    (void)start_time;
    model_calculate(data);
    return fmi2OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)s;
    (void)t;
    (void)t_next;
    (void)t_end;
    VanDerPol *m = data;
    /* The grid's step itself, not t_next - t, whose rounding varies along the grid. */
    const double h = MODEL_FIXED_STEP;
    double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
    rhs(m->mu, m->x0, m->x1, &k1a, &k1b);
    rhs(m->mu, m->x0 + 0.5 * h * k1a, m->x1 + 0.5 * h * k1b, &k2a, &k2b);
    rhs(m->mu, m->x0 + 0.5 * h * k2a, m->x1 + 0.5 * h * k2b, &k3a, &k3b);
    rhs(m->mu, m->x0 + h * k3a, m->x1 + h * k3b, &k4a, &k4b);
    m->x0 += h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
    m->x1 += h / 6.0 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b);
    return STEP_CONTINUE;
}
