/* plot_canvas.h: internal to the plot_*.c files. One canvas per plot call: it lays
 * out title, legend, axes and plot area (plot_canvas.c, plot_legend.c, plot_axis.c),
 * maps data to pixels and writes the PNG (plot_png.c). */
#ifndef DR_PLOT_CANVAS_H
#define DR_PLOT_CANVAS_H
#include <cairo.h>
#include <stdio.h>
#include "plot.h"

#include "mathx.h" /* DR_PI */

/* house colours besides the palette */
#define DR_INK 0x222222u   /* text, error bars */
#define DR_AXIS 0x555555u  /* frame and tick marks */
#define DR_GRID 0xE4E4E4u
#define DR_MUTED 0x888888u /* "no data" */

typedef struct dr_axis {
  double lo, hi; /* shown range, data units */
  int log;
  dr_ticks ticks;
} dr_axis;

/* what a legend entry shows next to its label */
typedef enum dr_swatch { DR_SWATCH_LINE, DR_SWATCH_MARKER, DR_SWATCH_PATCH } dr_swatch;

typedef struct dr_legend_item {
  const char *label;
  int color; /* resolved palette index */
} dr_legend_item;

typedef struct dr_canvas {
  cairo_surface_t *surface;
  cairo_t *cr;
  const dr_plot_def *def;
  double s;                           /* size scale, 1 at 800 x 500 */
  double fs_title, fs_label, fs_tick, fs_legend; /* font sizes, px */
  double left, right, top, bottom;    /* plot rectangle, px */
  dr_axis x, y;
  size_t ncat;                        /* > 0: categorical x, category i centred at i + 0.5 */
  double cat_angle;                   /* rotation of category labels, radians */
  int y_integer;                      /* y holds counts: no fractional tick steps */
  dr_swatch swatch;
  double patch_alpha;                 /* fill opacity of DR_SWATCH_PATCH */
  dr_legend_item *legend;
  size_t nlegend, legend_cap;
  double legend_h;
  /* SVG / PDF (def->format): the vector surface streams into this temporary file */
  FILE *vfile;
  int verrno;          /* errno of the first failed write */
  char vtmp[4200];     /* its name (renamed to the path by dr_canvas_write) */
} dr_canvas;

/* validates def, creates the surface; legend_cap = most legend entries to be added;
 * path only names the plot in messages */
dr_rc dr_canvas_open(dr_canvas *c, const char *path, const dr_plot_def *def,
                     size_t legend_cap, dr_swatch swatch, char *err, size_t errlen);
void dr_canvas_close(dr_canvas *c);
/* adds an entry when label is not empty */
void dr_canvas_legend_add(dr_canvas *c, const char *label, int color);
/* lays out axes for data extents (finite, lo <= hi); ncat > 0 makes x categorical */
void dr_canvas_layout(dr_canvas *c, double xlo, double xhi, double ylo, double yhi,
                      size_t ncat);
/* before the data: background and grid; clips to the plot area (pad px beyond it) */
void dr_canvas_begin(dr_canvas *c, double pad);
/* after the data: frame, ticks, labels, legend, title */
void dr_canvas_end(dr_canvas *c);
/* the whole picture of a plot without drawable data */
void dr_canvas_no_data(dr_canvas *c);
/* writes the PNG and closes the canvas in every case */
dr_rc dr_canvas_write(dr_canvas *c, const char *path, char *err, size_t errlen);
/* the SVG / PDF surface of c for def->format, streaming into a temporary file beside path
   (plot_png.c); DR_OK, or DR_FAIL with err */
dr_rc dr_canvas_vector_surface(dr_canvas *c, const char *path, char *err, size_t errlen);

double dr_canvas_px(const dr_canvas *c, double x); /* data x -> pixel column */
double dr_canvas_py(const dr_canvas *c, double y); /* data y -> pixel row */
/* the y pixel where bars and histogram columns start */
double dr_canvas_baseline(const dr_canvas *c);
/* whether y can be drawn on the y axis (finite, and > 0 on log axes) */
int dr_canvas_y_ok(const dr_canvas *c, double y);
void dr_canvas_color(const dr_canvas *c, int color, double alpha);
void dr_canvas_rgb(cairo_t *cr, uint32_t rgb, double alpha);

/* axes (plot_axis.c): fixes a->lo/hi and ticks from data extents and the def's limits
 * (NAN = automatic: that end moves out to the next tick); a->log must be set */
void dr_axis_resolve(dr_axis *a, double dlo, double dhi, double fix_lo, double fix_hi,
                     int max_intervals);
/* position of v along the axis: 0 at lo, 1 at hi */
double dr_axis_frac(const dr_axis *a, double v);

/* legend (plot_legend.c): rows no wider than avail, centred on cx when draw is set;
 * returns the height used */
double dr_canvas_legend_flow(const dr_canvas *c, double avail, int draw, double cx,
                             double y0);

/* text (plot_text.c), in the toy API with fontconfig's "sans-serif" */
int dr_has_text(const char *s); /* not NULL and not empty */
void dr_canvas_font(const dr_canvas *c, double size, int bold);
double dr_canvas_text_w(const dr_canvas *c, const char *t);
double dr_canvas_cap_h(const dr_canvas *c); /* digit height of the current font */
/* text with its baseline at y; ax = 0 left, 0.5 centred, 1 right aligned at x */
void dr_canvas_text_at(const dr_canvas *c, double x, double y, const char *t, double ax);

/* palette index of series k whose requested colour is color */
int dr_color_resolve(int color, size_t k);
/* writes a message to err when err can hold one */
void dr_err(char *err, size_t errlen, const char *fmt, ...);
/* extends [*lo, *hi] by v */
void dr_extent_add(double *lo, double *hi, double v);

#endif
