/* The bare C loop of the master-overhead bench (issue 15): VanDerPol's x0, x1 feed the
 * Feedthrough's two Real inputs, both stepped Jacobi-style at a fixed step, with the
 * fewest FMI calls that coupling needs per step (get, set, two doSteps, one get of the
 * Feedthrough's Real outputs). No error handling beyond status checks: it runs our own
 * test FMUs, and a failed call ends it with exit 1.
 *
 *   c_loop VanDerPol.so Feedthrough.so STEPS STEP REPETITIONS
 * prints one line: the wall seconds of each repetition (setup excluded). */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "../../tests/c-fmus/fmi2_abi.h"

typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*Setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*Mode)(fmi2Component);
typedef fmi2Status (*Reals)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetReals)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*Step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*Free)(fmi2Component);

typedef struct {
    Instantiate instantiate;
    Setup setup;
    Mode enter, exit, terminate;
    Reals get;
    SetReals set;
    Step step;
    Free free;
} Api;

static void *symbol(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        exit(1);
    }
    return p;
}

static Api load(const char *path) {
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        exit(1);
    }
    Api a = {(Instantiate)symbol(lib, "fmi2Instantiate"), (Setup)symbol(lib, "fmi2SetupExperiment"),
             (Mode)symbol(lib, "fmi2EnterInitializationMode"), (Mode)symbol(lib, "fmi2ExitInitializationMode"),
             (Mode)symbol(lib, "fmi2Terminate"), (Reals)symbol(lib, "fmi2GetReal"), (SetReals)symbol(lib, "fmi2SetReal"),
             (Step)symbol(lib, "fmi2DoStep"), (Free)symbol(lib, "fmi2FreeInstance")};
    return a;
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category, fmi2String message, ...) {
    (void)env;
    if (status > fmi2Warning) fprintf(stderr, "[%s] %d %s: %s\n", name, status, category, message);
}

#define CHECK(call) do { if ((call) > fmi2Warning) { fprintf(stderr, "%s failed\n", #call); exit(1); } } while (0)

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: c_loop VanDerPol.so Feedthrough.so STEPS STEP REPETITIONS\n");
        return 2;
    }
    Api vdp = load(argv[1]), ft = load(argv[2]);
    long steps = atol(argv[3]);
    double h = atof(argv[4]);
    int repetitions = atoi(argv[5]);
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    const fmi2ValueReference states[2] = {1, 3}, inputs[2] = {1, 2}, outputs[2] = {6, 7};
    double x[2], y[2], sink = 0.0;
    for (int r = 0; r < repetitions; r++) {
        fmi2Component a = vdp.instantiate("vdp", fmi2CoSimulation, "{c7f3a1d2-5b4e-4f60-9a8b-7d2e1c0f3a01}", "", &callbacks, 0, 0);
        fmi2Component b = ft.instantiate("ft", fmi2CoSimulation, "{a92d4f17-63c8-4e05-8f1b-2c7e6d5a9b03}", "", &callbacks, 0, 0);
        if (!a || !b) return 1;
        CHECK(vdp.setup(a, 0, 0.0, 0.0, 0, 0.0));
        CHECK(ft.setup(b, 0, 0.0, 0.0, 0, 0.0));
        CHECK(vdp.enter(a));
        CHECK(ft.enter(b));
        CHECK(vdp.exit(a));
        CHECK(ft.exit(b));
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (long k = 0; k < steps; k++) {
            const double t = k * h;
            CHECK(vdp.get(a, states, 2, x));
            CHECK(ft.set(b, inputs, 2, x));
            CHECK(vdp.step(a, t, h, fmi2True));
            CHECK(ft.step(b, t, h, fmi2True));
            CHECK(ft.get(b, outputs, 2, y));
            sink += y[0] + y[1];
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        printf("%s%.9f", r ? " " : "", (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec));
        CHECK(vdp.terminate(a));
        CHECK(ft.terminate(b));
        vdp.free(a);
        ft.free(b);
    }
    printf("\n");
    return sink == 12345.678; /* keeps the loop's results alive */
}
