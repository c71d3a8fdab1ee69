/* report_fig.c: the report's figures (PNG via plot.h), each written to a temporary name
 * in the report folder and renamed into place. Trial-based figures use ok trials only,
 * pooled over release heights, grouped device off / on. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_impl.h"

void dr_rout_path(const dr_rout *o, const char *name, char *buf, size_t len) {
  snprintf(buf, len, "%s/%s", o->dir, name);
}

void dr_rout_tmp_path(const dr_rout *o, const char *name, char *buf, size_t len) {
  snprintf(buf, len, "%s/.%s.tmp", o->dir, name);
}

int dr_rout_record(dr_rout *o, const char *name) {
  char tmp[4096], dst[4096];
  dr_rout_tmp_path(o, name, tmp, sizeof tmp);
  dr_rout_path(o, name, dst, sizeof dst);
  if (rename(tmp, dst) != 0) {
    snprintf(o->err, sizeof o->err, "%.900s: cannot rename into place: %s", dst, strerror(errno));
    remove(tmp);
    o->failed = 1;
    return -1;
  }
  if (o->nfiles == o->cap) {
    size_t cap = o->cap ? 2 * o->cap : 16;
    char **f = realloc(o->files, cap * sizeof *f);
    if (!f) goto oom;
    o->files = f;
    o->cap = cap;
  }
  if (!(o->files[o->nfiles] = dr_strdup(name))) goto oom;
  o->nfiles++;
  if (o->log) fprintf(o->log, "wrote %s\n", dst);
  return 0;
oom:
  snprintf(o->err, sizeof o->err, "%.900s: out of memory", dst);
  o->failed = 1;
  return -1;
}

void dr_rout_free(dr_rout *o) {
  for (size_t i = 0; i < o->nfiles; i++) free(o->files[i]);
  free(o->files);
  o->files = NULL;
  o->nfiles = o->cap = 0;
}

static dr_plot_def fig_def(const char *title, const char *xlabel, const char *ylabel) {
  dr_plot_def d = dr_default_plot_def();
  d.width = DR_REPORT_FIG_W;
  d.height = DR_REPORT_FIG_H;
  d.title = title;
  d.xlabel = xlabel;
  d.ylabel = ylabel;
  return d;
}

static dr_rc plot_kind(const char *path, dr_rfig_kind kind, const dr_plot_def *def, const void *series, size_t ns,
                       char *err, size_t errlen) {
  switch (kind) {
  case DR_RFIG_LINES: return dr_plot_lines(path, def, series, ns, err, errlen);
  case DR_RFIG_SCATTER: return dr_plot_scatter(path, def, series, ns, err, errlen);
  case DR_RFIG_BARS: return dr_plot_bars(path, def, series, ns, err, errlen);
  case DR_RFIG_HIST: return dr_plot_hist(path, def, series, ns, 0, err, errlen);
  case DR_RFIG_BOX: return dr_plot_box(path, def, series, ns, err, errlen);
  }
  return DR_FAIL;
}

static void csv_num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, ",%.17g", v);
  else fputs(",nan", f);
}

static void csv_text(FILE *f, const char *t) {
  fputc('"', f);
  for (; t && *t; t++) {
    if (*t == '"') fputc('"', f);
    fputc(*t, f);
  }
  fputc('"', f);
}

/* the data behind a figure, as dr_rfig_write documents */
static int figure_csv(const char *path, dr_rfig_kind kind, const dr_plot_def *def, const void *series, size_t ns) {
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f, "# %s; x: %s; y: %s\n", def->title ? def->title : "", def->xlabel ? def->xlabel : "-",
          def->ylabel ? def->ylabel : "-");
  char lab[64];
  if (kind == DR_RFIG_BOX) {
    const dr_box_group *g = series;
    fputs("group,category,value\n", f);
    for (size_t k = 0; k < ns; k++)
      for (size_t i = 0; i < def->ncat; i++)
        for (size_t j = 0; g[k].n && j < g[k].n[i]; j++) {
          snprintf(lab, sizeof lab, "group %zu", k);
          csv_text(f, g[k].label && g[k].label[0] ? g[k].label : lab);
          fputc(',', f);
          csv_text(f, def->categories ? def->categories[i] : "");
          csv_num(f, g[k].values[i][j]);
          fputc('\n', f);
        }
  } else {
    const dr_plot_series *s = series;
    int band = 0;
    for (size_t k = 0; k < ns; k++) band |= s[k].ylo || s[k].yhi;
    fputs(kind == DR_RFIG_HIST ? "series,value\n" : kind == DR_RFIG_BARS ? "series,category,y,ylo,yhi\n"
          : band ? "series,x,y,ylo,yhi\n" : "series,x,y\n", f);
    for (size_t k = 0; k < ns; k++)
      for (size_t i = 0; i < s[k].n; i++) {
        snprintf(lab, sizeof lab, "series %zu", k);
        csv_text(f, s[k].label && s[k].label[0] ? s[k].label : lab);
        if (kind == DR_RFIG_HIST) {
          csv_num(f, s[k].x[i]);
        } else if (kind == DR_RFIG_BARS) {
          fputc(',', f);
          csv_text(f, def->categories && i < def->ncat ? def->categories[i] : "");
          csv_num(f, s[k].y[i]);
          csv_num(f, s[k].ylo ? s[k].ylo[i] : NAN);
          csv_num(f, s[k].yhi ? s[k].yhi[i] : NAN);
        } else {
          csv_num(f, s[k].x ? s[k].x[i] : (double)i);
          csv_num(f, s[k].y[i]);
          if (band) {
            csv_num(f, s[k].ylo ? s[k].ylo[i] : NAN);
            csv_num(f, s[k].yhi ? s[k].yhi[i] : NAN);
          }
        }
        fputc('\n', f);
      }
  }
  int bad = ferror(f);
  return fclose(f) != 0 || bad ? -1 : 0;
}

/* name with its ".png" replaced by ext (".svg") */
static void sibling(const char *name, const char *ext, char *buf, size_t len) {
  size_t n = strlen(name);
  if (n > 4 && !strcmp(name + n - 4, ".png")) n -= 4;
  snprintf(buf, len, "%.*s%s", (int)n, name, ext);
}

int dr_rfig_write(dr_rout *o, const char *name, dr_rfig_kind kind, const dr_plot_def *def, const void *series,
                  size_t ns) {
  char tmp[4096], perr[1024] = "";
  dr_rout_tmp_path(o, name, tmp, sizeof tmp);
  if (plot_kind(tmp, kind, def, series, ns, perr, sizeof perr) != 0) {
    remove(tmp);
    snprintf(o->err, sizeof o->err, "%s", perr);
    o->failed = 1;
    return -1;
  }
  if (dr_rout_record(o, name) != 0) return -1;
  if (o->vector != DR_PLOT_SVG && o->vector != DR_PLOT_PDF) return 0;
  char vname[512], cname[512];
  sibling(name, o->vector == DR_PLOT_SVG ? ".svg" : ".pdf", vname, sizeof vname);
  sibling(name, ".csv", cname, sizeof cname);
  dr_plot_def vd = *def;
  vd.format = o->vector;
  dr_rout_tmp_path(o, vname, tmp, sizeof tmp);
  if (plot_kind(tmp, kind, &vd, series, ns, perr, sizeof perr) != 0) {
    remove(tmp);
    snprintf(o->err, sizeof o->err, "%s", perr);
    o->failed = 1;
    return -1;
  }
  if (dr_rout_record(o, vname) != 0) return -1;
  dr_rout_tmp_path(o, cname, tmp, sizeof tmp);
  if (figure_csv(tmp, kind, def, series, ns) != 0) {
    remove(tmp);
    snprintf(o->err, sizeof o->err, "%.900s: cannot write the figure data", tmp);
    o->failed = 1;
    return -1;
  }
  return dr_rout_record(o, cname);
}

static double *alloc_n(const dr_rcampaign *c) { return malloc((c->tr.n ? c->tr.n : 1) * sizeof(double)); }

static int oom(dr_rout *o, const char *name) {
  snprintf(o->err, sizeof o->err, "%.900s/%.60s: out of memory", o->dir, name);
  o->failed = 1;
  return -1;
}

static int ngroups(const dr_rcampaign *c) { return c->grouped ? 2 : 1; }

/* the (x, y) points of a scatter figure per group: trial i goes to its group (all to group 0
 * when the campaign is not grouped), in trial order; trials outside every group and points
 * that are not finite are left out */
typedef struct fig_xy {
  double *x[2], *y[2];
  size_t n[2];
} fig_xy;

static int xy_alloc(const dr_rcampaign *c, fig_xy *p) {
  for (int g = 0; g < 2; g++) {
    p->x[g] = alloc_n(c);
    p->y[g] = alloc_n(c);
    p->n[g] = 0;
  }
  return p->x[0] && p->x[1] && p->y[0] && p->y[1] ? 0 : -1;
}

static void xy_add(const dr_rcampaign *c, fig_xy *p, size_t i, double xv, double yv) {
  int g = c->grp[i];
  if (g < 0 || !isfinite(xv) || !isfinite(yv)) return;
  if (!c->grouped) g = 0;
  p->x[g][p->n[g]] = xv;
  p->y[g][p->n[g]] = yv;
  p->n[g]++;
}

static void xy_free(fig_xy *p) {
  for (int g = 0; g < 2; g++) {
    free(p->x[g]);
    free(p->y[g]);
  }
}

/* ------------------------------------------------------------ retention */

int dr_fig_retention(const dr_rcampaign *c, dr_rout *o, const char *name) {
  /* from the height classes (c->cell), so a continuous design shows its quantile bins
   * and every class is drawn (no cap) */
  int nh = c->hb.n ? c->hb.n : 1, ng = ngroups(c);
  long tot = 0;
  for (int k = 0; k < nh; k++)
    for (int g = 0; g < ng; g++) tot += c->cell[k][g].n;
  if (tot == 0 || !c->tr.c[DR_RC_RETAINED]) return 1;
  double y[2][DR_HBIN_MAX], lo[2][DR_HBIN_MAX], hi[2][DR_HBIN_MAX];
  char labels[2][96];
  const char *cats[DR_HBIN_MAX];
  dr_plot_series s[2];
  for (int k = 0; k < nh; k++) cats[k] = c->hb.n ? c->hb.label[k] : "all";
  for (int g = 0; g < ng; g++) {
    long n = 0;
    for (int k = 0; k < nh; k++) {
      const dr_hcell *e = &c->cell[k][g];
      n += e->n;
      y[g][k] = e->n ? 100.0 * (double)e->retained / (double)e->n : NAN;
      lo[g][k] = e->n ? 100.0 * e->ret_lo : NAN;
      hi[g][k] = e->n ? 100.0 * e->ret_hi : NAN;
    }
    snprintf(labels[g], sizeof labels[g], "%s (n = %ld)", c->glabel[g], n);
    memset(&s[g], 0, sizeof s[g]);
    s[g].label = n ? labels[g] : NULL;
    s[g].y = y[g];
    s[g].ylo = lo[g];
    s[g].yhi = hi[g];
    s[g].n = (size_t)nh;
    s[g].color = g;
  }
  dr_plot_def d = fig_def("Stability retention per release height (Wilson 95% CI)",
                          c->hb.continuous ? "release height (quantile bins)" : "release height",
                          "retention (% of trials)");
  d.categories = cats;
  d.ncat = (size_t)nh;
  d.ymin = 0.0;
  d.ymax = 100.0;
  int rc = dr_rfig_write(o, name, DR_RFIG_BARS, &d, s, (size_t)ng);
  return rc;
}

/* ------------------------------------------------------------ loads */

int dr_fig_loads_box(const dr_rcampaign *c, dr_rout *o, const char *name, int peak) {
  int base = peak ? DR_RC_PEAK_HUB : DR_RC_IMP_HUB;
  int any = 0;
  for (int p = 0; p < DR_NPART; p++) any |= c->tr.c[base + p] != NULL;
  if (!any) return 1;
  double *vals[2][DR_NPART] = {{NULL}};
  size_t cnt[2][DR_NPART] = {{0}};
  const double *cv[2][DR_NPART];
  int ng = ngroups(c), rc = -1;
  char labels[2][96];
  for (int g = 0; g < ng; g++)
    for (int p = 0; p < DR_NPART; p++) {
      if (!(vals[g][p] = alloc_n(c))) goto done;
      cnt[g][p] = dr_rgather(c, base + p, c->grouped ? g : -1, vals[g][p]);
      cv[g][p] = vals[g][p];
    }
  /* a class without any load in any trial is named so, not drawn as a flat box at 0 */
  char catbuf[DR_NPART][48];
  const char *cats[DR_NPART];
  for (int p = 0; p < DR_NPART; p++) {
    int loaded = 0;
    for (int g = 0; g < ng; g++)
      for (size_t i = 0; i < cnt[g][p]; i++) loaded |= vals[g][p][i] != 0.0;
    snprintf(catbuf[p], sizeof catbuf[p], loaded ? "%s" : "%s: no load", dr_report_part_names[p]);
    cats[p] = catbuf[p];
    if (!loaded)
      for (int g = 0; g < ng; g++) cnt[g][p] = 0;
  }
  dr_box_group grp[2];
  for (int g = 0; g < ng; g++) {
    snprintf(labels[g], sizeof labels[g], "%s", c->glabel[g]);
    grp[g].label = c->gcount[g] ? labels[g] : NULL; /* no empty group in the legend */
    grp[g].values = cv[g];
    grp[g].n = cnt[g];
    grp[g].color = g;
  }
  dr_plot_def d = fig_def(peak ? "Peak ground force per part class" : "Ground impulse per part class",
                          "part class (box p25-p75, line p50, whiskers p5-p95)",
                          peak ? "peak force (N)" : "impulse (N s)");
  d.categories = cats;
  d.ncat = DR_NPART;
  int prc = dr_rfig_write(o, name, DR_RFIG_BOX, &d, grp, (size_t)ng);
  rc = prc;
done:
  for (int g = 0; g < 2; g++)
    for (int p = 0; p < DR_NPART; p++) free(vals[g][p]);
  return rc == -1 && !o->failed ? oom(o, name) : rc;
}

/* ------------------------------------------------------------ histograms */

int dr_fig_hist(const dr_rcampaign *c, dr_rout *o, const char *name, int rcol, const char *title,
                const char *xlabel, double xmin, double xmax) {
  return dr_fig_hist_ref(c, o, name, rcol, title, xlabel, xmin, xmax, NULL);
}

int dr_fig_hist_ref(const dr_rcampaign *c, dr_rout *o, const char *name, int rcol, const char *title,
                    const char *xlabel, double xmin, double xmax, const dr_refline *ref) {
  if (!c->tr.c[rcol]) return 1;
  double *v[2] = {alloc_n(c), alloc_n(c)};
  if (!v[0] || !v[1]) {
    free(v[0]);
    free(v[1]);
    return oom(o, name);
  }
  int ng = ngroups(c);
  dr_plot_series s[2];
  char labels[2][96];
  for (int g = 0; g < ng; g++) {
    memset(&s[g], 0, sizeof s[g]);
    s[g].n = dr_rgather(c, rcol, c->grouped ? g : -1, v[g]);
    snprintf(labels[g], sizeof labels[g], "%s (n = %zu)", c->glabel[g], s[g].n);
    s[g].label = s[g].n ? labels[g] : NULL; /* no "(n = 0)" entry */
    s[g].x = v[g];
    s[g].color = g;
  }
  dr_plot_def d = fig_def(title, xlabel, "trials");
  d.xmin = xmin;
  d.xmax = xmax;
  if (ref) {
    d.refs = ref;
    d.nrefs = 1;
  }
  int rc = dr_rfig_write(o, name, DR_RFIG_HIST, &d, s, (size_t)ng);
  free(v[0]);
  free(v[1]);
  return rc;
}

/* ------------------------------------------------------------ orientation */

int dr_fig_orientation(const dr_rcampaign *c, dr_rout *o, const char *name) {
  if (c->orientation.nrows == 0) return 1;
  static const char *const cats[DR_NORIENT] = {"upright", "side", "inverted", "none"};
  static const int order[DR_NORIENT] = {1, 2, 3, 0}; /* orientation codes in display order */
  long counts[2][DR_NORIENT];
  double y[2][DR_NORIENT];
  char labels[2][96];
  dr_plot_series s[2];
  int ng = 0, dev[2];
  for (int g = 0; g < 2; g++) {
    long tot = dr_rpooled_orientation(c, g, counts[ng]);
    if (tot <= 0) continue;
    for (int k = 0; k < DR_NORIENT; k++) y[ng][k] = 100.0 * (double)counts[ng][order[k]] / (double)tot;
    snprintf(labels[ng], sizeof labels[ng], "%s (n = %ld)", c->glabel[g], tot);
    dev[ng] = g;
    ng++;
  }
  if (ng == 0) return 1;
  int show_none = 0;
  for (int g = 0; g < ng; g++) show_none |= counts[g][0] > 0;
  for (int g = 0; g < ng; g++) {
    memset(&s[g], 0, sizeof s[g]);
    s[g].label = labels[g];
    s[g].y = y[g];
    s[g].n = show_none ? DR_NORIENT : DR_NORIENT - 1;
    s[g].color = dev[g];
  }
  dr_plot_def d = fig_def("Orientation at first contact", "orientation class", "share of trials (%)");
  d.categories = cats;
  d.ncat = show_none ? DR_NORIENT : DR_NORIENT - 1;
  d.ymin = 0.0;
  d.ymax = 100.0;
  int rc = dr_rfig_write(o, name, DR_RFIG_BARS, &d, s, (size_t)ng);
  return rc;
}

/* ------------------------------------------------------------ time series */

static int ts_chan(const dr_h5_timeseries *ts, const char *name) {
  for (int k = 0; k < ts->nchan; k++)
    if (ts->names && ts->names[k] && !strcmp(ts->names[k], name)) return k;
  return -1;
}

static void sample_title(const dr_rcampaign *c, const dr_rsample *s, const char *what, char *buf,
                         size_t len) {
  char mode[48] = "";
  if (s->mode >= 0 && s->mode < 4) snprintf(mode, sizeof mode, ", %s", dr_report_mode_names[s->mode]);
  char h[32] = "";
  if (isfinite(s->height)) snprintf(h, sizeof h, ", %g m", s->height);
  (void)c;
  snprintf(buf, len, "Trial %d (device %s%s%s): %s", s->index, s->device ? "on" : "off", mode, h, what);
}

/* columns of a time series as separate arrays (scaled) */
static double *ts_column(const dr_h5_timeseries *ts, int ch, double scale) {
  double *v = malloc((size_t)(ts->nsamples > 0 ? ts->nsamples : 1) * sizeof *v);
  if (!v) return NULL;
  for (int i = 0; i < ts->nsamples; i++) v[i] = ts->data[(size_t)i * (size_t)ts->nchan + (size_t)ch] * scale;
  return v;
}

/* the trial's time of first contact since release (fall_time), NAN when unknown */
static double contact_time(const dr_rcampaign *c, int index) {
  if (!c->tr.c[DR_RC_FALL_TIME]) return NAN;
  for (size_t i = 0; i < c->tr.n; i++)
    if (c->tr.c[DR_RC_INDEX][i] == index) return c->tr.c[DR_RC_FALL_TIME][i];
  return NAN;
}

/* yaw (deg) wrapped to (-180, 180] made continuous: a jump over 180 deg is a wrap */
static void unwrap_deg(double *v, int n) {
  double off = 0.0, prev = NAN;
  for (int i = 0; i < n; i++) {
    if (!isfinite(v[i])) continue;
    double raw = v[i];
    if (isfinite(prev)) {
      double dv = raw - prev;
      if (dv > 180.0) off -= 360.0;
      else if (dv < -180.0) off += 360.0;
    }
    prev = raw;
    v[i] = raw + off;
  }
}

static int fig_ts(const dr_rcampaign *c, dr_rout *o, const char *name, int which, int stage) {
  const dr_rsample *smp = &c->sample[which];
  if (!smp->present) return 1;
  const dr_h5_timeseries *ts = &smp->ts;
  /* tilt (never wraps) and yaw unwrapped, instead of the wrapped Euler yaw */
  static const char *const att[4] = {"roll", "pitch", "tilt", "yaw"};
  static const char *const att_label[4] = {"roll", "pitch", "tilt", "yaw (unwrapped)"};
  static const char *const stg[4] = {"stage_x", "stage_y", "stage_cmd_x", "stage_cmd_y"};
  static const char *const stg_label[4] = {"x", "y", "x command", "y command"};
  const char *const *chn = stage ? stg : att;
  const char *const *lab = stage ? stg_label : att_label;
  int nch = 4;
  int ct = ts_chan(ts, "t");
  if (ct < 0) return 1;
  double *cols[5] = {NULL};
  dr_plot_series s[4];
  size_t ns = 0;
  int rc = -1;
  double amax = 0.0; /* largest |value| drawn */
  if (!(cols[4] = ts_column(ts, ct, 1.0))) goto done;
  int mm = 0; /* stage shown in mm when stored in m */
  for (int k = 0; k < nch; k++) {
    int ch = ts_chan(ts, chn[k]);
    if (ch < 0) continue;
    double scale = 1.0;
    if (stage) {
      const char *u = ts->units && ts->units[ch] ? ts->units[ch] : "";
      if (!strcmp(u, "m") || !u[0]) {
        scale = 1000.0;
        mm = 1;
      } else if (!strcmp(u, "mm")) {
        mm = 1;
      }
    }
    if (!(cols[k] = ts_column(ts, ch, scale))) goto done;
    if (!stage && k == 3) unwrap_deg(cols[k], ts->nsamples);
    for (int i = 0; i < ts->nsamples; i++)
      if (isfinite(cols[k][i])) amax = fmax(amax, fabs(cols[k][i]));
    memset(&s[ns], 0, sizeof s[ns]);
    s[ns].label = lab[k];
    s[ns].x = cols[4];
    s[ns].y = cols[k];
    s[ns].n = (size_t)ts->nsamples;
    s[ns].color = k;
    ns++;
  }
  if (ns == 0) {
    rc = 1;
    goto done;
  }
  char title[192], what[96];
  if (stage && mm && amax < 0.5)
    snprintf(what, sizeof what, "stage position (largest |value| %.3g mm)", amax);
  else
    snprintf(what, sizeof what, "%s", stage ? "stage position" : "attitude");
  sample_title(c, smp, what, title, sizeof title);
  dr_plot_def d = fig_def(title, "time since release (s)",
                          stage ? (mm ? "stage position (mm)" : "stage position") : "angle (deg)");
  if (stage && mm && amax < 0.5) { /* a wobble of microns is not blown up to full scale */
    d.ymin = -1.0;
    d.ymax = 1.0;
  }
  dr_refline ref = {1, contact_time(c, smp->index), "first contact", -1};
  d.refs = &ref;
  d.nrefs = 1;
  int prc = dr_rfig_write(o, name, DR_RFIG_LINES, &d, s, ns);
  rc = prc;
done:
  for (int k = 0; k < 5; k++) free(cols[k]);
  return rc == -1 && !o->failed ? oom(o, name) : rc;
}

int dr_fig_attitude(const dr_rcampaign *c, dr_rout *o, const char *name, int which) {
  return fig_ts(c, o, name, which, 0);
}

int dr_fig_stage(const dr_rcampaign *c, dr_rout *o, const char *name, int which) {
  return fig_ts(c, o, name, which, 1);
}

/* ------------------------------------------------------------ scatter */

int dr_fig_scatter(const dr_rcampaign *c, dr_rout *o, const char *name, size_t max_points) {
  if (!c->tr.c[DR_RC_TILT] || !dr_rarmset_present(c)) return 1;
  fig_xy p;
  int rc;
  if (xy_alloc(c, &p) != 0) {
    rc = oom(o, name);
    goto done;
  }
  int ng = ngroups(c);
  for (size_t i = 0; i < c->tr.n; i++) xy_add(c, &p, i, c->tr.c[DR_RC_TILT][i], dr_rarmset_impulse(c, i));
  dr_plot_series s[2];
  char labels[2][96];
  for (int g = 0; g < ng; g++) {
    size_t total = p.n[g], n = total;
    if (max_points > 0 && n > max_points) { /* every k-th point, deterministic */
      size_t m = 0;
      for (size_t i = 0; i < max_points; i++) {
        size_t j = (size_t)((double)i * (double)n / (double)max_points);
        p.x[g][m] = p.x[g][j];
        p.y[g][m] = p.y[g][j];
        m++;
      }
      n = m;
    }
    memset(&s[g], 0, sizeof s[g]);
    if (n < total) snprintf(labels[g], sizeof labels[g], "%s (%zu of %zu shown)", c->glabel[g], n, total);
    else snprintf(labels[g], sizeof labels[g], "%s (n = %zu)", c->glabel[g], n);
    s[g].label = n ? labels[g] : NULL;
    s[g].x = p.x[g];
    s[g].y = p.y[g];
    s[g].n = n;
    s[g].color = g;
  }
  dr_plot_def d = fig_def("Tilt at impact vs arm load", "tilt at first contact (deg)",
                          "arm set impulse: arm + motor + prop (N s)");
  int prc = dr_rfig_write(o, name, DR_RFIG_SCATTER, &d, s, (size_t)ng);
  rc = prc;
done:
  xy_free(&p);
  return rc;
}

/* one scatter series per group: points (x, y)[g][0..n[g]), labelled with the group and its count
 * (no legend entry for an empty group) */
static void group_series(const dr_rcampaign *c, int ng, const fig_xy *p, dr_plot_series s[2], char labels[2][96]) {
  for (int g = 0; g < ng; g++) {
    memset(&s[g], 0, sizeof s[g]);
    snprintf(labels[g], sizeof labels[g], "%s (n = %zu)", c->glabel[g], p->n[g]);
    s[g].label = p->n[g] ? labels[g] : NULL;
    s[g].x = p->x[g];
    s[g].y = p->y[g];
    s[g].n = p->n[g];
    s[g].color = g;
  }
}

/* ------------------------------------------------------------ loads against impact speed */

int dr_fig_loads_speed(const dr_rcampaign *c, dr_rout *o, const char *name, int arm) {
  int xrc = c->tr.c[DR_RC_IMPACT_SPEED] ? DR_RC_IMPACT_SPEED : DR_RC_HEIGHT;
  if (!c->tr.c[xrc] || (arm && !c->tr.c[DR_RC_ARM_MOMENT])) return 1;
  fig_xy p;
  int rc;
  if (xy_alloc(c, &p) != 0) {
    rc = oom(o, name);
    goto done;
  }
  int ng = ngroups(c);
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0) continue; /* before dr_rpeak_total: trials outside every group cost nothing */
    xy_add(c, &p, i, c->tr.c[xrc][i], arm ? c->tr.c[DR_RC_ARM_MOMENT][i] : dr_rpeak_total(c, i, NULL));
  }
  dr_plot_series s[2];
  char labels[2][96];
  group_series(c, ng, &p, s, labels);
  dr_plot_def d = fig_def(arm ? "Arm root bending moment against impact speed"
                              : "Peak ground force (largest part class) against impact speed",
                          xrc == DR_RC_IMPACT_SPEED ? "impact speed (m/s)" : "release height (m)",
                          arm ? "largest arm root moment (N m)" : "peak force (N)");
  char lab[64];
  snprintf(lab, sizeof lab, "allowable %.3g N m", c->allow_arm_moment);
  dr_refline ref = {0, c->allow_arm_moment, lab, 3};
  if (arm && isfinite(c->allow_arm_moment)) {
    d.refs = &ref;
    d.nrefs = 1;
    d.ymin = 0.0;
  }
  int prc = dr_rfig_write(o, name, DR_RFIG_SCATTER, &d, s, (size_t)ng);
  rc = prc;
done:
  xy_free(&p);
  return rc;
}

/* ------------------------------------------------------------ final tilt */

int dr_fig_final_tilt(const dr_rcampaign *c, dr_rout *o, const char *name) {
  if (!c->tr.c[DR_RC_FINAL_TILT] || !c->tr.c[DR_RC_TILT]) return 1;
  fig_xy p;
  int rc;
  if (xy_alloc(c, &p) != 0) {
    rc = oom(o, name);
    goto done;
  }
  int ng = ngroups(c);
  for (size_t i = 0; i < c->tr.n; i++) xy_add(c, &p, i, c->tr.c[DR_RC_TILT][i], c->tr.c[DR_RC_FINAL_TILT][i]);
  dr_plot_series s[2];
  char labels[2][96];
  group_series(c, ng, &p, s, labels);
  dr_plot_def d = fig_def("Tilt at rest against tilt at first contact", "tilt at first contact (deg)",
                          "final tilt (deg)");
  d.ymin = 0.0;
  d.xmin = 0.0;
  char lab[64];
  snprintf(lab, sizeof lab, "upright limit %.3g deg", c->upright_tilt);
  dr_refline ref = {0, c->upright_tilt, lab, 3};
  if (isfinite(c->upright_tilt)) {
    d.refs = &ref;
    d.nrefs = 1;
  }
  int prc = dr_rfig_write(o, name, DR_RFIG_SCATTER, &d, s, (size_t)ng);
  rc = prc;
done:
  xy_free(&p);
  return rc;
}
