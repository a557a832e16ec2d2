/* A minimal FMI 3.0 co-simulation host, the FMI 3.0 counterpart of fmu_run.c, one source
 * for Linux (dlopen; built with gcc for x86_64 and with aarch64-linux-gnu-gcc, run under
 * qemu-user) and Windows (LoadLibrary, run under wine): the platform tests run one FMU's
 * binaries through it and compare the printed outputs bit for bit.
 *
 *   fmu_run3 LIBRARY TOKEN RESOURCE_PATH STEPS STEP_SIZE OUTPUT_VRS [r<vr>=<float64>|i<vr>=<int32>|s<vr>=<text>]...
 *
 * Value references are FMI 3.0 ones. After each fmi3DoStep it prints the step number and
 * every Float64 output's IEEE-754 bits in hex; "done" after fmi3FreeInstance. Any status
 * worse than fmi3Warning, or a step that asks for events, termination or returns early,
 * ends it with exit code 1. */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#endif

typedef void *Instance;
typedef int Status;
typedef void (*LogMessage)(void *, Status, const char *, const char *);

static void log_message(void *env, Status status, const char *category, const char *message) {
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", status, category ? category : "", message ? message : "");
}

static void *lib;

static void *function(const char *name) {
    void *f = SYMBOL(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_run3: %s not exported\n", name);
        exit(1);
    }
    return f;
}

static void check(const char *call, Status s) {
    if (s > 1) {
        fprintf(stderr, "fmu_run3: %s returned %d\n", call, s);
        exit(1);
    }
}

int main(int argc, char **argv) {
    if (argc < 7) {
        fprintf(stderr, "usage: fmu_run3 LIBRARY TOKEN RESOURCE_PATH STEPS STEP_SIZE OUTPUT_VRS [r<vr>=<float64>|i<vr>=<int32>|s<vr>=<text>]...\n");
        return 2;
    }
    lib = LOAD(argv[1]);
    if (!lib) {
        fprintf(stderr, "fmu_run3: cannot load %s\n", argv[1]);
        return 1;
    }
    Instance (*instantiate)(const char *, const char *, const char *, bool, bool, bool, bool, const uint32_t *, size_t, void *, LogMessage, void *) =
        function("fmi3InstantiateCoSimulation");
    Status (*enter)(Instance, bool, double, double, bool, double) = function("fmi3EnterInitializationMode");
    Status (*exit_init)(Instance) = function("fmi3ExitInitializationMode");
    Status (*set_float64)(Instance, const uint32_t *, size_t, const double *, size_t) = function("fmi3SetFloat64");
    Status (*set_int32)(Instance, const uint32_t *, size_t, const int32_t *, size_t) = function("fmi3SetInt32");
    Status (*set_string)(Instance, const uint32_t *, size_t, const char *const *, size_t) = function("fmi3SetString");
    Status (*get_float64)(Instance, const uint32_t *, size_t, double *, size_t) = function("fmi3GetFloat64");
    Status (*do_step)(Instance, double, double, bool, bool *, bool *, bool *, double *) = function("fmi3DoStep");
    Status (*terminate)(Instance) = function("fmi3Terminate");
    void (*free_instance)(Instance) = function("fmi3FreeInstance");

    int steps = atoi(argv[4]);
    double h = strtod(argv[5], NULL);
    uint32_t outputs[256];
    size_t n = 0;
    for (char *p = strtok(argv[6], ","); p && n < 256; p = strtok(NULL, ",")) outputs[n++] = (uint32_t)strtoul(p, NULL, 10);

    Instance c = instantiate("run", argv[2], argv[3], false, false, false, false, NULL, 0, NULL, log_message, NULL);
    if (!c) {
        fprintf(stderr, "fmu_run3: fmi3InstantiateCoSimulation returned NULL\n");
        return 1;
    }
    /* Parameters and start values before initialization, as the master sets them. */
    for (int i = 7; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq || !strchr("ris", argv[i][0])) {
            fprintf(stderr, "fmu_run3: bad setting %s\n", argv[i]);
            return 2;
        }
        uint32_t vr = (uint32_t)strtoul(argv[i] + 1, NULL, 10);
        if (argv[i][0] == 'r') {
            double v = strtod(eq + 1, NULL);
            check("fmi3SetFloat64", set_float64(c, &vr, 1, &v, 1));
        } else if (argv[i][0] == 'i') {
            int32_t v = (int32_t)atoi(eq + 1);
            check("fmi3SetInt32", set_int32(c, &vr, 1, &v, 1));
        } else {
            const char *v = eq + 1;
            check("fmi3SetString", set_string(c, &vr, 1, &v, 1));
        }
    }
    check("fmi3EnterInitializationMode", enter(c, false, 0.0, 0.0, false, 0.0));
    check("fmi3ExitInitializationMode", exit_init(c));
    double values[256];
    for (int k = 0; k < steps; k++) {
        bool event = true, stop = true, early = true;
        double last = -1.0;
        check("fmi3DoStep", do_step(c, k * h, h, true, &event, &stop, &early, &last));
        double expected = (k + 1) * h;
        if (event || stop || early || !(last > expected - 1e-9 && last < expected + 1e-9)) {
            fprintf(stderr, "fmu_run3: step %d: event %d terminate %d early %d last %.17g\n", k + 1, event, stop, early, last);
            return 1;
        }
        check("fmi3GetFloat64", get_float64(c, outputs, n, values, n));
        printf("%d", k + 1);
        for (size_t i = 0; i < n; i++) {
            uint64_t bits;
            memcpy(&bits, &values[i], sizeof bits);
            printf(" %016llx", (unsigned long long)bits);
        }
        printf("\n");
    }
    check("fmi3Terminate", terminate(c));
    free_instance(c);
    printf("done\n");
    return 0;
}
