/* The FMI 2.0 logger is a C variadic function, which stable Rust cannot define. This
 * shim formats the message with vsnprintf and hands the finished text to Rust. The
 * componentEnvironment we pass to fmi2Instantiate points to a struct whose first field
 * is the Rust sink. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*tunnel_cosim_sink)(void *env, const char *instance, int status,
                                  const char *category, const char *message);

typedef struct {
    tunnel_cosim_sink sink;
} tunnel_cosim_log_env;

void tunnel_cosim_fmi2_logger(void *env, const char *instance, int status,
                              const char *category, const char *format, ...) {
    tunnel_cosim_log_env *e = (tunnel_cosim_log_env *)env;
    if (!e || !e->sink) return;
    char small[1024];
    va_list ap;
    va_start(ap, format);
    int n = vsnprintf(small, sizeof small, format ? format : "", ap);
    va_end(ap);
    if (n < 0) {
        e->sink(env, instance, status, category, "(unformattable message)");
        return;
    }
    if ((size_t)n < sizeof small) {
        e->sink(env, instance, status, category, small);
        return;
    }
    char *big = (char *)malloc((size_t)n + 1);
    if (!big) {
        e->sink(env, instance, status, category, small);
        return;
    }
    va_start(ap, format);
    vsnprintf(big, (size_t)n + 1, format ? format : "", ap);
    va_end(ap);
    e->sink(env, instance, status, category, big);
    free(big);
}
