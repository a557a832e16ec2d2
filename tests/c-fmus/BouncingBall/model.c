/* A bouncing ball that ends the simulation itself, the event test FMU.
 *
 * Between impacts the flight is integrated exactly (h += v·τ − g·τ²/2, v −= g·τ) on the
 * layer's 1 ms grid; inside a grid step the impact time is solved in closed form, the
 * ball bounces with v = e·|v_impact| and flies on for the rest of the step. The impact
 * that makes `bounces` reach `max_bounces` ends the model: the ball is caught (h = 0,
 * v = 0) at the impact time, which lies on neither the master's nor the solver's grid,
 * and the layer answers that fmi2DoStep with fmi2Discard, fmi2Terminated = true and
 * fmi2LastSuccessfulTime = the impact time. A master must record that last state at
 * that time (FMI 2.0 §4.2.3); with the default parameters it is t ≈ 1.526 s. */
#include <math.h>
#include <stddef.h>

#include "../slave.h"

typedef struct {
    fmi2Real h, der_h, v, der_v, g, e;
    fmi2Integer max_bounces, bounces;
    fmi2Real impact_speed;
    fmi2Boolean falling;
} Ball;

const char MODEL_GUID[] = "{5e0b8c41-2f7a-4d93-b6c5-8a1d3e9f7b02}";
const double MODEL_FIXED_STEP = 1e-3;
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 0;
const size_t MODEL_DATA_SIZE = sizeof(Ball);

const VarInfo MODEL_VARIABLES[] = {
    {1, "h", VT_REAL, SET_INITIAL, offsetof(Ball, h)},
    {2, "der(h)", VT_REAL, SET_NEVER, offsetof(Ball, der_h)},
    {3, "v", VT_REAL, SET_INITIAL, offsetof(Ball, v)},
    {4, "der(v)", VT_REAL, SET_NEVER, offsetof(Ball, der_v)},
    {5, "g", VT_REAL, SET_INITIAL, offsetof(Ball, g)},
    {6, "e", VT_REAL, SET_INITIAL, offsetof(Ball, e)},
    {7, "max_bounces", VT_INTEGER, SET_INITIAL, offsetof(Ball, max_bounces)},
    {8, "bounces", VT_INTEGER, SET_NEVER, offsetof(Ball, bounces)},
    {9, "impact_speed", VT_REAL, SET_NEVER, offsetof(Ball, impact_speed)},
    {10, "falling", VT_BOOLEAN, SET_NEVER, offsetof(Ball, falling)},
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Ball *m = data;
    m->h = 1.0;
    m->v = 0.0;
    m->g = 9.81;
    m->e = 0.7;
    m->max_bounces = 3;
}

void model_calculate(void *data) {
    Ball *m = data;
    m->der_h = m->v;
    m->der_v = -m->g;
    m->falling = m->v < 0.0;
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    (void)start_time;
    Ball *m = data;
    if (!(m->g > 0.0) || !(m->e >= 0.0 && m->e < 1.0) || !(m->h >= 0.0) || m->max_bounces < 1) {
        slave_log(s, fmi2Error, "logStatusError",
                  "need g > 0, 0 <= e < 1, h >= 0 and max_bounces >= 1; got g = %g, e = %g, h = %g, max_bounces = %d", m->g,
                  m->e, m->h, m->max_bounces);
        return fmi2Error;
    }
    m->bounces = 0;
    m->impact_speed = 0.0;
    model_calculate(m);
    return fmi2OK;
}

static void fly(Ball *m, double tau) {
    m->h += m->v * tau - 0.5 * m->g * tau * tau;
    m->v -= m->g * tau;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)t_next;
    Ball *m = data;
    double elapsed = 0.0;
    for (;;) {
        const double left = MODEL_FIXED_STEP - elapsed;
        /* The positive root of h + v·τ − g·τ²/2 = 0: when the ball next touches the ground. */
        const double tau = (m->v + sqrt(m->v * m->v + 2.0 * m->g * m->h)) / m->g;
        if (tau > left) {
            fly(m, left);
            return STEP_CONTINUE;
        }
        const double impact = m->g * tau - m->v; /* |v| at the ground */
        elapsed += tau;
        m->h = 0.0;
        m->bounces += 1;
        m->impact_speed = impact;
        if (m->bounces >= m->max_bounces) {
            m->v = 0.0;
            *t_end = t + elapsed;
            slave_log(s, fmi2OK, "logEvents", "impact %d at t = %.17g: caught", m->bounces, *t_end);
            return STEP_TERMINATE;
        }
        m->v = m->e * impact;
        slave_log(s, fmi2OK, "logEvents", "impact %d at t = %.17g, %.17g m/s", m->bounces, t + elapsed, impact);
    }
}
