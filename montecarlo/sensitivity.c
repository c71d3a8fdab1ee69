/* sensitivity.c: PRCC and Sobol indices, and their analysis of a campaign file (see
 * sensitivity.h). */
#include "sensitivity.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "json.h"
#include "outcomes.h"
#include "rng.h"
#include "stats.h"

/* ------------------------------------------------------------------ ranks */

typedef struct idx_val {
  double v;
  size_t i;
} idx_val;

static int cmp_iv(const void *a, const void *b) {
  const idx_val *x = a, *y = b;
  if (x->v < y->v) return -1;
  if (x->v > y->v) return 1;
  return (x->i > y->i) - (x->i < y->i);
}

/* 0 / -1 (out of memory) of the helpers as a dr_rc; a dr_rc passed through stays */
static dr_rc sens_rc(int rc) { return rc == 0 ? DR_OK : rc > 0 ? (dr_rc)rc : DR_FAIL; }

dr_rc dr_rank(const double *v, size_t n, double *rank) {
  idx_val *t = malloc((n ? n : 1) * sizeof *t);
  if (!t) return DR_FAIL;
  for (size_t i = 0; i < n; i++) t[i] = (idx_val){v[i], i};
  qsort(t, n, sizeof *t, cmp_iv);
  for (size_t a = 0; a < n;) {
    size_t b = a + 1;
    while (b < n && t[b].v == t[a].v) b++;
    double r = 0.5 * (double)(a + 1 + b); /* mean of ranks a+1 .. b */
    for (size_t k = a; k < b; k++) rank[t[k].i] = r;
    a = b;
  }
  free(t);
  return DR_OK;
}

/* ------------------------------------------------------------------ PRCC */

/* in-place Gauss-Jordan inverse of the q x q matrix a (partial pivoting); -1 if singular */
static int invert(double *a, double *inv, int q) {
  for (int i = 0; i < q; i++)
    for (int j = 0; j < q; j++) inv[i * q + j] = i == j;
  for (int c = 0; c < q; c++) {
    int piv = c;
    for (int r = c + 1; r < q; r++)
      if (fabs(a[r * q + c]) > fabs(a[piv * q + c])) piv = r;
    if (fabs(a[piv * q + c]) < 1e-12) return -1;
    if (piv != c)
      for (int j = 0; j < q; j++) {
        double t = a[c * q + j];
        a[c * q + j] = a[piv * q + j];
        a[piv * q + j] = t;
        t = inv[c * q + j];
        inv[c * q + j] = inv[piv * q + j];
        inv[piv * q + j] = t;
      }
    double d = a[c * q + c];
    for (int j = 0; j < q; j++) {
      a[c * q + j] /= d;
      inv[c * q + j] /= d;
    }
    for (int r = 0; r < q; r++) {
      if (r == c) continue;
      double f = a[r * q + c];
      if (f == 0) continue;
      for (int j = 0; j < q; j++) {
        a[r * q + j] -= f * a[c * q + j];
        inv[r * q + j] -= f * inv[c * q + j];
      }
    }
  }
  return 0;
}

/* PRCC of rows sel[0..n-1] of X/y (sel NULL: all rows in order) */
static int prcc_rows(const double *X, const double *y, size_t n, int p, const size_t *sel, double *out) {
  for (int j = 0; j < p; j++) out[j] = NAN;
  int q = 0, rc = 0;
  double *col = malloc((n ? n : 1) * sizeof *col);
  double *Z = malloc((size_t)(p + 1) * (n ? n : 1) * sizeof *Z); /* ranked columns, column-major */
  int *which = malloc((size_t)(p + 1) * sizeof *which);
  double *R = malloc((size_t)(p + 1) * (size_t)(p + 1) * sizeof *R);
  double *C = malloc((size_t)(p + 1) * (size_t)(p + 1) * sizeof *C);
  if (!col || !Z || !which || !R || !C) {
    rc = -1;
    goto done;
  }
  for (int j = 0; j <= p; j++) {
    for (size_t i = 0; i < n; i++) {
      size_t r = sel ? sel[i] : i;
      col[i] = j < p ? X[r * (size_t)p + (size_t)j] : y[r];
    }
    double *z = Z + (size_t)q * n;
    if (dr_rank(col, n, z) != 0) {
      rc = -1;
      goto done;
    }
    double m = 0, ss = 0;
    for (size_t i = 0; i < n; i++) m += z[i];
    m /= (double)n;
    for (size_t i = 0; i < n; i++) {
      z[i] -= m;
      ss += z[i] * z[i];
    }
    if (!(ss > 1e-12 * (double)n * (double)n)) {
      if (j == p) goto done; /* constant output: nothing to correlate */
      continue;
    }
    double s = 1.0 / sqrt(ss);
    for (size_t i = 0; i < n; i++) z[i] *= s;
    which[q++] = j;
  }
  if (q < 2 || n < (size_t)q + 2) goto done;
  for (int a = 0; a < q; a++)
    for (int b = a; b < q; b++) {
      double s = 0;
      const double *za = Z + (size_t)a * n, *zb = Z + (size_t)b * n;
      for (size_t i = 0; i < n; i++) s += za[i] * zb[i];
      R[a * q + b] = R[b * q + a] = s;
    }
  if (invert(R, C, q) != 0) goto done;
  int yq = q - 1;
  for (int a = 0; a < yq; a++) {
    double v = -C[a * q + yq] / sqrt(C[a * q + a] * C[yq * q + yq]);
    out[which[a]] = v > 1 ? 1 : v < -1 ? -1 : v;
  }
done:
  free(col);
  free(Z);
  free(which);
  free(R);
  free(C);
  return rc;
}

dr_rc dr_prcc(const double *X, size_t n, int p, const double *y, double *prcc) {
  return sens_rc(prcc_rows(X, y, n, p, NULL, prcc));
}

static int cmp_dbl(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* percentile interval of the finite values among v[0..n-1] (sorted in place) */
static void percentile(double *v, int n, double level, double *lo, double *hi) {
  int m = 0;
  for (int i = 0; i < n; i++)
    if (isfinite(v[i])) v[m++] = v[i];
  if (m == 0) {
    *lo = *hi = NAN;
    return;
  }
  qsort(v, (size_t)m, sizeof *v, cmp_dbl);
  *lo = dr_quantile_sorted(v, (size_t)m, 0.5 * (1 - level));
  *hi = dr_quantile_sorted(v, (size_t)m, 0.5 * (1 + level));
}

dr_rc dr_prcc_boot(const double *X, size_t n, int p, const double *y, int nboot, uint64_t seed, double level,
                   double *prcc, double *lo, double *hi) {
  if (prcc_rows(X, y, n, p, NULL, prcc) != 0) return DR_FAIL;
  size_t *sel = malloc((n ? n : 1) * sizeof *sel);
  double *bs = malloc((size_t)(nboot > 0 ? nboot : 1) * (size_t)(p ? p : 1) * sizeof *bs);
  double *one = malloc((size_t)(p ? p : 1) * sizeof *one);
  double *tmp = malloc((size_t)(nboot > 0 ? nboot : 1) * sizeof *tmp);
  int rc = 0;
  if (!sel || !bs || !one || !tmp) rc = -1;
  for (int b = 0; b < nboot && rc == 0; b++) {
    dr_rng r = dr_rng_make(seed, (uint64_t)b, DR_SENS_STREAM_BOOT);
    for (size_t i = 0; i < n; i++) sel[i] = (size_t)dr_rng_below(&r, n);
    if (prcc_rows(X, y, n, p, sel, one) != 0) rc = -1;
    for (int j = 0; j < p; j++) bs[(size_t)j * (size_t)nboot + (size_t)b] = one[j];
  }
  for (int j = 0; j < p && rc == 0; j++) {
    memcpy(tmp, bs + (size_t)j * (size_t)nboot, (size_t)nboot * sizeof *tmp);
    if (isfinite(prcc[j])) percentile(tmp, nboot, level, &lo[j], &hi[j]);
    else lo[j] = hi[j] = NAN;
  }
  free(sel);
  free(bs);
  free(one);
  free(tmp);
  return sens_rc(rc);
}

/* ------------------------------------------------------------------ Sobol */

/* indices from base rows rows[0..m-1] (each a complete, finite row) */
static void sobol_rows(const double *f, int d, const size_t *rows, size_t m, double *S1, double *ST) {
  size_t blk = (size_t)d + 2;
  double mean = 0, var = 0;
  for (size_t k = 0; k < m; k++) mean += f[rows[k] * blk] + f[rows[k] * blk + 1];
  mean /= 2.0 * (double)m;
  for (size_t k = 0; k < m; k++) {
    double a = f[rows[k] * blk] - mean, b = f[rows[k] * blk + 1] - mean;
    var += a * a + b * b;
  }
  var /= 2.0 * (double)m;
  for (int j = 0; j < d; j++) {
    double s1 = 0, st = 0;
    for (size_t k = 0; k < m; k++) {
      const double *r = f + rows[k] * blk;
      double fa = r[0], fb = r[1], fab = r[2 + j];
      s1 += fb * (fab - fa);
      st += (fa - fab) * (fa - fab);
    }
    S1[j] = m >= 2 && var > 0 ? s1 / (double)m / var : NAN;
    ST[j] = m >= 2 && var > 0 ? st / (2.0 * (double)m) / var : NAN;
  }
}

static size_t complete_rows(const double *f, size_t N, int d, size_t *rows) {
  size_t m = 0, blk = (size_t)d + 2;
  for (size_t i = 0; i < N; i++) {
    int ok = 1;
    for (size_t j = 0; j < blk && ok; j++) ok = isfinite(f[i * blk + j]);
    if (ok) rows[m++] = i;
  }
  return m;
}

dr_rc dr_sobol(const double *f, size_t N, int d, double *S1, double *ST, size_t *n_used) {
  return sens_rc(dr_sobol_boot(f, N, d, 0, 0, 0.95, S1, NULL, NULL, ST, NULL, NULL, n_used));
}

dr_rc dr_sobol_boot(const double *f, size_t N, int d, int nboot, uint64_t seed, double level, double *S1,
                    double *S1lo, double *S1hi, double *ST, double *STlo, double *SThi, size_t *n_used) {
  size_t *rows = malloc((N ? N : 1) * sizeof *rows), *sel = malloc((N ? N : 1) * sizeof *sel);
  double *s1 = malloc((size_t)(d ? d : 1) * sizeof *s1), *st = malloc((size_t)(d ? d : 1) * sizeof *st);
  double *b1 = malloc((size_t)(nboot > 0 ? nboot : 1) * (size_t)(d ? d : 1) * sizeof *b1);
  double *bt = malloc((size_t)(nboot > 0 ? nboot : 1) * (size_t)(d ? d : 1) * sizeof *bt);
  if (!rows || !sel || !s1 || !st || !b1 || !bt) {
    free(rows), free(sel), free(s1), free(st), free(b1), free(bt);
    return DR_FAIL;
  }
  size_t m = complete_rows(f, N, d, rows);
  if (n_used) *n_used = m;
  double *S1o = S1 ? S1 : s1, *STo = ST ? ST : st;
  if (m >= 2) sobol_rows(f, d, rows, m, S1o, STo);
  else
    for (int j = 0; j < d; j++) S1o[j] = STo[j] = NAN;
  for (int b = 0; b < nboot && m >= 2; b++) {
    dr_rng r = dr_rng_make(seed, (uint64_t)b, DR_SENS_STREAM_BOOT);
    for (size_t k = 0; k < m; k++) sel[k] = rows[dr_rng_below(&r, m)];
    sobol_rows(f, d, sel, m, s1, st);
    for (int j = 0; j < d; j++) {
      b1[(size_t)j * (size_t)nboot + (size_t)b] = s1[j];
      bt[(size_t)j * (size_t)nboot + (size_t)b] = st[j];
    }
  }
  for (int j = 0; j < d; j++) {
    double l1 = NAN, h1 = NAN, lt = NAN, ht = NAN;
    if (nboot > 0 && m >= 2) {
      percentile(b1 + (size_t)j * (size_t)nboot, nboot, level, &l1, &h1);
      percentile(bt + (size_t)j * (size_t)nboot, nboot, level, &lt, &ht);
    }
    if (S1lo) S1lo[j] = l1;
    if (S1hi) S1hi[j] = h1;
    if (STlo) STlo[j] = lt;
    if (SThi) SThi[j] = ht;
  }
  free(rows), free(sel), free(s1), free(st), free(b1), free(bt);
  return DR_OK;
}

/* ------------------------------------------------------------------ a campaign file */

/* outputs: every study outcome (outcomes.h) */
#define DR_OUT_NAME(col, binary) col,
#define DR_OUT_BINARY(col, binary) binary,
static const char *const out_cols[] = {DR_STUDY_OUTCOMES(DR_OUT_NAME)};
static const int out_binary[] = {DR_STUDY_OUTCOMES(DR_OUT_BINARY)};
#undef DR_OUT_NAME
#undef DR_OUT_BINARY
#define N_OUT_COLS (int)(sizeof out_cols / sizeof out_cols[0])
_Static_assert(N_OUT_COLS <= DR_SENS_MAX_OUT, "DR_SENS_MAX_OUT below the study outcomes of outcomes.h");

static double col_value(const dr_schema *s, const void *rows, size_t i, int col) {
  const dr_col *c = &s->cols[col];
  if (c->type == DR_COL_I32) return (double)*dr_row_i32(s, (void *)rows, i, col);
  const double *v = dr_row_f64(s, (void *)rows, i, col);
  double m = v[0];
  for (int k = 1; k < c->count; k++) m = v[k] > m || isnan(m) ? v[k] : m;
  return m;
}

/* output k's value of row i: a binary outcome that is undetermined (tipped_over of a trial
   that did not rest) is NaN, so it is left out like a missing value, never counted as 1 */
static double out_value(const dr_schema *s, const void *rows, size_t i, int col, const char *name, int binary) {
  double v = col_value(s, rows, i, col);
  if (!binary) return v;
  int b = dr_binary_of(name, v);
  return b < 0 ? NAN : b;
}

void dr_sens_free(dr_sens_result *r) {
  for (int g = 0; g < r->ngroups; g++) {
    dr_sens_group *G = &r->g[g];
    free(G->prcc), free(G->lo), free(G->hi), free(G->n_out);
    free(G->s1), free(G->s1lo), free(G->s1hi), free(G->st), free(G->stlo), free(G->sthi);
  }
  r->ngroups = 0;
}

dr_rc dr_sens_analyze(const char *path, int nboot, dr_sens_result *out, char *err, size_t errlen) {
  memset(out, 0, sizeof *out);
  snprintf(out->path, sizeof out->path, "%s", path);
  out->nboot = nboot;
  dr_campaign *c = NULL;
  double nd;
  char e2[256];
  if (dr_h5_read_attr_f64(path, "/", "n_designs", &nd, e2, sizeof e2) == 0) {
    snprintf(err, errlen, "%s: a design study (droprig sweep) file; sensitivity takes one campaign (run the "
             "campaign of one design point, or add the design key as a dispersion)", path);
    return DR_BAD_INPUT;
  }
  dr_rc lrc = dr_campaign_load_stored(path, &c, err, errlen);
  if (lrc != DR_OK) return lrc;
  dr_schema *s = malloc(sizeof *s);
  void *rows = NULL;
  size_t nrows = 0;
  int rc = -1;
  double *X = NULL, *y = NULL, *f = NULL;
  int *pcol = NULL;
  if (!s) {
    snprintf(err, errlen, "%s: out of memory", path);
    goto done;
  }
  dr_rc rrc = dr_h5_read_trials(path, s, &rows, &nrows, err, errlen);
  if (rrc != DR_OK) {
    rc = rrc;
    goto done;
  }
  out->sampling = c->sampling;
  out->seed = c->seed;
  int np = c->disp.ndims > DR_SENS_MAX_PARAM ? DR_SENS_MAX_PARAM : c->disp.ndims;
  pcol = malloc((size_t)(np ? np : 1) * sizeof *pcol);
  if (!pcol) goto oom;
  for (int d = 0; d < np; d++) {
    dr_disp_column(&c->disp, d, out->param[d], sizeof out->param[d], NULL);
    if ((pcol[d] = dr_schema_find(s, out->param[d])) < 0) {
      snprintf(err, errlen, "%s: /trials has no column %s of its dispersions", path, out->param[d]);
      goto done;
    }
  }
  out->nparam = np;
  if (np == 0) {
    snprintf(err, errlen, "%s: the campaign disperses nothing (no p_ columns): no sensitivity to compute", path);
    goto done;
  }
  int ocol[DR_SENS_MAX_OUT], obin[DR_SENS_MAX_OUT];
  for (int k = 0; k < N_OUT_COLS; k++) {
    int col = dr_schema_find(s, out_cols[k]);
    if (col < 0) continue;
    obin[out->nout] = out_binary[k];
    ocol[out->nout] = col;
    snprintf(out->out[out->nout++], sizeof out->out[0], "%s", out_cols[k]);
  }
  int cst = dr_schema_find(s, "status"), cdev = dr_schema_find(s, "device"), cdraw = dr_schema_find(s, "draw");
  if (cst < 0 || cdev < 0 || cdraw < 0 || out->nout == 0) {
    snprintf(err, errlen, "%s: /trials lacks status, device, draw or every output column", path);
    goto done;
  }
  int salt = c->sampling == DR_SAMPLING_SALTELLI, blk = dr_disp_saltelli_block(&c->disp);
  size_t nbase = salt ? (size_t)c->draws / (size_t)blk : 0;
  out->ngroups = c->paired ? 2 : 1;
  X = malloc((nrows ? nrows : 1) * (size_t)np * sizeof *X);
  y = malloc((nrows ? nrows : 1) * (size_t)out->nout * sizeof *y);
  f = salt ? malloc((size_t)c->draws * sizeof *f) : NULL;
  if (!X || !y || (salt && !f)) goto oom;
  for (int g = 0; g < out->ngroups; g++) {
    dr_sens_group *G = &out->g[g];
    G->device = c->paired ? g : -1;
    size_t L = (size_t)out->nout * (size_t)np;
    G->prcc = malloc(L * sizeof(double)), G->lo = malloc(L * sizeof(double)), G->hi = malloc(L * sizeof(double));
    G->n_out = calloc((size_t)out->nout, sizeof *G->n_out);
    if (!G->prcc || !G->lo || !G->hi || !G->n_out) goto oom;
    /* PRCC rows: ok trials of this half (saltelli: the independent A and B rows only) */
    size_t n = 0;
    for (size_t i = 0; i < nrows; i++) {
      if (*dr_row_i32(s, rows, i, cst) != 0) continue;
      if (c->paired && *dr_row_i32(s, rows, i, cdev) != g) continue;
      if (salt && *dr_row_i32(s, rows, i, cdraw) % blk > 1) continue;
      for (int d = 0; d < np; d++) X[n * (size_t)np + (size_t)d] = *dr_row_f64(s, rows, i, pcol[d]);
      for (int k = 0; k < out->nout; k++) y[(size_t)k * nrows + n] = out_value(s, rows, i, ocol[k], out->out[k], obin[k]);
      n++;
    }
    G->n = n;
    for (int k = 0; k < out->nout; k++) {
      /* per output: rows with a finite value */
      double *Xk = malloc((n ? n : 1) * (size_t)np * sizeof *Xk), *yk = malloc((n ? n : 1) * sizeof *yk);
      if (!Xk || !yk) {
        free(Xk), free(yk);
        goto oom;
      }
      size_t m = 0;
      for (size_t i = 0; i < n; i++) {
        double v = y[(size_t)k * nrows + i];
        if (!isfinite(v)) continue;
        memcpy(Xk + m * (size_t)np, X + i * (size_t)np, (size_t)np * sizeof *Xk);
        yk[m++] = v;
      }
      G->n_out[k] = m;
      int r2 = dr_prcc_boot(Xk, m, np, yk, nboot, c->seed, 0.95, G->prcc + (size_t)k * (size_t)np,
                            G->lo + (size_t)k * (size_t)np, G->hi + (size_t)k * (size_t)np);
      free(Xk), free(yk);
      if (r2 != 0) goto oom;
    }
    if (!salt) continue;
    G->s1 = malloc(L * sizeof(double)), G->s1lo = malloc(L * sizeof(double)), G->s1hi = malloc(L * sizeof(double));
    G->st = malloc(L * sizeof(double)), G->stlo = malloc(L * sizeof(double)), G->sthi = malloc(L * sizeof(double));
    if (!G->s1 || !G->s1lo || !G->s1hi || !G->st || !G->stlo || !G->sthi) goto oom;
    for (int k = 0; k < out->nout; k++) {
      for (int i = 0; i < c->draws; i++) f[i] = NAN;
      for (size_t i = 0; i < nrows; i++) {
        if (*dr_row_i32(s, rows, i, cst) != 0) continue;
        if (c->paired && *dr_row_i32(s, rows, i, cdev) != g) continue;
        int dw = *dr_row_i32(s, rows, i, cdraw);
        if (dw >= 0 && dw < c->draws) f[dw] = out_value(s, rows, i, ocol[k], out->out[k], obin[k]);
      }
      size_t o = (size_t)k * (size_t)np;
      if (dr_sobol_boot(f, nbase, np, nboot, c->seed, 0.95, G->s1 + o, G->s1lo + o, G->s1hi + o, G->st + o,
                        G->stlo + o, G->sthi + o, &G->n_base) != 0)
        goto oom;
    }
  }
  rc = 0;
  goto done;
oom:
  snprintf(err, errlen, "%s: out of memory", path);
done:
  if (rc != 0) dr_sens_free(out);
  free(pcol), free(X), free(y), free(f), free(rows), free(s);
  dr_campaign_free(c);
  return sens_rc(rc);
}

static const char *group_name(const dr_sens_group *g) {
  return g->device < 0 ? "all trials" : g->device ? "device on" : "device off";
}

void dr_sens_write_text(const dr_sens_result *r, FILE *f) {
  static const char *const samp[] = {"random", "lhs", "saltelli"};
  fprintf(f, "droprig sensitivity: %s (sampling %s, %d bootstrap resamples, 95 %% intervals)\n", r->path,
          samp[r->sampling], r->nboot);
  for (int g = 0; g < r->ngroups; g++) {
    const dr_sens_group *G = &r->g[g];
    for (int k = 0; k < r->nout; k++) {
      fprintf(f, "\n%s, %s: PRCC over %zu trials%s\n", r->out[k], group_name(G), G->n,
              G->s1 ? "; Sobol S1 / ST" : "");
      if (G->s1) fprintf(f, "  (Sobol over %zu complete base rows)\n", G->n_base);
      int any = 0;
      for (int j = 0; j < r->nparam; j++) any |= isfinite(G->prcc[(size_t)k * (size_t)r->nparam + (size_t)j]);
      if (!any && !G->s1) {
        fprintf(f, "  no PRCC: the output does not vary (or too few trials for %d inputs)\n", r->nparam);
        continue;
      }
      for (int j = 0; j < r->nparam; j++) {
        size_t o = (size_t)k * (size_t)r->nparam + (size_t)j;
        if (isfinite(G->prcc[o]))
          fprintf(f, "  %-32s %+7.3f [%+6.3f, %+6.3f]", r->param[j], G->prcc[o], G->lo[o], G->hi[o]);
        else
          fprintf(f, "  %-32s %7s  %15s", r->param[j], "n/a", "");
        if (G->s1 && isfinite(G->s1[o]))
          fprintf(f, "   S1 %6.3f [%6.3f, %6.3f]  ST %6.3f [%6.3f, %6.3f]", G->s1[o], G->s1lo[o], G->s1hi[o],
                  G->st[o], G->stlo[o], G->sthi[o]);
        else if (G->s1)
          fprintf(f, "   S1 n/a (the output does not vary)");
        fputc('\n', f);
      }
    }
  }
}

/* one JSON document through the shared writer (src/json.h: RFC 8259 escaping of the file name
 * and the parameter names, shortest round-trip numbers, null for what is not finite) */
void dr_sens_write_json(const dr_sens_result *r, FILE *f) {
  static const char *const samp[] = {"random", "lhs", "saltelli"};
  dr_json j;
  dr_json_init(&j, f);
  dr_json_spaced(&j); /* as before: ": " and ", " */
  dr_json_object(&j);
  dr_json_key(&j, "file");
  dr_json_string(&j, r->path);
  dr_json_key(&j, "sampling");
  dr_json_string(&j, samp[r->sampling]);
  dr_json_key(&j, "bootstrap");
  dr_json_int(&j, r->nboot);
  dr_json_key(&j, "level");
  dr_json_number(&j, 0.95);
  dr_json_key(&j, "groups");
  dr_json_array(&j);
  for (int g = 0; g < r->ngroups; g++) {
    const dr_sens_group *G = &r->g[g];
    fputc('\n', f);
    dr_json_object(&j);
    dr_json_key(&j, "device");
    dr_json_int(&j, G->device);
    dr_json_key(&j, "n");
    dr_json_uint(&j, G->n);
    dr_json_key(&j, "n_base");
    dr_json_uint(&j, G->n_base);
    dr_json_key(&j, "outputs");
    dr_json_object(&j);
    for (int k = 0; k < r->nout; k++) {
      dr_json_key(&j, r->out[k]);
      dr_json_object(&j);
      for (int q = 0; q < r->nparam; q++) {
        size_t o = (size_t)k * (size_t)r->nparam + (size_t)q;
        dr_json_key(&j, r->param[q]);
        dr_json_object(&j);
        dr_json_key(&j, "prcc");
        dr_json_number(&j, G->prcc[o]);
        dr_json_key(&j, "prcc_lo");
        dr_json_number(&j, G->lo[o]);
        dr_json_key(&j, "prcc_hi");
        dr_json_number(&j, G->hi[o]);
        if (G->s1) {
          const double *v[6] = {G->s1, G->s1lo, G->s1hi, G->st, G->stlo, G->sthi};
          static const char *const nm[6] = {"S1", "S1_lo", "S1_hi", "ST", "ST_lo", "ST_hi"};
          for (int m = 0; m < 6; m++) {
            dr_json_key(&j, nm[m]);
            dr_json_number(&j, v[m][o]);
          }
        }
        dr_json_end_object(&j);
      }
      dr_json_end_object(&j);
    }
    dr_json_end_object(&j);
    dr_json_end_object(&j);
  }
  dr_json_end_array(&j);
  dr_json_end_object(&j);
  fputc('\n', f);
}
