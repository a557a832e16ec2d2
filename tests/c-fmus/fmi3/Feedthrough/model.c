/* Feedthrough of every FMI 3.0 scalar type, the FMI 3.0 type test FMU: each input u_<t>
 * is copied to its output y_<t> (direct feedthrough, declared in ModelStructure) for
 * Float32, Float64, Int8 ... UInt64, Boolean and an Enumeration (fmi3Int64), bit for bit.
 * The String and Binary inputs have outputs of their own type and, so that masters
 * which record neither can see them, Int32/UInt32 outputs: the String's length in
 * bytes, the Binary's size and the sum of its bytes. */
#include <stddef.h>
#include <string.h>

#include "../slave3.h"

typedef struct {
    fmi3Float64 time;
    fmi3Float32 u_f32, y_f32;
    fmi3Float64 u_f64, y_f64;
    fmi3Int8 u_i8, y_i8;
    fmi3UInt8 u_u8, y_u8;
    fmi3Int16 u_i16, y_i16;
    fmi3UInt16 u_u16, y_u16;
    fmi3Int32 u_i32, y_i32;
    fmi3UInt32 u_u32, y_u32;
    fmi3Int64 u_i64, y_i64;
    fmi3UInt64 u_u64, y_u64;
    fmi3Boolean u_bool, y_bool;
    fmi3Int64 u_enum, y_enum;
    ModelString u_string, y_string;
    fmi3Int32 string_length;
    ModelBinary u_binary, y_binary;
    fmi3Int32 binary_size;
    fmi3UInt32 binary_sum;
} Feedthrough;

const char MODEL_TOKEN[] = "{8f41d2c7-0b95-4e3a-b6d8-1c7a9e5f2b63}";
const double MODEL_FIXED_STEP = 0.0;
const size_t MODEL_DATA_SIZE = sizeof(Feedthrough);

const VarInfo MODEL_VARIABLES[] = {
    {0, "time", VT_FLOAT64, SET_NEVER, offsetof(Feedthrough, time)},
    {1, "u_f32", VT_FLOAT32, SET_INPUT, offsetof(Feedthrough, u_f32)},
    {2, "y_f32", VT_FLOAT32, SET_NEVER, offsetof(Feedthrough, y_f32)},
    {3, "u_f64", VT_FLOAT64, SET_INPUT, offsetof(Feedthrough, u_f64)},
    {4, "y_f64", VT_FLOAT64, SET_NEVER, offsetof(Feedthrough, y_f64)},
    {5, "u_i8", VT_INT8, SET_INPUT, offsetof(Feedthrough, u_i8)},
    {6, "y_i8", VT_INT8, SET_NEVER, offsetof(Feedthrough, y_i8)},
    {7, "u_u8", VT_UINT8, SET_INPUT, offsetof(Feedthrough, u_u8)},
    {8, "y_u8", VT_UINT8, SET_NEVER, offsetof(Feedthrough, y_u8)},
    {9, "u_i16", VT_INT16, SET_INPUT, offsetof(Feedthrough, u_i16)},
    {10, "y_i16", VT_INT16, SET_NEVER, offsetof(Feedthrough, y_i16)},
    {11, "u_u16", VT_UINT16, SET_INPUT, offsetof(Feedthrough, u_u16)},
    {12, "y_u16", VT_UINT16, SET_NEVER, offsetof(Feedthrough, y_u16)},
    {13, "u_i32", VT_INT32, SET_INPUT, offsetof(Feedthrough, u_i32)},
    {14, "y_i32", VT_INT32, SET_NEVER, offsetof(Feedthrough, y_i32)},
    {15, "u_u32", VT_UINT32, SET_INPUT, offsetof(Feedthrough, u_u32)},
    {16, "y_u32", VT_UINT32, SET_NEVER, offsetof(Feedthrough, y_u32)},
    {17, "u_i64", VT_INT64, SET_INPUT, offsetof(Feedthrough, u_i64)},
    {18, "y_i64", VT_INT64, SET_NEVER, offsetof(Feedthrough, y_i64)},
    {19, "u_u64", VT_UINT64, SET_INPUT, offsetof(Feedthrough, u_u64)},
    {20, "y_u64", VT_UINT64, SET_NEVER, offsetof(Feedthrough, y_u64)},
    {21, "u_bool", VT_BOOLEAN, SET_INPUT, offsetof(Feedthrough, u_bool)},
    {22, "y_bool", VT_BOOLEAN, SET_NEVER, offsetof(Feedthrough, y_bool)},
    {23, "u_enum", VT_INT64, SET_INPUT, offsetof(Feedthrough, u_enum)},
    {24, "y_enum", VT_INT64, SET_NEVER, offsetof(Feedthrough, y_enum)},
    {25, "u_string", VT_STRING, SET_INPUT, offsetof(Feedthrough, u_string)},
    {26, "y_string", VT_STRING, SET_NEVER, offsetof(Feedthrough, y_string)},
    {27, "string_length", VT_INT32, SET_NEVER, offsetof(Feedthrough, string_length)},
    {28, "u_binary", VT_BINARY, SET_INPUT, offsetof(Feedthrough, u_binary)},
    {29, "y_binary", VT_BINARY, SET_NEVER, offsetof(Feedthrough, y_binary)},
    {30, "binary_size", VT_INT32, SET_NEVER, offsetof(Feedthrough, binary_size)},
    {31, "binary_sum", VT_UINT32, SET_NEVER, offsetof(Feedthrough, binary_sum)},
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_start_values(void *data) {
    Feedthrough *f = data;
    f->u_f32 = 0.5f;
    f->u_f64 = 0.25;
    f->u_i8 = -8;
    f->u_u8 = 200;
    f->u_i16 = -16000;
    f->u_u16 = 60000;
    f->u_i32 = -2000000000;
    f->u_u32 = 4000000u;
    f->u_i64 = -5000000000LL;
    f->u_u64 = 7u;
    f->u_bool = true;
    f->u_enum = 2;
    strcpy(f->u_string, "hello");
    f->u_binary.size = 3;
    memcpy(f->u_binary.bytes, "\x01\x02\xff", 3);
}

void model_calculate(void *data) {
    Feedthrough *f = data;
    f->y_f32 = f->u_f32;
    f->y_f64 = f->u_f64;
    f->y_i8 = f->u_i8;
    f->y_u8 = f->u_u8;
    f->y_i16 = f->u_i16;
    f->y_u16 = f->u_u16;
    f->y_i32 = f->u_i32;
    f->y_u32 = f->u_u32;
    f->y_i64 = f->u_i64;
    f->y_u64 = f->u_u64;
    f->y_bool = f->u_bool;
    f->y_enum = f->u_enum;
    memcpy(f->y_string, f->u_string, sizeof f->y_string);
    f->string_length = (fmi3Int32)strlen(f->u_string);
    f->y_binary = f->u_binary;
    f->binary_size = (fmi3Int32)f->u_binary.size;
    f->binary_sum = 0;
    for (size_t i = 0; i < f->u_binary.size; i++) f->binary_sum += f->u_binary.bytes[i];
}

fmi3Status model_initialize(Slave *s, void *data, double start_time) {
    (void)s;
    ((Feedthrough *)data)->time = start_time;
    model_calculate(data);
    return fmi3OK;
}

StepOutcome model_step(Slave *s, void *data, double t, double t_next, double *t_stop) {
    (void)s, (void)t, (void)t_stop;
    ((Feedthrough *)data)->time = t_next;
    return STEP_CONTINUE;
}

void model_event(Slave *s, void *data, double t) { (void)s, (void)data, (void)t; }
