/* bench_fig.c: the scaling figures and CSV of `droprig bench --figures DIR` (bench_fig.h). */
#define _POSIX_C_SOURCE 200809L
#include "bench_fig.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "plot.h"

#define NCOUNT 6 /* the union of the two campaign-size series' trial counts */
static const double count_cat[NCOUNT] = {10, 100, 1000, 10000, 20000, 100000};
static const char *const count_names[NCOUNT] = {"10", "100", "1,000", "10,000", "20,000", "100,000"};

/* series of n points (x, y) onto the categories: y where x is a category, NAN elsewhere */
static void on_counts(const double *x, const double *y, int n, double out[NCOUNT]) {
  for (int c = 0; c < NCOUNT; c++) {
    out[c] = NAN;
    for (int i = 0; i < n; i++)
      if (x[i] == count_cat[c]) out[c] = y[i];
  }
}

static dr_rc points(const char *dir, const char *name, const char *title, const char *xl, const char *yl,
                   const dr_plot_series *s, size_t ns, char *err, size_t errlen) {
  char png[4096];
  snprintf(png, sizeof png, "%s/%s", dir, name);
  dr_plot_def d = dr_default_plot_def();
  d.title = title;
  d.xlabel = xl;
  d.ylabel = yl;
  d.ymin = 0;
  return dr_plot_scatter(png, &d, s, ns, err, errlen); /* a few measured points: markers, no line between */
}

static dr_rc bars(const char *dir, const char *name, const char *title, const char *yl, int log_y,
                  const dr_plot_series *s, size_t ns, char *err, size_t errlen) {
  char png[4096];
  snprintf(png, sizeof png, "%s/%s", dir, name);
  dr_plot_def d = dr_default_plot_def();
  d.title = title;
  d.xlabel = "trials in the campaign";
  d.ylabel = yl;
  d.log_y = log_y;
  if (!log_y) d.ymin = 0;
  d.categories = count_names;
  d.ncat = NCOUNT;
  return dr_plot_bars(png, &d, s, ns, err, errlen);
}

static void csv_rows(FILE *f, const char *measure, const double *x, const char *xu, const double *v, const char *vu,
                     int n) {
  for (int i = 0; i < n; i++)
    if (isfinite(x[i]) && isfinite(v[i])) fprintf(f, "%s,%.17g,%s,%.17g,%s\n", measure, x[i], xu, v[i], vu);
}

/* the unit of the member that a points to */
static const char *unit_of(const dr_bench_data *d, const double *a) {
#define UNIT_A(name, n, unit, x, doc) \
  if (a == d->name) return unit;
  DR_BENCH_ARRAYS(UNIT_A)
#undef UNIT_A
  return "-";
}

static dr_rc write_csv(const dr_bench_data *d, const char *dir, char *err, size_t errlen) {
  char dst[4096], tmp[4200];
  snprintf(dst, sizeof dst, "%s/bench.csv", dir);
  snprintf(tmp, sizeof tmp, "%s/.bench.csv.tmp", dir);
  FILE *f = fopen(tmp, "w");
  if (!f) {
    snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
    return DR_FAIL;
  }
  fprintf(f, "measure,x,x_unit,value,unit\n");
  /* a row per point of every measured series (campaign.h's list; the x axes themselves are
     the x column), then the single numbers against x = 1 */
#define ROWS_A(name, n, unit, x, doc) \
  if (d->name != d->x) csv_rows(f, #name, d->x, unit_of(d, d->x), d->name, unit, n);
#define ROWS_S(name, unit, doc) csv_rows(f, #name, &one, "-", &d->name, unit, 1);
  const double one = 1;
  DR_BENCH_ARRAYS(ROWS_A)
  DR_BENCH_SCALARS(ROWS_S)
#undef ROWS_A
#undef ROWS_S
  int bad = ferror(f);
  if (fclose(f) != 0) bad = 1;
  if (bad || rename(tmp, dst) != 0) {
    snprintf(err, errlen, "%s: cannot write: %s", dst, strerror(errno));
    remove(tmp);
    return DR_FAIL;
  }
  return DR_OK;
}

dr_rc dr_bench_figures(const dr_bench_data *d, const char *dir, char *err, size_t errlen) {
  dr_plot_series s[2];
  memset(s, 0, sizeof s);
  s[0] = (dr_plot_series){"CPU per trial", d->height, d->height_ms, DR_BENCH_NHEIGHT, NULL, NULL, 0};
  dr_rc rc = points(dir, "bench_height.png", "Cost per trial against release height (freefall-15m, ends at rest)",
                   "release height (m)", "ms CPU per trial", s, 1, err, errlen);
  if (rc != DR_OK) return rc;
  s[0] = (dr_plot_series){"CPU per trial", d->after, d->after_ms, DR_BENCH_NAFTER, NULL, NULL, 0};
  rc = points(dir, "bench_after_contact.png", "Cost per trial against sim.after_contact (freefall-15m)",
             "sim.after_contact (s; a trial ends earlier at rest)", "ms CPU per trial", s, 1, err, errlen);
  if (rc != DR_OK) return rc;
  double pm[NCOUNT], sm[NCOUNT], pr[NCOUNT], sr[NCOUNT];
  on_counts(d->paper_trials, d->paper_ms, DR_BENCH_NPAPER, pm);
  on_counts(d->short_trials, d->short_ms, DR_BENCH_NSHORT, sm);
  on_counts(d->paper_trials, d->paper_rss_mb, DR_BENCH_NPAPER, pr);
  on_counts(d->short_trials, d->short_rss_mb, DR_BENCH_NSHORT, sr);
  s[0] = (dr_plot_series){"paper-table3 trials (15/25 m)", NULL, pm, NCOUNT, NULL, NULL, 0};
  s[1] = (dr_plot_series){"short trials (0.3 m, 0.05 s after contact)", NULL, sm, NCOUNT, NULL, NULL, 1};
  rc = bars(dir, "bench_trial_count.png", "Wall time per trial against campaign size (2 threads)",
            "ms wall per trial", 1, s, 2, err, errlen);
  if (rc != DR_OK) return rc;
  s[0].y = pr;
  s[1].y = sr;
  rc = bars(dir, "bench_memory.png", "Peak resident memory against campaign size", "MB", 0, s, 2, err, errlen);
  if (rc != DR_OK) return rc;
  return write_csv(d, dir, err, errlen);
}
