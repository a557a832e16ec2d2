/* Every FMI 2.0 type through one FMU, the feedthrough test FMU: each output is its input
 * (Real continuous and discrete, Integer, Boolean, String), declared as direct
 * feedthrough in ModelStructure, so a master must hand the output on in the same
 * communication step (Gauss-Seidel) and must see a loop through it. Two Integer outputs
 * make the String values observable to a master that records only numbers: the length
 * of `string_in` and of the String parameter. A parameter of each type shows that the
 * setters reach the model before initialization. No dynamics: MODEL_FIXED_STEP = 0. */
#include <stddef.h>
#include <string.h>

#include "../slave.h"

typedef struct {
    fmi2Real real_continuous_in, real_discrete_in;
    fmi2Integer integer_in;
    fmi2Boolean boolean_in;
    ModelString string_in;
    fmi2Real real_continuous_out, real_discrete_out;
    fmi2Integer integer_out;
    fmi2Boolean boolean_out;
    ModelString string_out;
    fmi2Integer string_in_length, string_parameter_length;
    fmi2Real real_parameter;
    fmi2Integer integer_parameter;
    fmi2Boolean boolean_parameter;
    ModelString string_parameter;
} Feedthrough;

const char MODEL_GUID[] = "{a92d4f17-63c8-4e05-8f1b-2c7e6d5a9b03}";
const double MODEL_FIXED_STEP = 0.0;
const int MODEL_CAN_GET_AND_SET_FMU_STATE = 0;
const size_t MODEL_DATA_SIZE = sizeof(Feedthrough);

#define VAR(vr, name, type, settable) {vr, #name, type, settable, offsetof(Feedthrough, name)}
const VarInfo MODEL_VARIABLES[] = {
    VAR(1, real_continuous_in, VT_REAL, SET_INPUT),
    VAR(2, real_discrete_in, VT_REAL, SET_INPUT),
    VAR(3, integer_in, VT_INTEGER, SET_INPUT),
    VAR(4, boolean_in, VT_BOOLEAN, SET_INPUT),
    VAR(5, string_in, VT_STRING, SET_INPUT),
    VAR(6, real_continuous_out, VT_REAL, SET_NEVER),
    VAR(7, real_discrete_out, VT_REAL, SET_NEVER),
    VAR(8, integer_out, VT_INTEGER, SET_NEVER),
    VAR(9, boolean_out, VT_BOOLEAN, SET_NEVER),
    VAR(10, string_out, VT_STRING, SET_NEVER),
    VAR(11, string_in_length, VT_INTEGER, SET_NEVER),
    VAR(12, string_parameter_length, VT_INTEGER, SET_NEVER),
    VAR(13, real_parameter, VT_REAL, SET_INITIAL),
    VAR(14, integer_parameter, VT_INTEGER, SET_INITIAL),
    VAR(15, boolean_parameter, VT_BOOLEAN, SET_INITIAL),
    VAR(16, string_parameter, VT_STRING, SET_INITIAL),
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Feedthrough *m = data;
    /* Inputs start at 0 / false / "" (memory is zeroed); the parameters: */
    m->real_parameter = 0.5;
    m->integer_parameter = 7;
    m->boolean_parameter = fmi2True;
    strcpy(m->string_parameter, "parameter");
}

void model_calculate(void *data) {
    Feedthrough *m = data;
    m->real_continuous_out = m->real_continuous_in;
    m->real_discrete_out = m->real_discrete_in;
    m->integer_out = m->integer_in;
    m->boolean_out = m->boolean_in;
    strcpy(m->string_out, m->string_in);
    m->string_in_length = (fmi2Integer)strlen(m->string_in);
    m->string_parameter_length = (fmi2Integer)strlen(m->string_parameter);
}

fmi2Status model_initialize(Slave *s, void *data, double start_time) {
    (void)s;
    (void)start_time;
    model_calculate(data);
    return fmi2OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_end) {
    (void)s, (void)data, (void)t, (void)t_next, (void)t_end;
    return STEP_CONTINUE; /* the outputs follow the inputs whenever they are read */
}
