/* plot.c: defaults, the house palette and small helpers shared by the plot kinds. */
#include "plot.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include "plot_canvas.h"

dr_plot_def dr_default_plot_def(void) {
  dr_plot_def d = {0};
  d.width = 800;
  d.height = 500;
  d.xmin = d.xmax = d.ymin = d.ymax = NAN;
  return d;
}

uint32_t dr_palette_rgb(int index) {
  /* Okabe & Ito (2008); yellow and black last: weak on white / taken by the axes */
  static const uint32_t pal[DR_PALETTE_SIZE] = {0x0072B2, 0xE69F00, 0x009E73, 0xD55E00,
                                                0xCC79A7, 0x56B4E9, 0xF0E442, 0x000000};
  int i = index % DR_PALETTE_SIZE;
  return pal[i < 0 ? i + DR_PALETTE_SIZE : i];
}

int dr_color_resolve(int color, size_t k) {
  return color >= 0 ? color % DR_PALETTE_SIZE : (int)(k % DR_PALETTE_SIZE);
}

void dr_err(char *err, size_t errlen, const char *fmt, ...) {
  va_list ap;
  if (!err || errlen == 0) return;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
}

void dr_extent_add(double *lo, double *hi, double v) {
  if (!isfinite(v)) return;
  if (isnan(*lo) || v < *lo) *lo = v;
  if (isnan(*hi) || v > *hi) *hi = v;
}
