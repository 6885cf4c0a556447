/* FMI 2.0 logger callback of the coupler's importer.
 *
 * fmi2CallbackLogger is variadic (the message is a printf format, FMI 2.0
 * section 2.1.5); stable Rust can call but not define a variadic function,
 * so this trampoline formats the message with vsnprintf and hands the text
 * to the Rust sink. The component environment is the instance's LogSink,
 * whose first field (repr(C)) is the Rust function to call (it expands the
 * message's #<type><vr># variable references).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*hotpress_sink_fn)(void *sink, int status, const char *category, const char *message);

/* The head of the Rust LogSink (coupler/src/logger.rs). */
typedef struct {
    hotpress_sink_fn push;
} hotpress_sink_head;

void hotpress_coupler_fmi2_logger(void *env, const char *instance_name, int status,
                                  const char *category, const char *message, ...) {
    (void)instance_name; /* the sink knows its instance */
    if (env == NULL) return;
    hotpress_sink_fn push = ((const hotpress_sink_head *)env)->push;
    if (message == NULL) {
        push(env, status, category, "");
        return;
    }
    char small[1024];
    va_list ap;
    va_start(ap, message);
    int n = vsnprintf(small, sizeof small, message, ap);
    va_end(ap);
    if (n < 0) {
        /* an encoding error in the format: keep the format itself */
        push(env, status, category, message);
    } else if ((size_t)n < sizeof small) {
        push(env, status, category, small);
    } else {
        char *big = malloc((size_t)n + 1);
        if (big == NULL) {
            push(env, status, category, small); /* truncated, better than nothing */
            return;
        }
        va_start(ap, message);
        vsnprintf(big, (size_t)n + 1, message, ap);
        va_end(ap);
        push(env, status, category, big);
        free(big);
    }
}
