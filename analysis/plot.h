/* plot.h: declarative 2-D plots for campaign reports (lines, scatter, histograms,
 * grouped bars, box plots), drawn with cairo in one compact house style and written
 * as PNG. A plot is a dr_plot_def (start from dr_default_plot_def()) plus borrowed
 * data arrays; nothing is kept between calls, and equal input gives equal bytes.
 *
 * Every dr_plot_* function returns DR_OK when the PNG was written, DR_BAD_INPUT for a bad
 * dr_plot_def (size, axis limits) and DR_FAIL when drawing, writing or memory failed, with
 * a message naming png_path in err (when err is not NULL). Non-finite values are
 * skipped; a plot without any drawable value says "no data" and succeeds. */
#ifndef DR_PLOT_H
#define DR_PLOT_H
#include <stddef.h>
#include <stdint.h>

#include "dr_rc.h"

/* one data series; arrays are borrowed, never copied or freed */
typedef struct dr_plot_series {
  const char *label;       /* legend text; NULL or "" = not in the legend */
  const double *x, *y;     /* n points. lines/scatter: x may be NULL (= 0, 1, ..., n-1);
                              hist: only x is used, as the sample values;
                              bars: y[i] is the value in category i, x is unused */
  size_t n;
  const double *ylo, *yhi; /* optional (NULL): absolute lower/upper ends, e.g. a 95% CI,
                              not offsets. bars and scatter: error bars; lines: a band */
  int color;               /* index into the house palette, or -1 = the series index */
} dr_plot_series;

/* one group (e.g. "device on") of a box plot: its samples in every category */
typedef struct dr_box_group {
  const char *label;            /* legend text; NULL or "" = not in the legend */
  const double *const *values;  /* values[i]: samples of category i, i < def->ncat */
  const size_t *n;              /* n[i]: number of samples in values[i] (0: no box) */
  int color;                    /* palette index, or -1 = the group index */
} dr_box_group;

/* a dashed reference line across the plot area with its label drawn beside it, e.g. an
 * allowable moment (horizontal) or the first contact (vertical); the axis range is
 * widened to show it */
typedef struct dr_refline {
  int vertical;      /* 1: at x = v (top to bottom), 0: at y = v (left to right) */
  double v;          /* data units; non-finite = not drawn */
  const char *label; /* NULL or "" = none */
  int color;         /* palette index, or -1 = ink */
} dr_refline;

typedef struct dr_plot_def {
  const char *title, *xlabel, *ylabel; /* UTF-8; NULL or "" = none */
  int width, height;                   /* px, 64..8192 each */
  int log_y;                           /* nonzero: log y axis, values <= 0 skipped */
  double xmin, xmax, ymin, ymax;       /* NAN = automatic: data range widened to ticks.
                                          bars/box ignore xmin/xmax */
  const char *const *categories;       /* bars/box: names of the ncat x categories
                                          (part classes); NULL = numbered 1..ncat */
  size_t ncat;
  const dr_refline *refs;              /* nrefs reference lines, drawn over the data
                                          (lines, scatter, hist, bars, box; vertical
                                          ones not on categorical axes) */
  size_t nrefs;
  int format;                          /* DR_PLOT_PNG (0, the default), DR_PLOT_SVG or
                                          DR_PLOT_PDF: the file written (same drawing; a
                                          vector page of width x height pt) */
} dr_plot_def;
enum { DR_PLOT_PNG = 0, DR_PLOT_SVG = 1, DR_PLOT_PDF = 2 };

/* 800 x 500 px, no labels, linear axes, all limits automatic, no categories, no
 * reference lines */
dr_plot_def dr_default_plot_def(void);

dr_rc dr_plot_lines(const char *png_path, const dr_plot_def *def, const dr_plot_series *s,
                    size_t ns, char *err, size_t errlen);
dr_rc dr_plot_scatter(const char *png_path, const dr_plot_def *def, const dr_plot_series *s,
                      size_t ns, char *err, size_t errlen);
/* histograms of s[k].x (several: side by side in each bin, never overlapping, so each
 * fill is a legend colour) with nbins common bins spanning the
 * pooled data (or xmin..xmax when both are set); nbins <= 0 = automatic */
dr_rc dr_plot_hist(const char *png_path, const dr_plot_def *def, const dr_plot_series *s,
                   size_t ns, int nbins, char *err, size_t errlen);
/* grouped bars: s[k].y[i] is series k in category i (i < min(n, ncat)); bars start at 0
 * (at the axis bottom on log axes); ylo/yhi add error bars */
dr_rc dr_plot_bars(const char *png_path, const dr_plot_def *def, const dr_plot_series *s,
                   size_t ns, char *err, size_t errlen);
/* per category, one box per group side by side: whiskers p5..p95, box p25..p75, line at
 * the median; e.g. peak force per part class (categories), device off vs on (groups) */
dr_rc dr_plot_box(const char *png_path, const dr_plot_def *def, const dr_box_group *g,
                  size_t ng, char *err, size_t errlen);

/* house palette: Okabe-Ito, colour-blind safe, reordered so that the first colours
 * contrast best on white (blue, orange, bluish green, vermillion, ...) */
#define DR_PALETTE_SIZE 8
uint32_t dr_palette_rgb(int index); /* 0xRRGGBB; index taken modulo DR_PALETTE_SIZE */

/* axis ticks; exposed so that reports and tests can use the same numbers */
#define DR_TICKS_MAX 32
typedef struct dr_ticks {
  double v[DR_TICKS_MAX]; /* ascending */
  size_t n;
  int decimals;           /* digits after the point in labels; -1 = general format */
  int exponent;           /* labels show v / 10^exponent (0, or a multiple of 3 for
                             values >= 1e5 or < 1e-3); the axis adds "x10^exponent" */
} dr_ticks;
/* ticks at k * step, step = 1, 2 or 5 times a power of ten, the first <= lo and the
 * last >= hi, at most max_intervals (clamped to 1..20) steps: 0..0.93 -> 0, 0.2, ..., 1 */
dr_ticks dr_ticks_nice(double lo, double hi, int max_intervals);
/* ticks inside [lo, hi] (0 < lo < hi) for a log axis: 1-2-5 within two decades, else
 * every k-th power of ten, at most max_ticks (clamped to 2..DR_TICKS_MAX) */
dr_ticks dr_ticks_log(double lo, double hi, int max_ticks);
/* label of tick i, e.g. "0.2", "15" (of 1.5e7 with exponent 6), "10^6" on log axes in
 * UTF-8 superscripts, U+2212 as minus sign; always NUL-terminated */
void dr_ticks_label(const dr_ticks *t, size_t i, char *buf, size_t len);
/* the axis multiplier, "x10^6" written with U+00D7 and superscripts; "" for exponent 0 */
void dr_ticks_multiplier(const dr_ticks *t, char *buf, size_t len);

/* five-number summary of the finite values of v (linear interpolation between order
 * statistics); n = count of finite values, percentiles NAN when that is 0 */
typedef struct dr_box_summary {
  double p5, p25, p50, p75, p95;
  size_t n;
} dr_box_summary;
dr_rc dr_box_summarize(const double *v, size_t n, dr_box_summary *out, char *err,
                       size_t errlen);

#endif
