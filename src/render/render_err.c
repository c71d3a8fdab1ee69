/* render_err.c: the caller-buffer error message helper. */
#include <stdio.h>
#include "render_internal.h"

int dr_err_set(char *err, size_t errlen, const char *fmt, ...) {
  if (err && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return 1;
}
