/* plot_canvas.c: the house style. Layout, from the top: title, legend, plot area with
 * grid, tick labels and axis labels; sizes scale with the picture. */
#include "plot_canvas.h"

#include "dr_assert.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DR_SIZE_MIN 64
#define DR_SIZE_MAX 8192

dr_rc dr_canvas_open(dr_canvas *c, const char *path, const dr_plot_def *def,
                     size_t legend_cap, dr_swatch swatch, char *err, size_t errlen) {
  DR_ASSERT(c && path && def);
  memset(c, 0, sizeof *c);
  if (def->width < DR_SIZE_MIN || def->width > DR_SIZE_MAX || def->height < DR_SIZE_MIN ||
      def->height > DR_SIZE_MAX) {
    dr_err(err, errlen, "%s: plot size %dx%d px out of range %d..%d", path, def->width,
           def->height, DR_SIZE_MIN, DR_SIZE_MAX);
    return DR_BAD_INPUT;
  }
  if (!isnan(def->xmin) && !isnan(def->xmax) && !(def->xmin < def->xmax)) {
    dr_err(err, errlen, "%s: xmin %g must be below xmax %g", path, def->xmin, def->xmax);
    return DR_BAD_INPUT;
  }
  if (!isnan(def->ymin) && !isnan(def->ymax) && !(def->ymin < def->ymax)) {
    dr_err(err, errlen, "%s: ymin %g must be below ymax %g", path, def->ymin, def->ymax);
    return DR_BAD_INPUT;
  }
  if (def->log_y && (def->ymin <= 0.0 || def->ymax <= 0.0)) { /* NAN compares false */
    dr_err(err, errlen, "%s: log y axis needs positive ymin/ymax", path);
    return DR_BAD_INPUT;
  }
  if (legend_cap > 0) {
    c->legend = malloc(legend_cap * sizeof *c->legend);
    if (!c->legend) {
      dr_err(err, errlen, "%s: out of memory", path);
      return DR_FAIL;
    }
  }
  c->legend_cap = legend_cap;
  c->def = def;
  if (def->format == DR_PLOT_SVG || def->format == DR_PLOT_PDF) {
    /* vector output: drawn straight onto an SVG / PDF page of width x height pt */
    if (dr_canvas_vector_surface(c, path, err, errlen) != DR_OK) {
      dr_canvas_close(c);
      return DR_FAIL;
    }
  } else {
    c->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, def->width, def->height);
  }
  c->cr = cairo_create(c->surface);
  if (cairo_status(c->cr) != CAIRO_STATUS_SUCCESS) {
    dr_err(err, errlen, "%s: cannot create a %dx%d image: %s", path, def->width,
           def->height, cairo_status_to_string(cairo_status(c->cr)));
    dr_canvas_close(c);
    return DR_FAIL;
  }
  c->def = def;
  c->swatch = swatch;
  c->patch_alpha = 1.0;
  c->s = fmin(def->width / 800.0, def->height / 500.0);
  c->s = fmax(0.6, fmin(c->s, 3.0));
  c->fs_title = 16.0 * c->s;
  c->fs_label = 13.0 * c->s;
  c->fs_tick = 11.5 * c->s;
  c->fs_legend = 12.0 * c->s;
  c->y.log = def->log_y != 0;
  dr_canvas_rgb(c->cr, 0xFFFFFF, 1.0);
  cairo_paint(c->cr);
  return DR_OK;
}

void dr_canvas_close(dr_canvas *c) {
  if (c->cr) cairo_destroy(c->cr);
  if (c->surface) cairo_surface_destroy(c->surface);
  if (c->vfile) { /* a vector page not written (dr_canvas_write closes it): no partial file left */
    fclose(c->vfile);
    remove(c->vtmp);
    c->vfile = NULL;
  }
  free(c->legend);
  c->cr = NULL;
  c->surface = NULL;
  c->legend = NULL;
}

/* widest tick label */
static double ticks_max_w(const dr_canvas *c, const dr_ticks *t) {
  char buf[64];
  double w = 0.0;
  for (size_t i = 0; i < t->n; i++) {
    dr_ticks_label(t, i, buf, sizeof buf);
    w = fmax(w, dr_canvas_text_w(c, buf));
  }
  return w;
}

static const char *category_name(const dr_canvas *c, size_t i, char *buf, size_t len) {
  if (c->def->categories && c->def->categories[i]) return c->def->categories[i];
  snprintf(buf, len, "%zu", i + 1);
  return buf;
}

/* widest category label; 0 when there are none */
static double categories_max_w(const dr_canvas *c) {
  char buf[32];
  double w = 0.0;
  for (size_t i = 0; i < c->ncat; i++)
    w = fmax(w, dr_canvas_text_w(c, category_name(c, i, buf, sizeof buf)));
  return w;
}

void dr_canvas_layout(dr_canvas *c, double xlo, double xhi, double ylo, double yhi,
                      size_t ncat) {
  const dr_plot_def *d = c->def;
  double s = c->s, W = d->width, H = d->height, pad = 10 * s, tick = 4 * s, gap = 4 * s;
  double top0, xlab_h, ylab_w, tick_h;
  int y_exp = 0, x_exp = 0; /* multipliers need room: above the y and below the x axis */
  c->ncat = ncat;
  c->cat_angle = 0.0;
  for (size_t k = 0; k < d->nrefs; k++) { /* reference lines are part of the picture */
    const dr_refline *r = &d->refs[k];
    if (!isfinite(r->v) || (r->vertical && ncat) || (!r->vertical && d->log_y && r->v <= 0)) continue;
    if (r->vertical) dr_extent_add(&xlo, &xhi, r->v);
    else dr_extent_add(&ylo, &yhi, r->v);
  }
  c->legend_h = dr_canvas_legend_flow(c, W - 2 * pad, 0, 0, 0);
  top0 = pad + (dr_has_text(d->title) ? c->fs_title * 1.7 : 0.0) + c->legend_h +
         (c->legend_h > 0 ? 6 * s : 4 * s) + c->fs_tick / 2;
  xlab_h = dr_has_text(d->xlabel) ? c->fs_label * 1.6 : 0.0;
  ylab_w = dr_has_text(d->ylabel) ? c->fs_label * 1.6 : 0.0;
  dr_canvas_font(c, c->fs_tick, 0);
  tick_h = dr_canvas_cap_h(c) + gap;
  /* slanting the category labels or adding a multiplier row takes room from the plot
   * area, which can change the ticks: repeat until nothing changes (at most 3 passes) */
  for (int pass = 0; pass < 3; pass++) {
    double xt_h = tick_h, angle = c->cat_angle, plot_h;
    int ny;
    if (ncat && angle != 0.0) /* slanted labels: their vertical extent */
      xt_h = categories_max_w(c) * sin(angle) + dr_canvas_cap_h(c) * cos(angle) + gap;
    c->top = top0 + (y_exp ? c->fs_tick * 1.4 : 0.0);
    c->bottom = H - pad - fmax(xlab_h, x_exp ? c->fs_tick * 1.6 : 0.0) - xt_h - tick - gap;
    plot_h = c->bottom - c->top;
    ny = (int)(plot_h / (48 * s));
    ny = ny < 2 ? 2 : ny > 10 ? 10 : ny;
    if (c->y_integer && !c->y.log) { /* counts: steps of at least 1 */
      double span = ceil(yhi - ylo);
      if (span < ny) ny = span < 1.0 ? 1 : (int)span;
    }
    dr_axis_resolve(&c->y, ylo, yhi, d->ymin, d->ymax, ny);
    c->left = pad + ylab_w + ticks_max_w(c, &c->y.ticks) + gap + tick;
    c->right = W - 1.5 * pad;
    if (ncat) {
      double slot = (c->right - c->left) / (double)ncat;
      c->x.log = 0;
      c->x.lo = 0.0;
      c->x.hi = (double)ncat;
      memset(&c->x.ticks, 0, sizeof c->x.ticks);
      if (categories_max_w(c) > slot * 0.92) c->cat_angle = 35.0 * DR_PI / 180.0;
    } else {
      int nx = (int)((c->right - c->left) / (80 * s));
      nx = nx < 2 ? 2 : nx > 12 ? 12 : nx;
      for (;;) { /* fewer ticks until the labels stop touching */
        double w;
        c->x.log = 0;
        dr_axis_resolve(&c->x, xlo, xhi, d->xmin, d->xmax, nx);
        w = ticks_max_w(c, &c->x.ticks);
        if (nx <= 1 || (w + 12 * s) * (double)c->x.ticks.n <= (c->right - c->left) * 1.05) break;
        nx--;
      }
      if (c->x.ticks.n > 0) { /* room for half of the last label right of the plot */
        char buf[64];
        dr_ticks_label(&c->x.ticks, c->x.ticks.n - 1, buf, sizeof buf);
        c->right = fmin(c->right, W - dr_canvas_text_w(c, buf) / 2 - 4 * s);
      }
    }
    if (angle == c->cat_angle && y_exp == (c->y.ticks.exponent != 0) &&
        x_exp == (c->x.ticks.exponent != 0))
      break;
    y_exp = c->y.ticks.exponent != 0;
    x_exp = c->x.ticks.exponent != 0;
  }
}

static double snap(double v) { return floor(v) + 0.5; } /* crisp 1 px lines */

void dr_canvas_begin(dr_canvas *c, double pad) {
  cairo_t *cr = c->cr;
  cairo_set_line_width(cr, 1.0);
  dr_canvas_rgb(cr, DR_GRID, 1.0);
  for (size_t i = 0; i < c->y.ticks.n; i++) {
    double y = snap(dr_canvas_py(c, c->y.ticks.v[i]));
    cairo_move_to(cr, c->left, y);
    cairo_line_to(cr, c->right, y);
  }
  for (size_t i = 0; i < c->x.ticks.n; i++) {
    double x = snap(dr_canvas_px(c, c->x.ticks.v[i]));
    cairo_move_to(cr, x, c->top);
    cairo_line_to(cr, x, c->bottom);
  }
  cairo_stroke(cr);
  cairo_save(cr);
  cairo_rectangle(cr, c->left - pad, c->top - pad, c->right - c->left + 2 * pad,
                  c->bottom - c->top + 2 * pad);
  cairo_clip(cr);
}

static void draw_title_and_labels(dr_canvas *c) {
  cairo_t *cr = c->cr;
  const dr_plot_def *d = c->def;
  double s = c->s, pad = 10 * s, W = d->width, H = d->height;
  double cx = (c->left + c->right) / 2, y = pad;
  dr_canvas_rgb(cr, DR_INK, 1.0);
  if (dr_has_text(d->title)) {
    double fs = c->fs_title, w;
    dr_canvas_font(c, fs, 1);
    w = dr_canvas_text_w(c, d->title);
    if (w > W - 2 * pad) { /* long title: shrink, down to 70 % */
      fs = fmax(fs * 0.7, fs * (W - 2 * pad) / w);
      dr_canvas_font(c, fs, 1);
      w = dr_canvas_text_w(c, d->title);
    }
    /* centred on the plot area, shifted to stay inside the image */
    double x = fmax(pad, fmin(cx - w / 2, W - pad - w));
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    dr_canvas_text_at(c, x, y + fe.ascent, d->title, 0.0);
    y += c->fs_title * 1.7;
  }
  dr_canvas_legend_flow(c, W - 2 * pad, 1, cx, y);
  dr_canvas_rgb(cr, DR_INK, 1.0);
  dr_canvas_font(c, c->fs_label, 0);
  if (dr_has_text(d->xlabel))
    dr_canvas_text_at(c, cx, H - pad - c->fs_label * 0.3, d->xlabel, 0.5);
  if (dr_has_text(d->ylabel)) {
    cairo_save(cr);
    cairo_translate(cr, pad + c->fs_label * 1.0, (c->top + c->bottom) / 2);
    cairo_rotate(cr, -DR_PI / 2);
    dr_canvas_text_at(c, 0, 0, d->ylabel, 0.5);
    cairo_restore(cr);
  }
}

static void draw_frame(const dr_canvas *c) {
  cairo_t *cr = c->cr;
  cairo_set_line_width(cr, 1.0);
  dr_canvas_rgb(cr, DR_AXIS, 1.0);
  cairo_rectangle(cr, snap(c->left), snap(c->top), floor(c->right) - floor(c->left),
                  floor(c->bottom) - floor(c->top));
  cairo_stroke(cr);
}

/* dashed reference lines with their labels, inside the plot area */
static void draw_refs(dr_canvas *c) {
  const dr_plot_def *d = c->def;
  cairo_t *cr = c->cr;
  double s = c->s, dash[2] = {6 * s, 4 * s};
  for (size_t k = 0; k < d->nrefs; k++) {
    const dr_refline *r = &d->refs[k];
    if (!isfinite(r->v) || (r->vertical && c->ncat)) continue;
    if (r->vertical ? !(r->v >= fmin(c->x.lo, c->x.hi) && r->v <= fmax(c->x.lo, c->x.hi))
                    : !dr_canvas_y_ok(c, r->v) || !(dr_axis_frac(&c->y, r->v) >= 0 && dr_axis_frac(&c->y, r->v) <= 1))
      continue;
    if (r->color >= 0) dr_canvas_color(c, r->color, 1.0);
    else dr_canvas_rgb(cr, DR_INK, 1.0);
    cairo_set_line_width(cr, 1.5 * s);
    cairo_set_dash(cr, dash, 2, 0);
    double px = r->vertical ? snap(dr_canvas_px(c, r->v)) : 0, py = r->vertical ? 0 : snap(dr_canvas_py(c, r->v));
    if (r->vertical) {
      cairo_move_to(cr, px, c->top);
      cairo_line_to(cr, px, c->bottom);
    } else {
      cairo_move_to(cr, c->left, py);
      cairo_line_to(cr, c->right, py);
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, NULL, 0, 0);
    if (!dr_has_text(r->label)) continue;
    dr_canvas_font(c, c->fs_legend * 0.92, 0);
    double ch = dr_canvas_cap_h(c), w = dr_canvas_text_w(c, r->label);
    if (r->vertical) { /* beside the line near the top, on the side with room */
      double x = px + 4 * s + w <= c->right ? px + 4 * s : px - 4 * s - w;
      dr_canvas_text_at(c, x, c->top + ch + 5 * s + (double)(k % 2) * ch * 1.6, r->label, 0.0);
    } else { /* above the line at the right end */
      dr_canvas_text_at(c, c->right - 4 * s, py - 4 * s, r->label, 1.0);
    }
  }
}

void dr_canvas_end(dr_canvas *c) {
  cairo_t *cr = c->cr;
  double s = c->s, tick = 4 * s, gap = 4 * s, ch;
  char buf[64];
  draw_refs(c);
  cairo_restore(cr); /* the clip of dr_canvas_begin */
  draw_frame(c);
  dr_canvas_font(c, c->fs_tick, 0);
  ch = dr_canvas_cap_h(c);
  cairo_set_line_width(cr, 1.0);
  for (size_t i = 0; i < c->y.ticks.n; i++) {
    double y = snap(dr_canvas_py(c, c->y.ticks.v[i]));
    dr_canvas_rgb(cr, DR_AXIS, 1.0);
    cairo_move_to(cr, snap(c->left), y);
    cairo_line_to(cr, snap(c->left) - tick, y);
    cairo_stroke(cr);
    dr_canvas_rgb(cr, DR_INK, 1.0);
    dr_ticks_label(&c->y.ticks, i, buf, sizeof buf);
    dr_canvas_text_at(c, c->left - tick - gap, y + ch / 2, buf, 1.0);
  }
  for (size_t i = 0; i < c->x.ticks.n; i++) {
    double x = snap(dr_canvas_px(c, c->x.ticks.v[i]));
    dr_canvas_rgb(cr, DR_AXIS, 1.0);
    cairo_move_to(cr, x, snap(c->bottom));
    cairo_line_to(cr, x, snap(c->bottom) + tick);
    cairo_stroke(cr);
    dr_canvas_rgb(cr, DR_INK, 1.0);
    dr_ticks_label(&c->x.ticks, i, buf, sizeof buf);
    dr_canvas_text_at(c, x, c->bottom + tick + gap + ch, buf, 0.5);
  }
  for (size_t i = 0; i < c->ncat; i++) {
    double x = snap(dr_canvas_px(c, (double)i + 0.5));
    const char *name = category_name(c, i, buf, sizeof buf);
    dr_canvas_rgb(cr, DR_AXIS, 1.0);
    cairo_move_to(cr, x, snap(c->bottom));
    cairo_line_to(cr, x, snap(c->bottom) + tick);
    cairo_stroke(cr);
    dr_canvas_rgb(cr, DR_INK, 1.0);
    if (c->cat_angle == 0.0) {
      dr_canvas_text_at(c, x, c->bottom + tick + gap + ch, name, 0.5);
    } else { /* slanted, ending under the tick */
      cairo_save(cr);
      cairo_translate(cr, x + ch * 0.3, c->bottom + tick + gap);
      cairo_rotate(cr, -c->cat_angle);
      dr_canvas_text_at(c, 0, ch, name, 1.0);
      cairo_restore(cr);
    }
  }
  dr_ticks_multiplier(&c->y.ticks, buf, sizeof buf);
  if (buf[0]) dr_canvas_text_at(c, c->left, c->top - ch * 0.5 - 2 * gap, buf, 0.0);
  dr_ticks_multiplier(&c->x.ticks, buf, sizeof buf);
  if (buf[0]) /* on the x label's line, at the right end */
    dr_canvas_text_at(c, c->right, c->def->height - 10 * s - c->fs_label * 0.3, buf, 1.0);
  draw_title_and_labels(c);
}

void dr_canvas_no_data(dr_canvas *c) {
  double s = c->s, pad = 10 * s;
  const dr_plot_def *d = c->def;
  double title_h = dr_has_text(d->title) ? c->fs_title * 1.7 : 0.0;
  c->legend_h = dr_canvas_legend_flow(c, d->width - 2 * pad, 0, 0, 0);
  c->top = pad + title_h + c->legend_h + 6 * s;
  c->bottom = d->height - pad - (dr_has_text(d->xlabel) ? c->fs_label * 1.6 : 0.0) - 2 * pad;
  c->left = pad + (dr_has_text(d->ylabel) ? c->fs_label * 1.6 : 0.0) + 2 * pad;
  c->right = d->width - 1.5 * pad;
  c->x.ticks.n = c->y.ticks.n = 0;
  c->ncat = 0;
  draw_frame(c);
  dr_canvas_font(c, c->fs_label * 1.2, 0);
  dr_canvas_rgb(c->cr, DR_MUTED, 1.0);
  dr_canvas_text_at(c, (c->left + c->right) / 2,
                    (c->top + c->bottom) / 2 + dr_canvas_cap_h(c) / 2, "no data", 0.5);
  draw_title_and_labels(c);
}
