/* fit_trace.c: reading a measured drop trace (CSV) and a manifest of several drops. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit.h"

void dr_trace_free(dr_trace *tr) {
  free(tr->t);
  free(tr->y);
  free(tr->line);
  tr->t = tr->y = NULL;
  tr->line = NULL;
  tr->n = 0;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* median of v[0..n) (copied, v untouched) */
static double median(const double *v, int n) {
  if (n <= 0) return NAN;
  double *c = malloc((size_t)n * sizeof *c);
  if (!c) return NAN;
  memcpy(c, v, (size_t)n * sizeof *c);
  qsort(c, (size_t)n, sizeof *c, cmp_double);
  double m = n % 2 ? c[n / 2] : 0.5 * (c[n / 2 - 1] + c[n / 2]);
  free(c);
  return m;
}

/* splits a CSV line in place at commas; trims spaces and a trailing CR; returns the count */
static int split(char *s, char **f, int max) {
  int n = 0;
  for (;;) {
    while (*s == ' ' || *s == '\t') s++;
    char *e = s + strcspn(s, ",");
    int last = *e != ',';
    *e = '\0';
    char *t = e;
    while (t > s && (t[-1] == ' ' || t[-1] == '\t' || t[-1] == '\r' || t[-1] == '\n')) *--t = '\0';
    if (n < max) f[n] = s;
    n++;
    if (last) break;
    s = e + 1;
  }
  return n;
}

static int blank(const char *s) {
  for (; *s; s++)
    if (*s != ' ' && *s != '\t' && *s != '\r' && *s != '\n') return 0;
  return 1;
}

/* the impact: peak, baseline before it, onset where the signal first passes 10 % of the rise */
static dr_rc find_contact(dr_trace *tr, char *err, size_t errlen) {
  int ip = 0;
  for (int i = 1; i < tr->n; i++)
    if (tr->y[i] > tr->y[ip]) ip = i;
  tr->peak = tr->y[ip];
  if (ip < 2) {
    snprintf(err, errlen, "%s:%d: no contact in the trace: its largest value %g comes at the first samples "
             "(a trace must start before the impact)", tr->path, tr->line[ip], tr->peak);
    return DR_BAD_INPUT;
  }
  /* the baseline: samples well before the peak (the first half of the run-up) */
  int nb = ip / 2 > 1 ? ip / 2 : 1;
  tr->baseline = median(tr->y, nb);
  tr->noise = 0;
  if (nb >= 5) {
    double *d = malloc((size_t)nb * sizeof *d);
    if (!d) {
      snprintf(err, errlen, "%s: out of memory", tr->path);
      return DR_FAIL;
    }
    for (int i = 0; i < nb; i++) d[i] = fabs(tr->y[i] - tr->baseline);
    tr->noise = 1.4826 * median(d, nb);
    free(d);
  }
  double rise = tr->peak - tr->baseline;
  /* an impact is far above the noise and more than a token force (1 N) or acceleration (0.5 g) */
  double floor_abs = tr->kind == DR_TRACE_FORCE ? 1.0 : 0.5;
  if (!(rise > 8 * tr->noise) || !(rise > floor_abs)) {
    snprintf(err, errlen, "%s: no contact in the trace: the largest value %g (line %d) rises %g above the "
             "baseline %g, within its noise (sd %g) or below %g %s", tr->path, tr->peak, tr->line[ip], rise,
             tr->baseline, tr->noise, floor_abs, tr->kind == DR_TRACE_FORCE ? "N" : "g");
    return DR_BAD_INPUT;
  }
  double level = tr->baseline + 0.1 * rise;
  int i = 0;
  while (i < ip && tr->y[i] < level) i++;
  /* back to where the run-up leaves the baseline noise */
  double quiet = tr->baseline + fmax(3 * tr->noise, 0.02 * rise);
  while (i > 0 && tr->y[i - 1] > quiet) i--;
  tr->t_onset = i > 0 ? 0.5 * (tr->t[i - 1] + tr->t[i]) : tr->t[0];
  return DR_OK;
}

dr_rc dr_trace_read(const char *path, dr_trace *tr, char *err, size_t errlen) {
  memset(tr, 0, sizeof *tr);
  snprintf(tr->path, sizeof tr->path, "%s", path);
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "%s: cannot open the trace", path);
    return DR_BAD_INPUT;
  }
  char *buf = NULL;
  size_t cap = 0;
  int lineno = 0, ct = -1, cy = -1, ncol = 0, cap_n = 0;
  dr_rc rc = DR_OK;
  char *fld[256];
  while (rc == DR_OK && getline(&buf, &cap, f) >= 0) {
    lineno++;
    if (buf[0] == '#' || blank(buf)) continue;
    if (ncol == 0) { /* the header */
      ncol = split(buf, fld, 256);
      int nf = ncol < 256 ? ncol : 256, cf = -1, ca = -1;
      for (int i = 0; i < nf; i++) {
        if (!strcmp(fld[i], "t_s")) ct = i;
        else if (!strcmp(fld[i], "force_N")) cf = i;
        else if (!strcmp(fld[i], "accel_g")) ca = i;
      }
      if (ct < 0) {
        snprintf(err, errlen, "%s:%d: the header has no column 't_s' (time, s)", path, lineno);
        rc = DR_BAD_INPUT;
      } else if ((cf < 0) == (ca < 0)) {
        snprintf(err, errlen, "%s:%d: the header must have exactly one of 'force_N' (force plate) and 'accel_g' "
                 "(accelerometer), it has %s", path, lineno, cf < 0 ? "neither" : "both");
        rc = DR_BAD_INPUT;
      }
      tr->kind = cf >= 0 ? DR_TRACE_FORCE : DR_TRACE_ACCEL;
      cy = cf >= 0 ? cf : ca;
      continue;
    }
    int nf = split(buf, fld, 256);
    if (nf != ncol) {
      snprintf(err, errlen, "%s:%d: %d fields, the header has %d", path, lineno, nf, ncol);
      rc = DR_BAD_INPUT;
      break;
    }
    double v[2];
    int col[2] = {ct, cy};
    for (int k = 0; k < 2 && rc == DR_OK; k++) {
      char *end;
      v[k] = strtod(fld[col[k]], &end);
      if (end == fld[col[k]] || *end || !isfinite(v[k])) {
        snprintf(err, errlen, "%s:%d: column '%s': '%s' is not a finite number", path, lineno,
                 k ? (tr->kind == DR_TRACE_FORCE ? "force_N" : "accel_g") : "t_s", fld[col[k]]);
        rc = DR_BAD_INPUT;
      }
    }
    if (rc != DR_OK) break;
    if (tr->n > 0 && !(v[0] > tr->t[tr->n - 1])) {
      snprintf(err, errlen, "%s:%d: t_s %.9g does not increase (previous sample %.9g at line %d)", path, lineno,
               v[0], tr->t[tr->n - 1], tr->line[tr->n - 1]);
      rc = DR_BAD_INPUT;
      break;
    }
    if (tr->n == cap_n) {
      int nc = cap_n ? 2 * cap_n : 1024;
      double *t = realloc(tr->t, (size_t)nc * sizeof *t);
      if (t) tr->t = t;
      double *y = realloc(tr->y, (size_t)nc * sizeof *y);
      if (y) tr->y = y;
      int *l = realloc(tr->line, (size_t)nc * sizeof *l);
      if (l) tr->line = l;
      if (!t || !y || !l) {
        snprintf(err, errlen, "%s: out of memory", path);
        rc = DR_FAIL;
        break;
      }
      cap_n = nc;
    }
    tr->t[tr->n] = v[0];
    tr->y[tr->n] = v[1];
    tr->line[tr->n] = lineno;
    tr->n++;
  }
  free(buf);
  fclose(f);
  if (rc == DR_OK && ncol == 0) {
    snprintf(err, errlen, "%s: empty trace (no header line with t_s and force_N or accel_g)", path);
    rc = DR_BAD_INPUT;
  }
  if (rc == DR_OK && tr->n < 8) {
    snprintf(err, errlen, "%s:%d: %d samples; a trace needs at least 8", path, lineno, tr->n);
    rc = DR_BAD_INPUT;
  }
  if (rc == DR_OK) rc = find_contact(tr, err, errlen);
  if (rc != DR_OK) dr_trace_free(tr);
  return rc;
}

dr_rc dr_fit_read_manifest(const char *path, dr_fit_drop *drops, int *ndrops, int maxdrops, char *err,
                           size_t errlen) {
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "%s: cannot open the manifest", path);
    return DR_BAD_INPUT;
  }
  char dir[512];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash) slash[1] = '\0';
  else dir[0] = '\0';
  char *buf = NULL;
  size_t cap = 0;
  int lineno = 0, any = 0;
  dr_rc rc = DR_OK;
  while (rc == DR_OK && getline(&buf, &cap, f) >= 0) {
    lineno++;
    char *hash = strchr(buf, '#');
    if (hash) *hash = '\0';
    char *save = NULL, *tok = strtok_r(buf, " \t\r\n", &save);
    if (!tok) continue;
    any = 1;
    if (*ndrops >= maxdrops) {
      snprintf(err, errlen, "%s:%d: more than %d drops", path, lineno, maxdrops);
      rc = DR_BAD_INPUT;
      break;
    }
    dr_fit_drop *d = &drops[*ndrops];
    memset(d, 0, sizeof *d);
    char file[1024];
    snprintf(file, sizeof file, "%s%s", tok[0] == '/' ? "" : dir, tok);
    while ((tok = strtok_r(NULL, " \t\r\n", &save)) != NULL) {
      if (!strchr(tok, '=') || tok[0] == '=' || d->nsets >= DR_FIT_MAX_SETS || strlen(tok) >= sizeof d->sets[0]) {
        snprintf(err, errlen, "%s:%d: '%s': expected key=value after the trace file", path, lineno, tok);
        rc = DR_BAD_INPUT;
        break;
      }
      snprintf(d->sets[d->nsets++], sizeof d->sets[0], "%s", tok);
    }
    if (rc != DR_OK) break;
    char e2[1024];
    rc = dr_trace_read(file, &d->trace, e2, sizeof e2);
    if (rc != DR_OK) snprintf(err, errlen, "%s:%d: %s", path, lineno, e2);
    else (*ndrops)++;
  }
  free(buf);
  fclose(f);
  if (rc == DR_OK && !any) {
    snprintf(err, errlen, "%s: no drops (one line per drop: TRACE.csv [key=value ...])", path);
    rc = DR_BAD_INPUT;
  }
  return rc;
}
