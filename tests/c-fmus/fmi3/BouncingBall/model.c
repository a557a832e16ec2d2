/* A bouncing ball with state events, the FMI 3.0 event test FMU.
 *
 * The flight is exact (h += v·τ − g·τ²/2, v −= g·τ) on the layer's 1 ms grid, the impact
 * time solved in closed form inside a grid step (after an event the rest of that grid
 * step is flown from the event time). An impact is a state event: with event mode used and early
 * return allowed the layer returns early at the impact (eventHandlingNeeded, earlyReturn,
 * lastSuccessfulTime = the impact time, h = 0) and the bounce, v = −e·v, is the
 * discrete-state update of the master's event mode (fmi3UpdateDiscreteStates); otherwise
 * the ball bounces inside fmi3DoStep. The impact that would be the `max_bounces`-th
 * catches the ball (h = v = 0) and ends the simulation: fmi3DoStep answers
 * terminateSimulation with lastSuccessfulTime = that impact time. */
#include <math.h>
#include <stddef.h>

#include "../slave3.h"

typedef struct {
    fmi3Float64 time;
    fmi3Float64 h, der_h, v, der_v, g, e;
    fmi3Int32 max_bounces, bounces;
    fmi3Float64 impact_speed;
    fmi3Boolean falling;
} Ball;

const char MODEL_TOKEN[] = "{3d9b7e20-41c6-4f8a-a5d3-6b2e9c0f4a17}";
const double MODEL_FIXED_STEP = 1e-3;
const size_t MODEL_DATA_SIZE = sizeof(Ball);

const VarInfo MODEL_VARIABLES[] = {
    {0, "time", VT_FLOAT64, SET_NEVER, offsetof(Ball, time)},
    {1, "h", VT_FLOAT64, SET_INITIAL, offsetof(Ball, h)},
    {2, "der(h)", VT_FLOAT64, SET_NEVER, offsetof(Ball, der_h)},
    {3, "v", VT_FLOAT64, SET_INITIAL, offsetof(Ball, v)},
    {4, "der(v)", VT_FLOAT64, SET_NEVER, offsetof(Ball, der_v)},
    {5, "g", VT_FLOAT64, SET_INITIAL, offsetof(Ball, g)},
    {6, "e", VT_FLOAT64, SET_INITIAL, offsetof(Ball, e)},
    {7, "max_bounces", VT_INT32, SET_INITIAL, offsetof(Ball, max_bounces)},
    {8, "bounces", VT_INT32, SET_NEVER, offsetof(Ball, bounces)},
    {9, "impact_speed", VT_FLOAT64, SET_NEVER, offsetof(Ball, impact_speed)},
    {10, "falling", VT_BOOLEAN, SET_NEVER, offsetof(Ball, falling)},
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Ball *b = data;
    b->h = 1.0;
    b->v = 0.0;
    b->g = 9.81;
    b->e = 0.7;
    b->max_bounces = 3;
}

void model_calculate(void *data) {
    Ball *b = data;
    b->der_h = b->v;
    b->der_v = -b->g;
    b->falling = b->v < 0.0;
}

fmi3Status model_initialize(Slave *s, void *data, double start_time) {
    Ball *b = data;
    b->time = start_time;
    if (!(b->g > 0.0) || !(b->e >= 0.0 && b->e < 1.0) || !(b->h >= 0.0) || b->max_bounces < 1) {
        slave_log(s, fmi3Error, "logStatusError",
                  "need g > 0, 0 <= e < 1, h >= 0, max_bounces >= 1 (g = %g, e = %g, h = %g, max_bounces = %d)",
                  b->g, b->e, b->h, (int)b->max_bounces);
        return fmi3Error;
    }
    model_calculate(data);
    return fmi3OK;
}

/* Time from (h, v) to the next impact: the positive root of h + v·τ − g·τ²/2 = 0; an
 * infinite time for a ball at rest on the floor. */
static double time_to_impact(const Ball *b) {
    if (b->h <= 0.0 && b->v <= 0.0) return b->v < 0.0 ? 0.0 : INFINITY;
    return (b->v + sqrt(b->v * b->v + 2.0 * b->g * b->h)) / b->g;
}

static void fly(Ball *b, double tau) {
    b->h += b->v * tau - 0.5 * b->g * tau * tau;
    b->v -= b->g * tau;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_stop) {
    Ball *b = data;
    double tau = time_to_impact(b);
    if (t + tau > t_next) {
        fly(b, t_next - t);
        b->time = t_next;
        return STEP_CONTINUE;
    }
    fly(b, tau);
    b->h = 0.0;
    b->impact_speed = fabs(b->v);
    *t_stop = t + tau;
    b->time = *t_stop;
    if (b->bounces + 1 >= b->max_bounces) {
        b->bounces += 1;
        b->v = 0.0;
        slave_log(s, fmi3OK, "logEvents", "caught at impact %d, t = %.17g", (int)b->bounces, *t_stop);
        return STEP_TERMINATE;
    }
    return STEP_EVENT;
}

void model_event(Slave *s, void *data, double t) {
    Ball *b = data;
    b->v = -b->e * b->v;
    b->bounces += 1;
    slave_log(s, fmi3OK, "logEvents", "bounce %d at t = %.17g", (int)b->bounces, t);
}
