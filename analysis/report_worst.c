/* report_worst.c: section 3.5, the worst cases over time, and 3.6, the exceedance curves.
 *
 * The worst trial by peak ground force, by arm root moment and by tilt at impact are re-run
 * from the stored scenario: once as `droprig replay` does (its /trials row packed again and
 * compared with the stored one byte for byte), once with an observer that records every
 * physics step after first contact: the ground impulse per part class and the velocity change
 * of the system CoM and of the battery, every sub-step (the ones cut at located touchdowns
 * included). Over loads.force_window, with the stored peaks' own sliding window (src/loads.h:
 * windows starting and ending on every step boundary, a step taken in part), these give the
 * force per class against time over the impact, the peaks (which must be the stored ones: the
 * report says where they are not, and where the recording run's result is not the trial's)
 * and the acceleration pulse of the CoM and the battery (peak g, and its duration: the time
 * above half the peak).
 * The exceedance curves P(load > x) over the ok trials show each class's peak force with the
 * gear leg's gear.fail_force, and the arm root moment with loads.allowable_arm_moment. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "h5log.h"
#include "plot.h"
#include "report_sec.h"
#include "stats.h"
#include "trial.h"

/* one recorded physics (sub-)step: start time since first contact, length, impulse per class
   (N s), velocity change of the CoM and of the battery (m/s) */
typedef struct wstep {
  double t, h;
  double J[DR_NCLASS][3];
  double dv[2][3];
} wstep;

typedef struct wlog {
  wstep *s;
  size_t n, cap;
  int oom;
  double prev[2][3]; /* velocities after the previous step */
  int have_prev;
} wlog;

/* called after the step's loads (src/sim.c), before the clock advances: s->t is the step's
   start. The steps recorded are the ones src/loads.c pushes into its window: from the first
   contact's step to the end of loads.impact_window, the cut sub-steps of located touchdowns
   included */
static void on_substep(void *user, const dr_model *m, const dr_state *s, double h) {
  wlog *w = user;
  if (s->contact_seen && h > 0 && s->t - s->t_first <= m->spec.loads_impact_window && !w->oom) {
    if (w->n == w->cap) {
      size_t cap = w->cap ? 2 * w->cap : 4096;
      wstep *p = realloc(w->s, cap * sizeof *p);
      if (!p) w->oom = 1;
      else w->s = p, w->cap = cap;
    }
    if (!w->oom) {
      wstep *e = &w->s[w->n++];
      e->t = s->t - s->t_first;
      e->h = h;
      memcpy(e->J, s->step_J, sizeof e->J);
      for (int k = 0; k < 2; k++)
        for (int a = 0; a < 3; a++) e->dv[k][a] = w->have_prev ? s->vel_load[k][a] - w->prev[k][a] : 0.0;
    }
  }
  memcpy(w->prev, s->vel_load, sizeof w->prev);
  w->have_prev = 1;
}

/* the channels: the classes' impulses (N s), then the CoM's and the battery's velocity change (m/s) */
enum { W_COM = DR_NCLASS, W_BAT, W_NCH };
static const double *wchan(const wstep *e, int ch) { return ch < DR_NCLASS ? e->J[ch] : e->dv[ch - W_COM]; }

/* the sum over a window as src/loads.c forms it: steps newest first from `from` steps before
   step `now` on (0: step now itself) until span seconds are covered, the last one in part, the
   first one by first_fraction of it; at most DR_WIN_CAP steps back (the length of loads.c's ring) */
static void wsum(const wlog *w, size_t now, size_t from, double span, double first_fraction, double out[W_NCH][3]) {
  memset(out, 0, sizeof(double) * W_NCH * 3);
  double left = span;
  size_t have = now + 1 < DR_WIN_CAP ? now + 1 : DR_WIN_CAP;
  for (size_t i = from; i < have && left > 0; i++) {
    const wstep *e = &w->s[now - i];
    double hh = i == from ? e->h * first_fraction : e->h;
    double f = (i == from ? first_fraction : 1.0) * (hh <= left ? 1.0 : left / hh);
    for (int c = 0; c < W_NCH; c++) {
      const double *x = wchan(e, c);
      for (int a = 0; a < 3; a++) out[c][a] += f * x[a];
    }
    left -= fmin(hh, left);
  }
}

static double wnorm(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* the force over the window W ending at each recorded step's end, out[i][ch] = |sum| / W (N; in g
   for the CoM and the battery), and the peaks over every window with an edge on a step
   boundary, peak[ch], the sliding-window definition of the stored loads_<class>_peak_force and
   peak_accel_g (src/loads.h): for a step's impulse spread evenly over it the largest window
   starts or ends on a boundary, and with the located touchdowns' cut sub-steps the boundaries
   are not a grid of W / h, so a window takes a step in part */
static void windowed(const wlog *w, double W, double g, double *out, double peak[W_NCH]) {
  double S[W_NCH][3];
  for (int c = 0; c < W_NCH; c++) peak[c] = 0;
  for (size_t i = 0; i < w->n; i++) {
    wsum(w, i, 0, W, 1.0, S); /* the window ending now (zero force before the first contact) */
    for (int c = 0; c < W_NCH; c++) {
      double v = wnorm(S[c]) / W;
      out[i * W_NCH + (size_t)c] = v;
      peak[c] = fmax(peak[c], v);
    }
    /* windows starting at an older boundary and ending inside this step: the boundary at the
       start of step i - j lies D before now, D = the sum of h over steps i - j .. i */
    const wstep *e = &w->s[i];
    size_t have = i + 1 < DR_WIN_CAP ? i + 1 : DR_WIN_CAP;
    double D = 0;
    for (size_t j = 0; j < have; j++) {
      D += w->s[i - j].h;
      if (j == 0) continue;
      if (D - e->h >= W) break;
      if (D < W) continue;
      double frac = (W - (D - e->h)) / e->h;
      wsum(w, i, 1, D - e->h, 1.0, S);
      for (int c = 0; c < W_NCH; c++) {
        const double *x = wchan(e, c);
        for (int a = 0; a < 3; a++) S[c][a] += frac * x[a];
        peak[c] = fmax(peak[c], wnorm(S[c]) / W);
      }
    }
  }
  for (size_t i = 0; i < w->n; i++)
    for (int c = W_COM; c < W_NCH; c++) out[i * W_NCH + (size_t)c] = g > 0 ? out[i * W_NCH + (size_t)c] / g : NAN;
  for (int c = W_COM; c < W_NCH; c++) peak[c] = g > 0 ? peak[c] / g : NAN;
}

/* the time channel ch stays at or above half its peak (s), from the windows ending at each step */
static double pulse(const wlog *w, const double *v, int ch, double peak) {
  double dur = 0;
  for (size_t i = 0; i < w->n; i++)
    if (peak > 0 && v[i * W_NCH + (size_t)ch] >= 0.5 * peak) dur += w->s[i].h;
  return dur;
}

/* the first result field in which the recording run's result differs from the trial's, bit
   for bit ("" when none) */
static void compare_results(const dr_result *a, const dr_result *b, char *diff, size_t len) {
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  diff[0] = '\0';
  for (int i = 0; i < nf && !diff[0]; i++)
    for (int c = 0; c < f[i].count && !diff[0]; c++) {
      double x = dr_result_get(a, &f[i], c), y = dr_result_get(b, &f[i], c);
      if (memcmp(&x, &y, sizeof x) != 0) snprintf(diff, len, "%s", f[i].path);
    }
}

/* the stored row of trial index in rows (NULL: none) */
static const char *stored_row(const dr_schema *s, const void *rows, size_t n, int index) {
  for (size_t i = 0; i < n; i++)
    if (*dr_row_i32(s, (void *)rows, i, 0) == index) return (const char *)rows + i * s->row_size;
  return NULL;
}

/* compares the replayed row with the stored one column by column; "" when equal, else the
   first column that differs */
static void compare_rows(const dr_schema *fs, const char *stored, const dr_schema *cs, const char *row, char *diff,
                         size_t len) {
  diff[0] = '\0';
  for (int i = 0; i < fs->ncols && !diff[0]; i++) {
    const dr_col *a = &fs->cols[i];
    int j = dr_schema_find(cs, a->name);
    if (j < 0) continue;
    const dr_col *b = &cs->cols[j];
    size_t wdt = (size_t)a->count * (a->type == DR_COL_F64 ? sizeof(double) : sizeof(int));
    if (a->type != b->type || a->count != b->count || memcmp(stored + a->offset, row + b->offset, wdt) != 0)
      snprintf(diff, len, "%s", a->name);
  }
}

typedef struct worst {
  const char *by;   /* what it is the worst by */
  long row;         /* report row */
  int index;        /* trial index */
} worst;

static long worst_row(const dr_rcampaign *c, int kind) {
  long best = -1;
  double bv = 0;
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0) continue;
    double v = kind == 0   ? dr_rpeak_total(c, i, NULL)
               : kind == 1 ? (c->tr.c[DR_RC_ARM_MOMENT] ? c->tr.c[DR_RC_ARM_MOMENT][i] : NAN)
                           : (c->tr.c[DR_RC_TILT] ? c->tr.c[DR_RC_TILT][i] : NAN);
    if (isfinite(v) && v > bv) bv = v, best = (long)i;
  }
  return best;
}

/* the two figures of one re-run trial; 0 ok, -1 failed (o->failed) */
static int worst_figures(dr_doc *d, const dr_rcampaign *c, dr_rout *o, const wlog *w, const double *v, int k,
                         const worst *ws, double W) {
  /* x range: to the last step with a total force above 1 % of its peak, and a fifth more */
  double fpk = 0, tend = 0;
  for (size_t i = 0; i < w->n; i++) {
    double tot = 0;
    for (int cl = 0; cl < DR_NCLASS; cl++) tot += v[i * W_NCH + (size_t)cl];
    fpk = fmax(fpk, tot);
  }
  for (size_t i = 0; i < w->n; i++) {
    double tot = 0;
    for (int cl = 0; cl < DR_NCLASS; cl++) tot += v[i * W_NCH + (size_t)cl];
    if (tot > 0.01 * fpk) tend = w->s[i].t;
  }
  tend = fmax(1.2 * tend, 5 * W);
  size_t m = 0;
  while (m < w->n && w->s[m].t <= tend) m++;
  double *x = malloc((m ? m : 1) * sizeof *x), *y = malloc((m ? m : 1) * W_NCH * sizeof *y);
  if (!x || !y) {
    free(x), free(y);
    snprintf(o->err, sizeof o->err, "%.900s: out of memory", o->dir);
    o->failed = 1;
    return -1;
  }
  for (size_t i = 0; i < m; i++) {
    x[i] = 1000.0 * w->s[i].t;
    for (int ch = 0; ch < W_NCH; ch++) y[(size_t)ch * m + i] = v[i * W_NCH + (size_t)ch];
  }
  dr_plot_series s[DR_NCLASS];
  size_t ns = 0;
  for (int cl = 0; cl < DR_NCLASS; cl++) {
    double pk = 0;
    for (size_t i = 0; i < m; i++) pk = fmax(pk, y[(size_t)cl * m + i]);
    if (pk <= 0) continue;
    memset(&s[ns], 0, sizeof s[ns]);
    s[ns].label = dr_class_names[cl];
    s[ns].x = x;
    s[ns].y = y + (size_t)cl * m;
    s[ns].n = m;
    s[ns].color = -1; /* the series index: the first drawn is palette colour 0 */
    ns++;
  }
  char name[2][64], title[2][160], cap[2][256];
  snprintf(name[0], sizeof name[0], "worst_%d_force.png", k);
  snprintf(name[1], sizeof name[1], "worst_%d_accel.png", k);
  snprintf(title[0], sizeof title[0], "Ground force per part class, trial %d (worst by %s)", ws->index, ws->by);
  snprintf(title[1], sizeof title[1], "CoM and battery acceleration, trial %d (worst by %s)", ws->index, ws->by);
  snprintf(cap[0], sizeof cap[0],
           "Trial %d: ground force of each part class over loads.force_window (%g ms) against the time since first "
           "contact.", ws->index, 1000 * W);
  snprintf(cap[1], sizeof cap[1],
           "Trial %d: acceleration of the system CoM and of the battery (velocity change over loads.force_window, in "
           "g; 1 g in free fall) against the time since first contact.", ws->index);
  int rc = 0;
  dr_plot_def dd = dr_default_plot_def();
  dd.width = DR_REPORT_FIG_W;
  dd.height = DR_REPORT_FIG_H;
  dd.title = title[0];
  dd.xlabel = "time since first contact (ms)";
  dd.ylabel = "force (N)";
  dd.ymin = 0;
  if (ns && dr_rfig_write(o, name[0], DR_RFIG_LINES, &dd, s, ns) == 0) dr_doc_image(d, name[0], cap[0]);
  else if (o->failed) rc = -1;
  else dr_doc_para(d, "Trial %d: no ground force after first contact.", ws->index);
  if (rc == 0) {
    dr_plot_series a[2];
    memset(a, 0, sizeof a);
    a[0].label = "system CoM";
    a[0].x = x, a[0].y = y + (size_t)W_COM * m, a[0].n = m, a[0].color = 0;
    a[1].label = "battery";
    a[1].x = x, a[1].y = y + (size_t)W_BAT * m, a[1].n = m, a[1].color = 1;
    dd.title = title[1];
    dd.ylabel = "acceleration (g)";
    if (dr_rfig_write(o, name[1], DR_RFIG_LINES, &dd, a, 2) == 0) dr_doc_image(d, name[1], cap[1]);
    else rc = -1;
  }
  free(x), free(y);
  (void)c;
  return rc;
}

/* P(value > x) over the ok trials: sorted values in x, the exceedance in y (n - i) / n */
static size_t exceedance(const dr_rcampaign *c, int rc, double *x, double *y) {
  size_t n = dr_rgather(c, rc, -1, x);
  dr_rstat_of(x, n); /* sorts in place */
  for (size_t i = 0; i < n; i++) y[i] = (double)(n - i) / (double)n;
  return n;
}

static void sec_exceedance(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  dr_doc_heading(d, 3, "3.6 Exceedance of the loads");
  size_t n = c->tr.n ? c->tr.n : 1;
  double *x = malloc((DR_NPART + 1) * n * sizeof *x), *y = malloc((DR_NPART + 1) * n * sizeof *y);
  if (!x || !y) {
    free(x), free(y);
    snprintf(o->err, sizeof o->err, "%.900s: out of memory", o->dir);
    o->failed = 1;
    return;
  }
  dr_plot_series s[DR_NPART + 1];
  char lab[DR_NPART + 1][64];
  size_t ns = 0, nmin = 0;
  for (int p = 0; p < DR_NPART; p++) {
    if (!c->tr.c[DR_RC_PEAK_HUB + p] || !dr_rsec_any_load(c, DR_RC_PEAK_HUB + p)) continue;
    size_t m = exceedance(c, DR_RC_PEAK_HUB + p, x + ns * n, y + ns * n);
    if (!m) continue;
    memset(&s[ns], 0, sizeof s[ns]);
    snprintf(lab[ns], sizeof lab[ns], "%s", dr_report_part_names[p]);
    s[ns].label = lab[ns], s[ns].x = x + ns * n, s[ns].y = y + ns * n, s[ns].n = m, s[ns].color = -1;
    nmin = nmin && nmin < m ? nmin : m;
    ns++;
  }
  /* the gear leg's allowable is per leg: the largest leg of each trial beside its line */
  double fail = dr_rconfig_num(c->config_resolved, "gear.fail_force");
  int legs = c->tr.c[DR_RC_LEG0_PEAK] && (c->tr.c[DR_RC_GEAR_MODEL] || c->gear_model_cfg == 1) && isfinite(fail) && fail > 0;
  if (legs) {
    size_t m = 0;
    for (size_t i = 0; i < c->tr.n; i++) {
      if (c->grp[i] < 0) continue;
      double v = NAN;
      for (int k = 0; k < 4; k++) {
        double e = c->tr.c[DR_RC_LEG0_PEAK + k] ? c->tr.c[DR_RC_LEG0_PEAK + k][i] : NAN;
        if (isfinite(e) && !(e <= v)) v = e;
      }
      if (isfinite(v)) x[ns * n + m++] = v;
    }
    dr_rstat_of(x + ns * n, m);
    for (size_t i = 0; i < m; i++) y[ns * n + i] = (double)(m - i) / (double)m;
    if (m) {
      memset(&s[ns], 0, sizeof s[ns]);
      s[ns].label = "gear leg (largest of 4)", s[ns].x = x + ns * n, s[ns].y = y + ns * n, s[ns].n = m;
      s[ns].color = 7;
      nmin = nmin && nmin < m ? nmin : m;
      ns++;
    }
  }
  size_t nmax = 0;
  for (size_t k = 0; k < ns; k++) nmax = s[k].n > nmax ? s[k].n : nmax;
  char fl[64];
  snprintf(fl, sizeof fl, "gear.fail_force %g N (one leg)", fail);
  dr_refline ref = {1, fail, fl, 3};
  dr_plot_def dd = dr_default_plot_def();
  dd.width = DR_REPORT_FIG_W;
  dd.height = DR_REPORT_FIG_H;
  dd.title = "Exceedance of the peak ground force per part class";
  dd.xlabel = "peak force x (N)";
  dd.ylabel = "P(peak force > x)";
  dd.log_y = 1;
  dd.ymin = nmax ? 0.5 / (double)nmax : 0.01;
  dd.ymax = 1.0;
  if (legs) dd.refs = &ref, dd.nrefs = 1;
  if (ns && dr_rfig_write(o, "exceed_force.png", DR_RFIG_LINES, &dd, s, ns) == 0)
    dr_doc_image(d, "exceed_force.png",
                 "Share of the ok trials whose peak force of a class exceeds x (log scale; the last point is the largest "
                 "trial, 1/n); dashed: the gear leg's breaking force.");
  else if (!o->failed) dr_doc_para(d, "Exceedance of the peak force: no load in any class.");
  if (!o->failed && c->tr.c[DR_RC_ARM_MOMENT] && dr_rsec_any_load(c, DR_RC_ARM_MOMENT)) {
    size_t m = exceedance(c, DR_RC_ARM_MOMENT, x, y);
    dr_plot_series a;
    memset(&a, 0, sizeof a);
    a.label = "largest arm root moment";
    a.x = x, a.y = y, a.n = m, a.color = 0;
    char al[64];
    snprintf(al, sizeof al, "allowable %g N m", c->allow_arm_moment);
    dr_refline ra = {1, c->allow_arm_moment, al, 3};
    dd.title = "Exceedance of the arm root bending moment";
    dd.xlabel = "moment x (N m)";
    dd.ylabel = "P(moment > x)";
    dd.ymin = m ? 0.5 / (double)m : 0.01;
    dd.refs = isfinite(c->allow_arm_moment) ? &ra : NULL;
    dd.nrefs = isfinite(c->allow_arm_moment);
    long over = 0;
    for (size_t i = 0; i < m; i++) over += x[i] > c->allow_arm_moment;
    if (m && dr_rfig_write(o, "exceed_arm_moment.png", DR_RFIG_LINES, &dd, &a, 1) == 0) {
      dr_doc_image(d, "exceed_arm_moment.png",
                   "Share of the ok trials whose largest arm root moment exceeds x; dashed: loads.allowable_arm_moment.");
      if (isfinite(c->allow_arm_moment))
        dr_doc_para(d, "P(arm root moment > allowable %g N m) = %ld of %zu ok trials.", c->allow_arm_moment, over, m);
    }
  }
  free(x), free(y);
}

void dr_rsec_worst(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  dr_doc_heading(d, 3, "3.5 Worst cases over time");
  static const char *const by[3] = {"peak force", "arm root moment", "tilt at impact"};
  worst ws[3];
  int nw = 0;
  for (int k = 0; k < 3; k++) {
    long r = worst_row(c, k);
    if (r < 0) continue;
    int dup = 0;
    for (int j = 0; j < nw; j++) dup |= ws[j].row == r;
    if (dup) continue;
    ws[nw].by = by[k], ws[nw].row = r, ws[nw].index = (int)c->tr.c[DR_RC_INDEX][r];
    nw++;
  }
  char err[2048] = "";
  dr_campaign *camp = NULL;
  dr_schema *fs = malloc(sizeof *fs);
  void *rows = NULL, *row = NULL;
  size_t nrows = 0;
  dr_model *model = malloc(sizeof *model);
  wlog w[3];
  double *v[3] = {NULL, NULL, NULL}, W = 0;
  int ok[3] = {0, 0, 0};
  memset(w, 0, sizeof w);
  if (nw == 0) {
    dr_doc_para(d, "No trial with a load or a tilt to re-run.");
  } else if (!fs || !model) {
    snprintf(o->err, sizeof o->err, "%.900s: out of memory", o->dir);
    o->failed = 1;
  } else if (dr_campaign_load_stored(c->path, &camp, err, sizeof err) != 0 ||
             dr_h5_read_trials(c->path, fs, &rows, &nrows, err, sizeof err) != 0 ||
             !(row = malloc(camp->schema.row_size))) {
    dr_doc_para(d, "The worst trials cannot be re-run from this file: %s.", err[0] ? err : "out of memory");
  } else {
    dr_doc_para(d, "The worst trial by peak force, by arm root moment and by tilt at impact, re-run from the scenario "
                "stored in this file (`droprig replay %s --trial I`; the replayed /trials row is compared with the "
                "stored one byte for byte), with every physics step after first contact recorded: the ground force "
                "of each part class and the acceleration of the system CoM and of the battery, both over "
                "`loads.force_window` as the stored peaks are (the same windows: the peaks below are the stored "
                "ones). Pulse duration: the time the acceleration stays at "
                "or above half its peak.", c->name);
    const char *hdr[8] = {"worst by", "trial", "replay", "peak force (N)", "CoM peak (g)", "CoM pulse (ms)",
                          "battery peak (g)", "battery pulse (ms)"};
    dr_doc_table(d, 8, hdr, "lrlrrrrr");
    char notes[3][256];
    for (int k = 0; k < nw; k++) {
      dr_result res, r2;
      char diff[96] = "", e2[768] = "";
      notes[k][0] = '\0';
      const char *stored = stored_row(fs, rows, nrows, ws[k].index);
      dr_campaign_run_trial(camp, ws[k].index, row, &res, NULL, e2, sizeof e2);
      if (stored) compare_rows(fs, stored, &camp->schema, row, diff, sizeof diff);
      dr_spec sp;
      dr_observer obs = {&w[k], NULL, on_substep};
      int ran = dr_campaign_trial_spec(camp, ws[k].index, &sp, NULL, e2, sizeof e2) == 0 &&
                dr_model_build(&sp, model, e2, sizeof e2) == 0 &&
                dr_trial_run(model, camp->seed, (uint64_t)dr_campaign_local_index(camp, ws[k].index, NULL), &r2, &obs, e2,
                             sizeof e2) == 0 && !w[k].oom;
      if (ran) {
        W = model->spec.loads_force_window;
        v[k] = malloc((w[k].n ? w[k].n : 1) * W_NCH * sizeof *v[k]);
        ran = v[k] != NULL;
      }
      dr_doc_cell(d, "%s", ws[k].by);
      dr_doc_cell(d, "%d", ws[k].index);
      dr_doc_cell(d, "%s", !stored ? "no stored row" : diff[0] ? "differs" : "bit for bit");
      if (!ran) {
        snprintf(notes[k], sizeof notes[k], "Trial %d could not be re-run: %.200s.", ws[k].index,
                 w[k].oom || !e2[0] ? "out of memory" : e2);
        for (int q = 0; q < 5; q++) dr_doc_cell(d, "-");
        continue;
      }
      ok[k] = 1;
      double pk[W_NCH], pf = 0;
      windowed(&w[k], W, model->spec.sim_gravity, v[k], pk);
      double pc = pk[W_COM], pb = pk[W_BAT], dc = pulse(&w[k], v[k], W_COM, pc), db = pulse(&w[k], v[k], W_BAT, pb);
      for (int cl = 0; cl < DR_NCLASS; cl++) pf = fmax(pf, pk[cl]);
      char b[5][48];
      dr_doc_cell(d, "%s", dr_fmt_g(b[0], sizeof b[0], pf));
      dr_doc_cell(d, "%s", dr_fmt_g(b[1], sizeof b[1], pc));
      dr_doc_cell(d, "%s", dr_fmt_g(b[2], sizeof b[2], 1000 * dc));
      dr_doc_cell(d, "%s", dr_fmt_g(b[3], sizeof b[3], pb));
      dr_doc_cell(d, "%s", dr_fmt_g(b[4], sizeof b[4], 1000 * db));
      /* the recorded history must give the trial's own peaks: the same steps, the same windows */
#define DR_CLASS_PK_(pass, ID, nm, drag, cr, cg, cb, label) res.loads_##nm##_peak_force,
      const double spk[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_PK_, 0)};
#undef DR_CLASS_PK_
      int bad = -1;
      for (int cl = 0; cl < DR_NCLASS && bad < 0; cl++)
        if (isfinite(spk[cl]) && fabs(pk[cl] - spk[cl]) > 1e-9 * fmax(1.0, spk[cl])) bad = cl;
      char d2[96];
      compare_results(&res, &r2, d2, sizeof d2);
      if (diff[0])
        snprintf(notes[k], sizeof notes[k], "Trial %d: the replayed row differs from the stored one in `%s`.",
                 ws[k].index, diff);
      else if (d2[0])
        snprintf(notes[k], sizeof notes[k], "Trial %d: the recording run differs from the trial in `%s`.",
                 ws[k].index, d2);
      else if (isfinite(res.peak_accel_g) && fabs(pc - res.peak_accel_g) > 1e-9 * fmax(1.0, res.peak_accel_g))
        snprintf(notes[k], sizeof notes[k], "Trial %d: the recorded CoM peak %.9g g differs from the stored "
                 "`peak_accel_g` %.9g g.", ws[k].index, pc, res.peak_accel_g);
      else if (isfinite(res.peak_accel_g_battery) &&
               fabs(pb - res.peak_accel_g_battery) > 1e-9 * fmax(1.0, res.peak_accel_g_battery))
        snprintf(notes[k], sizeof notes[k], "Trial %d: the recorded battery peak %.9g g differs from the stored "
                 "`peak_accel_g_battery` %.9g g.", ws[k].index, pb, res.peak_accel_g_battery);
      else if (bad >= 0)
        snprintf(notes[k], sizeof notes[k], "Trial %d: the recorded %s peak %.9g N differs from the stored "
                 "`loads_%s_peak_force` %.9g N.", ws[k].index, dr_class_names[bad], pk[bad], dr_class_names[bad], spk[bad]);
    }
    for (int k = 0; k < nw; k++)
      if (notes[k][0]) dr_doc_para(d, "%s", notes[k]);
    for (int k = 0; k < nw && !o->failed; k++)
      if (ok[k]) worst_figures(d, c, o, &w[k], v[k], k, &ws[k], W);
  }
  if (!o->failed) sec_exceedance(d, c, o);
  for (int k = 0; k < 3; k++) free(v[k]), free(w[k].s);
  free(row);
  free(rows);
  free(fs);
  free(model);
  if (camp) dr_campaign_free(camp);
}
