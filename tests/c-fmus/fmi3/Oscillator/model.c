/* A damped oscillator, the FMI 3.0 continuous-state test FMU: m·x'' + c·x' + k·x = F,
 * states x and v with declared derivatives, classic RK4 on the layer's fixed 1 ms grid
 * inside fmi3DoStep. F is an input (a force), so the oscillator can be driven from
 * another component in a system. */
#include <stddef.h>

#include "../slave3.h"

typedef struct {
    fmi3Float64 time;
    fmi3Float64 x, der_x, v, der_v, k, c, m, F;
    fmi3Float32 x_f32;
} Oscillator;

const char MODEL_TOKEN[] = "{0a3c1f52-7e64-4b18-9d2f-3c5e8a1b6d41}";
const double MODEL_FIXED_STEP = 1e-3;
const size_t MODEL_DATA_SIZE = sizeof(Oscillator);

const VarInfo MODEL_VARIABLES[] = {
    {0, "time", VT_FLOAT64, SET_NEVER, offsetof(Oscillator, time)},
    {1, "x", VT_FLOAT64, SET_INITIAL, offsetof(Oscillator, x)},
    {2, "der(x)", VT_FLOAT64, SET_NEVER, offsetof(Oscillator, der_x)},
    {3, "v", VT_FLOAT64, SET_INITIAL, offsetof(Oscillator, v)},
    {4, "der(v)", VT_FLOAT64, SET_NEVER, offsetof(Oscillator, der_v)},
    {5, "k", VT_FLOAT64, SET_INITIAL, offsetof(Oscillator, k)},
    {6, "c", VT_FLOAT64, SET_INITIAL, offsetof(Oscillator, c)},
    {7, "m", VT_FLOAT64, SET_INITIAL, offsetof(Oscillator, m)},
    {8, "F", VT_FLOAT64, SET_INPUT, offsetof(Oscillator, F)},
    {9, "x_f32", VT_FLOAT32, SET_NEVER, offsetof(Oscillator, x_f32)},
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Oscillator *o = data;
    o->x = 1.0;
    o->v = 0.0;
    o->k = 4.0;
    o->c = 0.3;
    o->m = 1.0;
    o->F = 0.0;
}

static void rhs(const Oscillator *o, double x, double v, double *dx, double *dv) {
    *dx = v;
    *dv = (o->F - o->c * v - o->k * x) / o->m;
}

void model_calculate(void *data) {
    Oscillator *o = data;
    rhs(o, o->x, o->v, &o->der_x, &o->der_v);
    o->x_f32 = (fmi3Float32)o->x;
}

fmi3Status model_initialize(Slave *s, void *data, double start_time) {
    Oscillator *o = data;
    o->time = start_time;
    if (!(o->m > 0.0) || !(o->k >= 0.0) || !(o->c >= 0.0)) {
        slave_log(s, fmi3Error, "logStatusError", "need m > 0, k >= 0, c >= 0 (m = %g, k = %g, c = %g)", o->m,
                  o->k, o->c);
        return fmi3Error;
    }
    model_calculate(data);
    return fmi3OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_stop) {
    (void)s, (void)t, (void)t_stop;
    Oscillator *o = data;
    const double h = MODEL_FIXED_STEP;
    double k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
    rhs(o, o->x, o->v, &k1x, &k1v);
    rhs(o, o->x + 0.5 * h * k1x, o->v + 0.5 * h * k1v, &k2x, &k2v);
    rhs(o, o->x + 0.5 * h * k2x, o->v + 0.5 * h * k2v, &k3x, &k3v);
    rhs(o, o->x + h * k3x, o->v + h * k3v, &k4x, &k4v);
    o->x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    o->v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    o->time = t_next;
    return STEP_CONTINUE;
}

void model_event(Slave *s, void *data, double t) { (void)s, (void)data, (void)t; }
