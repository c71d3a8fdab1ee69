/* plot_axis.c: shown ranges of the axes and the data-to-pixel mapping. */
#include <math.h>

#include "plot_canvas.h"

/* fixes the shown range from data extents and the def's limits (NAN = automatic):
 * automatic ends move out to the next tick */
void dr_axis_resolve(dr_axis *a, double dlo, double dhi, double fix_lo, double fix_hi,
                     int max_intervals) {
  double lo = isnan(fix_lo) ? dlo : fix_lo, hi = isnan(fix_hi) ? dhi : fix_hi;
  int auto_lo = isnan(fix_lo), auto_hi = isnan(fix_hi);
  if (a->log) {
    if (!(hi > lo)) { /* one value, or data entirely beyond a fixed end */
      if (auto_lo) lo = hi / 10.0;
      else hi = lo * 10.0;
    }
    if (auto_lo) lo = pow(10.0, floor(log10(lo) + 1e-9));
    if (auto_hi) hi = pow(10.0, ceil(log10(hi) - 1e-9));
    a->ticks = dr_ticks_log(lo, hi, max_intervals + 1);
    if (a->ticks.n >= 2) { /* ticks every k decades: automatic ends on a labelled one */
      double ratio = a->ticks.v[1] / a->ticks.v[0];
      int moved = 0;
      if (auto_lo && a->ticks.v[0] > lo * (1 + 1e-9)) {
        lo = a->ticks.v[0] / ratio;
        moved = 1;
      }
      if (auto_hi && a->ticks.v[a->ticks.n - 1] < hi * (1 - 1e-9)) {
        hi = a->ticks.v[a->ticks.n - 1] * ratio;
        moved = 1;
      }
      if (moved) a->ticks = dr_ticks_log(lo, hi, max_intervals + 2);
    }
  } else {
    if (!(hi > lo)) { /* one value, or data entirely beyond a fixed end */
      double ref = auto_lo && !auto_hi ? hi : lo, d = ref == 0.0 ? 1.0 : fabs(ref) * 0.1;
      if (auto_lo) lo = (auto_hi ? lo : hi) - d;
      if (auto_hi) hi = (auto_lo ? hi : lo) + d;
    }
    a->ticks = dr_ticks_nice(lo, hi, max_intervals);
    if (auto_lo) lo = a->ticks.v[0];
    if (auto_hi) hi = a->ticks.v[a->ticks.n - 1];
    if (!auto_lo || !auto_hi) { /* keep only ticks inside the fixed range */
      double tol = (hi - lo) * 1e-9;
      size_t n = 0;
      for (size_t i = 0; i < a->ticks.n; i++)
        if (a->ticks.v[i] >= lo - tol && a->ticks.v[i] <= hi + tol)
          a->ticks.v[n++] = a->ticks.v[i];
      a->ticks.n = n;
    }
  }
  a->lo = lo;
  a->hi = hi;
}

/* position of v along the axis, 0 at lo and 1 at hi; bounded so that far-off points
 * keep cairo inside its fixed-point range */
double dr_axis_frac(const dr_axis *a, double v) {
  double f;
  if (a->log) f = v > 0.0 ? (log10(v) - log10(a->lo)) / (log10(a->hi) - log10(a->lo)) : -100.0;
  else f = (0.5 * v - 0.5 * a->lo) / (0.5 * a->hi - 0.5 * a->lo); /* halves: no overflow */
  if (!(f >= -100.0)) f = -100.0;
  if (f > 100.0) f = 100.0;
  return f;
}

double dr_canvas_px(const dr_canvas *c, double x) {
  return c->left + dr_axis_frac(&c->x, x) * (c->right - c->left);
}

double dr_canvas_py(const dr_canvas *c, double y) {
  return c->bottom - dr_axis_frac(&c->y, y) * (c->bottom - c->top);
}

double dr_canvas_baseline(const dr_canvas *c) {
  if (c->y.log) return c->bottom;
  return dr_canvas_py(c, fmin(fmax(0.0, c->y.lo), c->y.hi));
}

int dr_canvas_y_ok(const dr_canvas *c, double y) {
  return isfinite(y) && (!c->y.log || y > 0.0);
}
