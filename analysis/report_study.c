/* report_study.c: figures and sections of design studies (see report_study.h). */
#include "report_study.h"

#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5log.h"
#include "plot.h"
#include "report_impl.h"
#include "stats.h"

#define Z95 1.959963984540054

dr_rc dr_study_plot_compare(const char *png, const dr_compare *c, int kind, char *err, size_t errlen) {
  const char *cats[3];
  double y[2][3], lo[2][3], hi[2][3];
  for (int gi = 0; gi < c->ngroups; gi++) {
    const dr_cmp_group *g = &c->g[gi];
    const dr_cmp_prop *p = kind ? &g->tipped : &g->retained;
    cats[gi] = g->device < 0 ? "all trials" : g->device ? "device on" : "device off";
    y[0][gi] = p->have_a ? 100 * p->ra : NAN, lo[0][gi] = 100 * p->loa, hi[0][gi] = 100 * p->hia;
    y[1][gi] = p->have_b ? 100 * p->rb : NAN, lo[1][gi] = 100 * p->lob, hi[1][gi] = 100 * p->hib;
  }
  dr_plot_series s[2] = {{"A", NULL, y[0], (size_t)c->ngroups, lo[0], hi[0], 0},
                    {"B", NULL, y[1], (size_t)c->ngroups, lo[1], hi[1], 1}};
  dr_plot_def d = dr_default_plot_def();
  d.title = kind ? "Tip-over after touchdown, A vs B (95 % Wilson)" : "Stability retention, A vs B (95 % Wilson)";
  d.ylabel = kind ? "tipped over (%)" : "retained (%)";
  d.ymin = 0;
  d.ymax = 100;
  d.categories = cats;
  d.ncat = (size_t)c->ngroups;
  return dr_plot_bars(png, &d, s, 2, err, errlen);
}

/* ------------------------------------------------------------------ heatmap */

/* viridis at t in [0, 1] (five stops, linear between them) */
static void viridis(double t, double rgb[3]) {
  static const double stops[5][3] = {{0.267, 0.005, 0.329}, {0.230, 0.322, 0.546}, {0.128, 0.567, 0.551},
                                     {0.369, 0.789, 0.383}, {0.993, 0.906, 0.144}};
  if (!(t >= 0)) t = 0;
  if (t > 1) t = 1;
  double x = t * 4;
  int i = (int)x;
  if (i > 3) i = 3;
  double f = x - i;
  for (int k = 0; k < 3; k++) rgb[k] = stops[i][k] + f * (stops[i + 1][k] - stops[i][k]);
}

static void text_c(cairo_t *cr, double x, double y, const char *t, double ax) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, t, &e);
  cairo_move_to(cr, x - ax * e.x_advance, y);
  cairo_show_text(cr, t);
}

int dr_study_heatmap(const char *png, const char *title, const char *xlabel, const char *const *xl, int nx,
                     const char *ylabel, const char *const *yl, int ny, const double *v, const char *const *cell,
                     double vmin, double vmax, const char *unit, int hi_bad, char *err, size_t errlen) {
  const int W = DR_REPORT_FIG_W, H = DR_REPORT_FIG_H;
  cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  cairo_t *cr = cairo_create(sf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 16);
  cairo_set_source_rgb(cr, 0.133, 0.133, 0.133);
  text_c(cr, W / 2.0, 28, title, 0.5);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  double L = ny > 1 ? 150 : 60, R = W - 120, T = 50, B = H - 70;
  double cw = (R - L) / nx, ch = (B - T) / ny;
  if (!(vmax > vmin)) vmax = vmin + 1;
  for (int iy = 0; iy < ny; iy++)
    for (int ix = 0; ix < nx; ix++) {
      double val = v[iy * nx + ix], x0 = L + ix * cw, y0 = B - (iy + 1) * ch; /* first level at the bottom */
      double rgb[3] = {0.93, 0.93, 0.93};
      double t = (val - vmin) / (vmax - vmin);
      if (isfinite(val)) viridis(hi_bad ? 1 - t : t, rgb);
      cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
      cairo_rectangle(cr, x0 + 1, y0 + 1, cw - 2, ch - 2);
      cairo_fill(cr);
      double lum = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
      if (lum > 0.5) cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      else cairo_set_source_rgb(cr, 1, 1, 1);
      const char *txt = cell ? cell[iy * nx + ix] : NULL;
      if (!txt) continue;
      char buf[128];
      snprintf(buf, sizeof buf, "%s", txt);
      char *nl = strchr(buf, '\n');
      if (nl) *nl = '\0';
      double fs = ch < 60 || cw < 70 ? 11 : 14;
      cairo_set_font_size(cr, fs);
      text_c(cr, x0 + cw / 2, y0 + ch / 2 - (nl ? 2 : -fs / 3), buf, 0.5);
      if (nl) {
        cairo_set_font_size(cr, fs - 2);
        text_c(cr, x0 + cw / 2, y0 + ch / 2 + fs, nl + 1, 0.5);
      }
    }
  cairo_set_source_rgb(cr, 0.133, 0.133, 0.133);
  cairo_set_font_size(cr, 12);
  for (int ix = 0; ix < nx; ix++) text_c(cr, L + (ix + 0.5) * cw, B + 18, xl[ix], 0.5);
  for (int iy = 0; iy < ny && ny > 1; iy++) text_c(cr, L - 8, B - (iy + 0.5) * ch + 4, yl[iy], 1);
  cairo_set_font_size(cr, 13);
  text_c(cr, (L + R) / 2, B + 44, xlabel, 0.5);
  if (ny > 1 && ylabel) {
    cairo_save(cr);
    cairo_translate(cr, 18, (T + B) / 2);
    cairo_rotate(cr, -3.14159265358979323846 / 2);
    text_c(cr, 0, 0, ylabel, 0.5);
    cairo_restore(cr);
  }
  /* colour bar */
  double bx = R + 30, bw = 18;
  for (int k = 0; k < 100; k++) {
    double rgb[3], t = (k + 0.5) / 100;
    viridis(hi_bad ? 1 - t : t, rgb);
    cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
    cairo_rectangle(cr, bx, B - (k + 1) * (B - T) / 100, bw, (B - T) / 100 + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0.133, 0.133, 0.133);
  cairo_set_font_size(cr, 11);
  char lab[64];
  snprintf(lab, sizeof lab, "%.3g", vmax);
  text_c(cr, bx + bw + 4, T + 8, lab, 0);
  snprintf(lab, sizeof lab, "%.3g", vmin);
  text_c(cr, bx + bw + 4, B, lab, 0);
  if (unit) text_c(cr, bx + bw / 2, T - 8, unit, 0.5);
  cairo_destroy(cr);
  cairo_status_t st = cairo_surface_write_to_png(sf, png);
  cairo_surface_destroy(sf);
  if (st != CAIRO_STATUS_SUCCESS) {
    snprintf(err, errlen, "%s: cannot write PNG: %s", png, cairo_status_to_string(st));
    return -1;
  }
  return 0;
}

/* ------------------------------------------------------------------ the report section */

typedef struct study_in {
  int npoints, nvars;
  char var[4][128];
  int nlev[4];
  char lev[4][64][64];
  char **label;                /* per point */
  dr_schema rs, ps;
  void *rrows, *prows;
  size_t nr, np;
} study_in;

static void split_lines(char *text, char **out, int max, int *n) {
  *n = 0;
  for (char *p = text; p && *n < max;) {
    char *nl = strchr(p, '\n');
    if (nl) *nl = '\0';
    out[(*n)++] = p;
    p = nl ? nl + 1 : NULL;
  }
}

static double rget(const dr_schema *s, const void *rows, size_t i, const char *name) {
  int c = dr_schema_find(s, name);
  if (c < 0) return NAN;
  if (s->cols[c].type == DR_COL_I32) return *dr_row_i32(s, (void *)rows, i, c);
  return *dr_row_f64(s, (void *)rows, i, c);
}

/* row of (design, device) in design_retention, or -1 */
static long find_row(const study_in *st, int k, int dev) {
  for (size_t i = 0; i < st->nr; i++)
    if ((int)rget(&st->rs, st->rrows, i, "design") == k && (int)rget(&st->rs, st->rrows, i, "device") == dev)
      return (long)i;
  return -1;
}

static int read_study(const char *input, study_in *st, char *err, size_t errlen) {
  memset(st, 0, sizeof *st);
  char *vars = NULL, *levels = NULL, *labels = NULL;
  if (dr_h5_read_attr_str(input, "/designs", "variables", &vars, err, errlen) != 0 ||
      dr_h5_read_attr_str(input, "/designs", "levels", &levels, err, errlen) != 0 ||
      dr_h5_read_attr_str(input, "/designs", "labels", &labels, err, errlen) != 0 ||
      dr_h5_read_table(input, "/summary/design_retention", &st->rs, &st->rrows, &st->nr, err, errlen) != 0) {
    free(vars), free(levels), free(labels);
    return -1;
  }
  char e2[256];
  if (dr_h5_read_table(input, "/summary/design_paired", &st->ps, &st->prows, &st->np, e2, sizeof e2) != 0) st->np = 0;
  char *vl[4], *ll[4];
  split_lines(vars, vl, 4, &st->nvars);
  for (int j = 0; j < st->nvars; j++) snprintf(st->var[j], sizeof st->var[j], "%s", vl[j]);
  int nll;
  split_lines(levels, ll, 4, &nll);
  for (int j = 0; j < nll && j < st->nvars; j++) {
    char *p = strstr(ll[j], ": ");
    p = p ? p + 2 : ll[j];
    for (char *tok = p; tok && st->nlev[j] < 64;) {
      char *c = strstr(tok, ", ");
      if (c) *c = '\0';
      snprintf(st->lev[j][st->nlev[j]++], 64, "%s", tok);
      tok = c ? c + 2 : NULL;
    }
  }
  int n = 1;
  for (char *p = labels; *p; p++) n += *p == '\n';
  st->label = calloc((size_t)n, sizeof *st->label);
  int got = 0;
  if (st->label) split_lines(labels, st->label, n, &got);
  st->npoints = got;
  /* label strings live in `labels`, kept as the first pointer's block */
  free(vars), free(levels);
  return st->label ? 0 : -1;
}

static void free_study(study_in *st) {
  if (st->label) free(st->label[0]);
  free(st->label);
  free(st->rrows), free(st->prows);
}

/* one map over the design (kind: 0 retention, 1 tip-over, 2 arm moment p95, 3 paired gain) */
static int study_map(const study_in *st, dr_rout *o, dr_doc *d, int kind, int dev, const char *dev_name) {
  int nx = st->nvars == 2 ? st->nlev[1] : st->nlev[0], ny = st->nvars == 2 ? st->nlev[0] : 1;
  int n = nx * ny;
  double *v = malloc((size_t)n * sizeof *v);
  char **cells = calloc((size_t)n, sizeof *cells);
  char (*buf)[96] = calloc((size_t)n, sizeof *buf);
  if (!v || !cells || !buf) {
    free(v), free(cells), free(buf);
    snprintf(o->err, sizeof o->err, "study map: out of memory");
    o->failed = 1;
    return -1;
  }
  int any = 0;
  double vmin = INFINITY, vmax = -INFINITY;
  for (int k = 0; k < n && k < st->npoints; k++) {
    int iy = st->nvars == 2 ? k / nx : 0, ix = st->nvars == 2 ? k % nx : k;
    int c = iy * nx + ix;
    v[c] = NAN;
    cells[c] = buf[c];
    snprintf(buf[c], sizeof buf[c], "-");
    if (kind == 3) {
      for (size_t i = 0; i < st->np; i++)
        if ((int)rget(&st->ps, st->prows, i, "design") == k) {
          v[c] = rget(&st->ps, st->prows, i, "delta_rate");
          snprintf(buf[c], sizeof buf[c], "%+.0f pp\np = %.2g", 100 * v[c], rget(&st->ps, st->prows, i, "mcnemar_p"));
        }
    } else {
      long r = find_row(st, k, dev);
      if (r < 0) continue;
      if (kind == 0) {
        v[c] = rget(&st->rs, st->rrows, (size_t)r, "rate");
        double hw = 0.5 * (rget(&st->rs, st->rrows, (size_t)r, "wilson_hi") - rget(&st->rs, st->rrows, (size_t)r, "wilson_lo"));
        snprintf(buf[c], sizeof buf[c], "%.0f %%\n\xC2\xB1%.0f pp", 100 * v[c], 100 * hw);
      } else if (kind == 1) {
        if (rget(&st->rs, st->rrows, (size_t)r, "tipped") < 0) continue;
        v[c] = rget(&st->rs, st->rrows, (size_t)r, "tip_rate");
        double hw = 0.5 * (rget(&st->rs, st->rrows, (size_t)r, "tip_hi") - rget(&st->rs, st->rrows, (size_t)r, "tip_lo"));
        snprintf(buf[c], sizeof buf[c], "%.0f %%\n\xC2\xB1%.0f pp", 100 * v[c], 100 * hw);
      } else {
        v[c] = rget(&st->rs, st->rrows, (size_t)r, "arm_moment_p95");
        snprintf(buf[c], sizeof buf[c], "%.1f\nmax %.1f", v[c], rget(&st->rs, st->rrows, (size_t)r, "arm_moment_max"));
      }
    }
    if (isfinite(v[c])) {
      any = 1;
      if (kind == 1 || kind == 2 || kind == 3) {
        if (v[c] < vmin) vmin = v[c];
        if (v[c] > vmax) vmax = v[c];
      }
    }
  }
  int rc = 0;
  if (any) {
    static const char *const what[4] = {"retention", "tipover", "arm_moment", "gain"};
    static const char *const titles[4] = {"Stability retention", "Tip-over after touchdown", "Arm root moment, p95",
                                          "Gain of the device (on - off, paired)"};
    char name[96], title[160], caption[256];
    snprintf(name, sizeof name, "study_%s%s%s.png", what[kind], dev_name ? "_" : "", dev_name ? dev_name : "");
    snprintf(title, sizeof title, "%s%s%s%s", titles[kind], dev_name ? ", device " : "", dev_name ? dev_name : "", "");
    if (kind == 0 || kind == 1) vmin = 0, vmax = 1;
    if (kind == 3) {
      double m = fmax(fabs(vmin), fabs(vmax));
      vmin = -m, vmax = m;
    }
    if (kind == 2 && vmin == vmax) vmax = vmin + 1;
    const char *xl[64], *yl[64];
    int xv = st->nvars == 2 ? 1 : 0;
    for (int i = 0; i < nx; i++) xl[i] = st->lev[xv][i];
    for (int i = 0; i < ny && st->nvars == 2; i++) yl[i] = st->lev[0][i];
    char tmp[4096];
    dr_rout_tmp_path(o, name, tmp, sizeof tmp);
    if (dr_study_heatmap(tmp, title, st->var[xv], xl, nx, st->nvars == 2 ? st->var[0] : NULL, yl, ny, v,
                         (const char *const *)cells, vmin, vmax,
                         kind == 2 ? "N m" : kind == 3 ? "rate" : "rate", kind == 1 || kind == 2, o->err,
                         sizeof o->err) != 0) {
      o->failed = 1;
      rc = -1;
    } else if (dr_rout_record(o, name) != 0) {
      rc = -1;
    } else {
      snprintf(caption, sizeof caption, "%s per design point%s (cell: value and %s)", titles[kind],
               dev_name ? (dev ? ", device on" : ", device off") : "",
               kind <= 1 ? "half-width of the 95 % Wilson interval" : kind == 2 ? "largest trial" : "McNemar exact p");
      dr_doc_image(d, name, caption);
    }
  }
  free(v), free(cells), free(buf);
  return rc;
}

int dr_report_study_section(const char *input, dr_rout *o, dr_doc *d) {
  char err[1024];
  char *probe = NULL;
  if (dr_h5_read_attr_str(input, "/designs", "variables", &probe, err, sizeof err) != 0) return 0; /* no sweep */
  free(probe);
  study_in st;
  if (read_study(input, &st, err, sizeof err) != 0) {
    snprintf(o->err, sizeof o->err, "%s", err);
    o->failed = 1;
    return -1;
  }
  dr_doc_heading(d, 2, "9. Design study");
  dr_doc_para(d, "This file is a design study (`droprig sweep`): %d design points over %d variable%s, each an ordinary "
              "campaign with the same seed, so every point sees the same dispersion draws (common random numbers). "
              "Sections 1-8 above pool the trials of all design points; this section separates them.",
              st.npoints, st.nvars, st.nvars == 1 ? "" : "s");
  int has_dev[2] = {0, 0}, has_tip = 0;
  for (size_t i = 0; i < st.nr; i++) {
    int dev = (int)rget(&st.rs, st.rrows, i, "device");
    if (dev == 0 || dev == 1) has_dev[dev] = 1;
    if (rget(&st.rs, st.rrows, i, "tipped") >= 0) has_tip = 1;
  }
  const char *hdr[8] = {"design point", "device", "n", "retained [95 % Wilson]", "tipped over", "arm moment p95 / max (N m)",
                        "gain on - off", "McNemar p"};
  int paired = st.np > 0;
  dr_doc_table(d, paired ? 8 : 6, hdr, paired ? "llrlllrr" : "llrlll");
  for (size_t i = 0; i < st.nr; i++) {
    int k = (int)rget(&st.rs, st.rrows, i, "design"), dev = (int)rget(&st.rs, st.rrows, i, "device");
    dr_doc_cell(d, "%s", k >= 0 && k < st.npoints ? st.label[k] : "?");
    dr_doc_cell(d, "%s", dev ? "on" : "off");
    dr_doc_cell(d, "%.0f", rget(&st.rs, st.rrows, i, "n"));
    dr_doc_cell(d, "%.1f %% [%.1f, %.1f]", 100 * rget(&st.rs, st.rrows, i, "rate"),
                100 * rget(&st.rs, st.rrows, i, "wilson_lo"), 100 * rget(&st.rs, st.rrows, i, "wilson_hi"));
    double tn = rget(&st.rs, st.rrows, i, "tip_n"), tu = rget(&st.rs, st.rrows, i, "tip_undetermined");
    if (rget(&st.rs, st.rrows, i, "tipped") >= 0 && tn == 0)
      dr_doc_cell(d, "no verdict (%.0f did not rest)", tu);
    else if (rget(&st.rs, st.rrows, i, "tipped") >= 0 && tn > 0)
      dr_doc_cell(d, "%.1f %% [%.1f, %.1f] of %.0f%s", 100 * rget(&st.rs, st.rrows, i, "tip_rate"),
                  100 * rget(&st.rs, st.rrows, i, "tip_lo"), 100 * rget(&st.rs, st.rrows, i, "tip_hi"), tn,
                  tu > 0 ? " (others did not rest)" : "");
    else if (rget(&st.rs, st.rrows, i, "tipped") >= 0)
      dr_doc_cell(d, "%.1f %% [%.1f, %.1f]", 100 * rget(&st.rs, st.rrows, i, "tip_rate"),
                  100 * rget(&st.rs, st.rrows, i, "tip_lo"), 100 * rget(&st.rs, st.rrows, i, "tip_hi"));
    else
      dr_doc_cell(d, "not in this file");
    dr_doc_cell(d, "%.1f / %.1f", rget(&st.rs, st.rrows, i, "arm_moment_p95"), rget(&st.rs, st.rrows, i, "arm_moment_max"));
    if (paired) {
      double gain = NAN, p = NAN;
      for (size_t j = 0; j < st.np; j++)
        if ((int)rget(&st.ps, st.prows, j, "design") == k)
          gain = rget(&st.ps, st.prows, j, "delta_rate"), p = rget(&st.ps, st.prows, j, "mcnemar_p");
      if (dev) dr_doc_cell(d, "%+.1f pp", 100 * gain), dr_doc_cell(d, "%.3g", p);
      else dr_doc_cell(d, " "), dr_doc_cell(d, " ");
    }
  }
  /* the best point: highest retention with the device on (or of the only device state) */
  int bdev = has_dev[1] ? 1 : 0;
  long best = -1, second = -1;
  for (size_t i = 0; i < st.nr; i++) {
    if ((int)rget(&st.rs, st.rrows, i, "device") != bdev) continue;
    double r = rget(&st.rs, st.rrows, i, "rate"), lo = rget(&st.rs, st.rrows, i, "wilson_lo");
    if (!isfinite(r)) continue;
    if (best < 0 || r > rget(&st.rs, st.rrows, (size_t)best, "rate") ||
        (r == rget(&st.rs, st.rrows, (size_t)best, "rate") && lo > rget(&st.rs, st.rrows, (size_t)best, "wilson_lo"))) {
      second = best;
      best = (long)i;
    } else if (second < 0 || r > rget(&st.rs, st.rrows, (size_t)second, "rate")) {
      second = (long)i;
    }
  }
  if (best >= 0) {
    int kb = (int)rget(&st.rs, st.rrows, (size_t)best, "design");
    double rb = rget(&st.rs, st.rrows, (size_t)best, "rate");
    if (second >= 0) {
      int ks = (int)rget(&st.rs, st.rrows, (size_t)second, "design");
      double diff, lo, hi;
      dr_newcombe_diff((int)rget(&st.rs, st.rrows, (size_t)second, "retained"), (int)rget(&st.rs, st.rrows, (size_t)second, "n"),
                       (int)rget(&st.rs, st.rrows, (size_t)best, "retained"), (int)rget(&st.rs, st.rrows, (size_t)best, "n"),
                       Z95, &diff, &lo, &hi);
      dr_doc_para(d, "Best design point (highest retention%s): %s, retained %.1f %% [%.1f, %.1f]. Margin over the "
                  "runner-up (%s, %.1f %%): %+.1f pp, 95 %% Newcombe interval [%+.1f, %+.1f] pp: %s.",
                  has_dev[1] ? " with the device on" : "", st.label[kb], 100 * rb,
                  100 * rget(&st.rs, st.rrows, (size_t)best, "wilson_lo"), 100 * rget(&st.rs, st.rrows, (size_t)best, "wilson_hi"),
                  st.label[ks], 100 * rget(&st.rs, st.rrows, (size_t)second, "rate"), 100 * diff, 100 * lo, 100 * hi,
                  lo > 0 ? "the best point is resolved from the runner-up"
                         : "not resolved from the runner-up at this trial count (the interval holds 0)");
    } else {
      dr_doc_para(d, "Best design point: %s, retained %.1f %% (the only point with data).", st.label[kb], 100 * rb);
    }
  }
  if (st.nvars > 2) {
    dr_doc_para(d, "Maps are drawn over one or two design variables; this study has %d, see the table.", st.nvars);
  } else {
    for (int dev = 0; dev < 2; dev++) {
      if (!has_dev[dev]) continue;
      const char *dn = has_dev[0] && has_dev[1] ? (dev ? "on" : "off") : NULL;
      if (study_map(&st, o, d, 0, dev, dn) || (has_tip && study_map(&st, o, d, 1, dev, dn)) ||
          study_map(&st, o, d, 2, dev, dn))
        break;
    }
    if (!o->failed && paired) study_map(&st, o, d, 3, 1, NULL);
  }
  free_study(&st);
  return o->failed ? -1 : 0;
}
