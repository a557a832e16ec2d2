/* The FMI 2.0 binary interface as far as these test FMUs need it: the platform types,
 * the status and kind enumerations and the callback struct, written from the FMI 2.0
 * specification (§2.1.2-§2.1.5, §4.2.3) rather than copied from the standard headers, so
 * that the test FMUs are a second, independent reading of the ABI our master binds in
 * crates/master/src/fmi2/binding.rs. The layout (int Booleans, unsigned int value references, the
 * order of the enumerators and of the callback fields) is what the standard fixes. */
#ifndef TEST_FMU_FMI2_ABI_H
#define TEST_FMU_FMI2_ABI_H

#include <stddef.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;

#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status,
                                   fmi2String category, fmi2String message, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t nobj, size_t size);
typedef void (*fmi2CallbackFreeMemory)(void *obj);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment env, fmi2Status status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* Every exported function carries this; the library is built with -fvisibility=hidden so
 * that only the FMI 2.0 API is visible, as `tunnel-cosim validate` and fmpy expect. */
#define FMI2_EXPORT __attribute__((visibility("default")))

#endif
