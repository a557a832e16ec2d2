/* A minimal FMI 2.0 co-simulation host, the same source for Linux (dlopen) and Windows
 * (LoadLibrary, run under wine): the platform tests run one FMU binary through it on
 * both and compare the printed outputs bit for bit.
 *
 *   fmu_run LIBRARY GUID RESOURCE_URI STEPS STEP_SIZE OUTPUT_VRS [r<vr>=<real>|i<vr>=<int>|s<vr>=<text>]...
 *
 * OUTPUT_VRS is a comma-separated list. After each fmi2DoStep it prints the step number
 * and every output's IEEE-754 bits in hex; "done" after fmi2FreeInstance. Any status worse
 * than fmi2Warning ends it with exit code 1. */
#include <stdarg.h>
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

typedef void *Component;
typedef int Status;
typedef void (*Logger)(void *, const char *, Status, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, Status);
    void *environment;
} Callbacks;

static void logger(void *env, const char *instance, Status status, const char *category, const char *format, ...) {
    (void)env;
    va_list ap;
    va_start(ap, format);
    fprintf(stderr, "[%s %d %s] ", instance ? instance : "?", status, category ? category : "");
    vfprintf(stderr, format, ap);
    fputc('\n', stderr);
    va_end(ap);
}

static void *lib;

static void *function(const char *name) {
    void *f = SYMBOL(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_run: %s not exported\n", name);
        exit(1);
    }
    return f;
}

static void check(const char *call, Status s) {
    if (s > 1) {
        fprintf(stderr, "fmu_run: %s returned %d\n", call, s);
        exit(1);
    }
}

int main(int argc, char **argv) {
    if (argc < 7) {
        fprintf(stderr, "usage: fmu_run LIBRARY GUID RESOURCE_URI STEPS STEP_SIZE OUTPUT_VRS [r<vr>=<real>|i<vr>=<int>|s<vr>=<text>]...\n");
        return 2;
    }
    lib = LOAD(argv[1]);
    if (!lib) {
        fprintf(stderr, "fmu_run: cannot load %s\n", argv[1]);
        return 1;
    }
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int) = function("fmi2Instantiate");
    Status (*setup)(Component, int, double, double, int, double) = function("fmi2SetupExperiment");
    Status (*enter)(Component) = function("fmi2EnterInitializationMode");
    Status (*exit_init)(Component) = function("fmi2ExitInitializationMode");
    Status (*set_real)(Component, const unsigned *, size_t, const double *) = function("fmi2SetReal");
    Status (*set_integer)(Component, const unsigned *, size_t, const int *) = function("fmi2SetInteger");
    Status (*set_string)(Component, const unsigned *, size_t, const char *const *) = function("fmi2SetString");
    Status (*get_real)(Component, const unsigned *, size_t, double *) = function("fmi2GetReal");
    Status (*do_step)(Component, double, double, int) = function("fmi2DoStep");
    Status (*terminate)(Component) = function("fmi2Terminate");
    void (*free_instance)(Component) = function("fmi2FreeInstance");

    int steps = atoi(argv[4]);
    double h = strtod(argv[5], NULL);
    unsigned outputs[256];
    size_t n = 0;
    for (char *p = strtok(argv[6], ","); p && n < 256; p = strtok(NULL, ",")) outputs[n++] = (unsigned)strtoul(p, NULL, 10);

    Callbacks callbacks = {logger, calloc, free, NULL, NULL};
    Component c = instantiate("run", 1, argv[2], argv[3], &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "fmu_run: fmi2Instantiate returned NULL\n");
        return 1;
    }
    check("fmi2SetupExperiment", setup(c, 0, 0.0, 0.0, 0, 0.0));
    /* Parameters and start values before initialization, as the master sets them. */
    for (int i = 7; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq || !strchr("ris", argv[i][0])) {
            fprintf(stderr, "fmu_run: bad setting %s\n", argv[i]);
            return 2;
        }
        unsigned vr = (unsigned)strtoul(argv[i] + 1, NULL, 10);
        if (argv[i][0] == 'r') {
            double v = strtod(eq + 1, NULL);
            check("fmi2SetReal", set_real(c, &vr, 1, &v));
        } else if (argv[i][0] == 'i') {
            int v = atoi(eq + 1);
            check("fmi2SetInteger", set_integer(c, &vr, 1, &v));
        } else {
            const char *v = eq + 1;
            check("fmi2SetString", set_string(c, &vr, 1, &v));
        }
    }
    check("fmi2EnterInitializationMode", enter(c));
    check("fmi2ExitInitializationMode", exit_init(c));
    double values[256];
    for (int k = 0; k < steps; k++) {
        check("fmi2DoStep", do_step(c, k * h, h, 1));
        check("fmi2GetReal", get_real(c, outputs, n, values));
        printf("%d", k + 1);
        for (size_t i = 0; i < n; i++) {
            uint64_t bits;
            memcpy(&bits, &values[i], sizeof bits);
            printf(" %016llx", (unsigned long long)bits);
        }
        printf("\n");
    }
    check("fmi2Terminate", terminate(c));
    free_instance(c);
    printf("done\n");
    return 0;
}
