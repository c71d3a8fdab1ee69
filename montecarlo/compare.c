/* compare.c: two campaign files side by side (see compare.h). */
#include "compare.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "h5log.h"
#include "outcomes.h"
#include "stats.h"
#include "summary.h"

#define Z95 1.959963984540054

/* distributions: the non-binary study outcomes (outcomes.h) */
#define DR_DIST_NAME(col, binary) binary ? NULL : col,
static const char *const dist_all[] = {DR_STUDY_OUTCOMES(DR_DIST_NAME)};
#undef DR_DIST_NAME
#define N_DIST (int)(sizeof dist_all / sizeof dist_all[0])

typedef struct side {
  dr_schema s;
  void *rows;
  size_t n;
  int cst, cdev, cidx, ctip, crest, cheight, cmode;
  int *pos;      /* row of trial index i, or -1 (indices 0..maxidx) */
  int maxidx;
} side;

static dr_rc read_side(const char *path, side *sd, char *err, size_t errlen) {
  dr_rc rc = dr_h5_read_trials(path, &sd->s, &sd->rows, &sd->n, err, errlen);
  if (rc != DR_OK) return rc;
  sd->cidx = 0;
  sd->cst = dr_schema_find(&sd->s, "status");
  sd->cdev = dr_schema_find(&sd->s, "device");
  sd->ctip = dr_schema_find(&sd->s, "tipped_over");
  sd->crest = dr_schema_find(&sd->s, "rested");
  sd->cheight = dr_schema_find(&sd->s, "cfg_release_height");
  sd->cmode = dr_schema_find(&sd->s, "cfg_controller_mode");
  if (sd->cst < 0 || sd->cdev < 0) {
    snprintf(err, errlen, "%s: /trials has no status or device column (not a droprig campaign file?)", path);
    return DR_BAD_INPUT;
  }
  sd->maxidx = -1;
  for (size_t i = 0; i < sd->n; i++) {
    int k = *dr_row_i32(&sd->s, sd->rows, i, 0);
    if (k > sd->maxidx) sd->maxidx = k;
  }
  sd->pos = malloc((size_t)(sd->maxidx + 2) * sizeof *sd->pos);
  if (!sd->pos) {
    snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  }
  for (int k = 0; k <= sd->maxidx; k++) sd->pos[k] = -1;
  for (size_t i = 0; i < sd->n; i++) {
    int k = *dr_row_i32(&sd->s, sd->rows, i, 0);
    if (k >= 0 && sd->pos[k] < 0) sd->pos[k] = (int)i;
  }
  return DR_OK;
}

static int row_ok(const side *sd, size_t i, int device) {
  if (*dr_row_i32(&sd->s, sd->rows, i, sd->cst) != 0) return 0;
  return device < 0 || *dr_row_i32(&sd->s, sd->rows, i, sd->cdev) == device;
}

static double value(const side *sd, size_t i, int col) {
  const dr_col *c = &sd->s.cols[col];
  if (c->type == DR_COL_I32) return (double)*dr_row_i32(&sd->s, sd->rows, i, col);
  const double *v = dr_row_f64(&sd->s, sd->rows, i, col);
  double m = v[0];
  for (int k = 1; k < c->count; k++) m = v[k] > m || isnan(m) ? v[k] : m;
  return m;
}

/* binary outcome (outcomes.h): kind 0 retained, 1 tipped_over, 2 rested; 1, 0 or -1 undetermined */
static int outcome(const side *sd, size_t i, int kind) {
  if (kind == 0) return dr_summary_retained(&sd->s, sd->rows, i);
  int col = kind == 1 ? sd->ctip : sd->crest;
  return dr_binary_of(kind == 1 ? "tipped_over" : "rested", value(sd, i, col));
}

static void fill_prop(dr_cmp_prop *p, const side *A, const side *B, int device, int kind) {
  memset(p, 0, sizeof *p);
  p->have_a = kind == 0 || (kind == 1 ? A->ctip : A->crest) >= 0;
  p->have_b = kind == 0 || (kind == 1 ? B->ctip : B->crest) >= 0;
  const side *S[2] = {A, B};
  int have[2] = {p->have_a, p->have_b}, n[2] = {0, 0}, x[2] = {0, 0}, u[2] = {0, 0};
  for (int f = 0; f < 2; f++)
    for (size_t i = 0; have[f] && i < S[f]->n; i++)
      if (row_ok(S[f], i, device)) {
        int o = outcome(S[f], i, kind);
        if (o < 0) {
          u[f]++;
          continue;
        }
        n[f]++;
        x[f] += o;
      }
  p->na = n[0], p->xa = x[0], p->nb = n[1], p->xb = x[1];
  p->ua = u[0], p->ub = u[1];
  p->ra = n[0] ? (double)x[0] / n[0] : NAN;
  p->rb = n[1] ? (double)x[1] / n[1] : NAN;
  dr_wilson_interval(x[0], n[0], Z95, &p->loa, &p->hia);
  dr_wilson_interval(x[1], n[1], Z95, &p->lob, &p->hib);
  if (p->have_a && p->have_b) dr_newcombe_diff(x[0], n[0], x[1], n[1], Z95, &p->diff, &p->dlo, &p->dhi);
  else p->diff = p->dlo = p->dhi = NAN;
  p->m_p = NAN;
}

static int fill_dist(dr_cmp_dist *d, const side *A, const side *B, int device, int ca, int cb) {
  double *v[2] = {malloc((A->n ? A->n : 1) * sizeof(double)), malloc((B->n ? B->n : 1) * sizeof(double))};
  if (!v[0] || !v[1]) {
    free(v[0]), free(v[1]);
    return -1;
  }
  const side *S[2] = {A, B};
  int col[2] = {ca, cb};
  size_t n[2] = {0, 0};
  for (int f = 0; f < 2; f++)
    for (size_t i = 0; i < S[f]->n; i++) {
      if (!row_ok(S[f], i, device)) continue;
      double x = value(S[f], i, col[f]);
      if (isfinite(x)) v[f][n[f]++] = x;
    }
  d->na = n[0], d->nb = n[1];
  snprintf(d->unit, sizeof d->unit, "%s", A->s.cols[ca].unit);
  d->mean_a = dr_mean(v[0], n[0]), d->mean_b = dr_mean(v[1], n[1]);
  int rc = dr_mann_whitney(v[0], n[0], v[1], n[1], &d->mw_u, &d->mw_z, &d->mw_p) ||
           dr_ks_2samp(v[0], n[0], v[1], n[1], &d->ks_d, &d->ks_p);
  d->med_a = dr_quantile(v[0], n[0], 0.5), d->p95_a = dr_quantile_sorted(v[0], n[0], 0.95);
  d->med_b = dr_quantile(v[1], n[1], 0.5), d->p95_b = dr_quantile_sorted(v[1], n[1], 0.95);
  d->shift = d->med_b - d->med_a;
  free(v[0]), free(v[1]);
  return rc ? -1 : 0;
}

/* common p_ columns: indices in A and B */
static int common_params(const side *A, const side *B, int *ca, int *cb) {
  int n = 0;
  for (int c = 0; c < A->s.ncols; c++) {
    if (strncmp(A->s.cols[c].name, "p_", 2) != 0) continue;
    int j = dr_schema_find(&B->s, A->s.cols[c].name);
    if (j < 0 || B->s.cols[j].type != DR_COL_F64) continue;
    ca[n] = c, cb[n] = j, n++;
  }
  return n;
}

static void fill_matched(dr_cmp_group *g, const side *A, const side *B, int same_seed, const int *pa,
                         const int *pb, int np) {
  dr_cmp_prop *props[2] = {&g->retained, &g->tipped};
  if (!same_seed) return;
  int top = A->maxidx < B->maxidx ? A->maxidx : B->maxidx;
  for (int k = 0; k <= top; k++) {
    int ia = A->pos[k], ib = B->pos[k];
    if (ia < 0 || ib < 0 || !row_ok(A, (size_t)ia, g->device) || !row_ok(B, (size_t)ib, g->device)) continue;
    if (*dr_row_i32(&A->s, A->rows, (size_t)ia, A->cdev) != *dr_row_i32(&B->s, B->rows, (size_t)ib, B->cdev)) continue;
    g->n_matched++;
    int same = 1;
    for (int q = 0; q < np && same; q++)
      same = *dr_row_f64(&A->s, A->rows, (size_t)ia, pa[q]) == *dr_row_f64(&B->s, B->rows, (size_t)ib, pb[q]);
    if (A->cheight >= 0 && B->cheight >= 0)
      same = same && value(A, (size_t)ia, A->cheight) == value(B, (size_t)ib, B->cheight);
    if (A->cmode >= 0 && B->cmode >= 0) same = same && value(A, (size_t)ia, A->cmode) == value(B, (size_t)ib, B->cmode);
    g->n_same_inputs += same;
    for (int kind = 0; kind < 2; kind++) {
      dr_cmp_prop *p = props[kind];
      if (!p->have_a || !p->have_b) continue;
      int a = outcome(A, (size_t)ia, kind), b = outcome(B, (size_t)ib, kind);
      if (a < 0 || b < 0) p->m_undetermined++;
      else if (a && b) p->m_both++;
      else if (a) p->m_a_only++;
      else if (b) p->m_b_only++;
      else p->m_neither++;
    }
  }
  for (int kind = 0; kind < 2; kind++)
    if (props[kind]->have_a && props[kind]->have_b && g->n_matched > 0)
      dr_mcnemar(props[kind]->m_a_only, props[kind]->m_b_only, NULL, &props[kind]->m_p);
}

static int has_device(const side *sd, int device) {
  for (size_t i = 0; i < sd->n; i++)
    if (row_ok(sd, i, device)) return 1;
  return 0;
}

dr_rc dr_compare_files(const char *a, const char *b, dr_compare *out, char *err, size_t errlen) {
  memset(out, 0, sizeof *out);
  snprintf(out->a, sizeof out->a, "%s", a);
  snprintf(out->b, sizeof out->b, "%s", b);
  side *S = calloc(2, sizeof *S);
  dr_rc rc = DR_FAIL;
  int *pa = NULL, *pb = NULL;
  if (!S) {
    snprintf(err, errlen, "compare: out of memory");
    return DR_FAIL;
  }
  const char *paths[2] = {a, b};
  uint64_t seeds[2];
  for (int f = 0; f < 2; f++) {
    dr_h5_meta_read m;
    if ((rc = dr_h5_read_meta(paths[f], &m, err, errlen)) != DR_OK) goto done;
    seeds[f] = m.seed;
    dr_h5_meta_read_free(&m);
    if ((rc = read_side(paths[f], &S[f], err, errlen)) != DR_OK) goto done;
  }
  out->seed_a = seeds[0], out->seed_b = seeds[1];
  out->rows_a = S[0].n, out->rows_b = S[1].n;
  for (int f = 0; f < 2; f++)
    for (size_t i = 0; i < S[f].n; i++)
      if (row_ok(&S[f], i, -1)) *(f ? &out->ok_b : &out->ok_a) += 1;
  pa = malloc(DR_SCHEMA_MAX_COLS * sizeof *pa), pb = malloc(DR_SCHEMA_MAX_COLS * sizeof *pb);
  if (!pa || !pb) {
    snprintf(err, errlen, "compare: out of memory");
    rc = DR_FAIL;
    goto done;
  }
  int np = common_params(&S[0], &S[1], pa, pb);
  out->n_common_params = np;
  int devices[3] = {-1, 0, 1};
  for (int gi = 0; gi < 3; gi++) {
    int dev = devices[gi];
    if (dev >= 0 && (!has_device(&S[0], dev) || !has_device(&S[1], dev))) continue;
    dr_cmp_group *g = &out->g[out->ngroups++];
    memset(g, 0, sizeof *g);
    g->device = dev;
    fill_prop(&g->retained, &S[0], &S[1], dev, 0);
    fill_prop(&g->tipped, &S[0], &S[1], dev, 1);
    fill_prop(&g->rested, &S[0], &S[1], dev, 2);
    for (int k = 0; k < N_DIST; k++) {
      if (!dist_all[k]) continue;
      int ca = dr_schema_find(&S[0].s, dist_all[k]), cb = dr_schema_find(&S[1].s, dist_all[k]);
      if (ca < 0 || cb < 0) continue;
      dr_cmp_dist *d = &g->dist[g->ndist++];
      snprintf(d->name, sizeof d->name, "%s", dist_all[k]);
      if (fill_dist(d, &S[0], &S[1], dev, ca, cb) != 0) {
        snprintf(err, errlen, "compare: out of memory");
        rc = DR_FAIL;
        goto done;
      }
    }
    fill_matched(g, &S[0], &S[1], seeds[0] == seeds[1], pa, pb, np);
  }
  rc = DR_OK;
done:
  for (int f = 0; f < 2; f++) {
    free(S[f].rows);
    free(S[f].pos);
  }
  free(S);
  free(pa);
  free(pb);
  return rc;
}

/* ------------------------------------------------------------------ markdown */

static const char *group_title(int device) {
  return device < 0 ? "All trials" : device ? "Device on" : "Device off";
}

static void pct(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.1f %%", 100 * v);
  else fputs("-", f);
}

static void prop_rows(FILE *f, const char *what, const dr_cmp_prop *p) {
  fprintf(f, "| %s | ", what);
  if (p->have_a) {
    pct(f, p->ra);
    fprintf(f, " (%d/%d) [", p->xa, p->na);
    pct(f, p->loa);
    fputs(", ", f);
    pct(f, p->hia);
    fputs("]", f);
    if (p->ua) fprintf(f, ", %d undetermined", p->ua);
  } else {
    fputs("not in this file", f);
  }
  fputs(" | ", f);
  if (p->have_b) {
    pct(f, p->rb);
    fprintf(f, " (%d/%d) [", p->xb, p->nb);
    pct(f, p->lob);
    fputs(", ", f);
    pct(f, p->hib);
    fputs("]", f);
    if (p->ub) fprintf(f, ", %d undetermined", p->ub);
  } else {
    fputs("not in this file", f);
  }
  fputs(" | ", f);
  if (p->have_a && p->have_b && isfinite(p->diff))
    fprintf(f, "%+.1f pp [%+.1f, %+.1f]", 100 * p->diff, 100 * p->dlo, 100 * p->dhi);
  else
    fputs("-", f);
  fputs(" |\n", f);
}

static void num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.4g", v);
  else fputs("-", f);
}

void dr_compare_write_md(const dr_compare *c, FILE *f, const char *png) {
  fprintf(f, "# Campaign comparison\n\n");
  fprintf(f, "- **A**: `%s` (seed %llu, %zu trials, %zu ok)\n", c->a, (unsigned long long)c->seed_a, c->rows_a, c->ok_a);
  fprintf(f, "- **B**: `%s` (seed %llu, %zu trials, %zu ok)\n", c->b, (unsigned long long)c->seed_b, c->rows_b, c->ok_b);
  fprintf(f, "- differences are B - A; intervals 95 %% (Wilson per file, Newcombe's hybrid score interval for "
             "the difference); load shifts are median B - median A with Mann-Whitney and Kolmogorov-Smirnov "
             "two-sided p-values\n");
  fprintf(f, "- tip-over and rest rates are over the determined trials (n in brackets); a trial that did not come "
             "to rest has no tip-over verdict and is counted as undetermined, never as tipped\n");
  if (c->seed_a == c->seed_b)
    fprintf(f, "- same seed: trials with the same index share their random streams and are compared pairwise "
               "(McNemar, exact p); %d p_ columns in common\n", c->n_common_params);
  else
    fprintf(f, "- the seeds differ: no matched trials (run B with the seed of A for a paired comparison)\n");
  if (png) fprintf(f, "\n![retention and tip-over, A vs B](%s)\n", png);
  for (int gi = 0; gi < c->ngroups; gi++) {
    const dr_cmp_group *g = &c->g[gi];
    fprintf(f, "\n## %s\n\n", group_title(g->device));
    fprintf(f, "| outcome | A | B | B - A |\n| --- | --- | --- | --- |\n");
    prop_rows(f, "retained", &g->retained);
    prop_rows(f, "tipped over", &g->tipped);
    prop_rows(f, "rested", &g->rested);
    if (c->seed_a == c->seed_b) {
      fprintf(f, "\nMatched trials (same seed and index, both ok, same device): %d, of which %d with identical "
                 "inputs.\n", g->n_matched, g->n_same_inputs);
      const dr_cmp_prop *pp[2] = {&g->retained, &g->tipped};
      const char *nm[2] = {"retained", "tipped over"};
      for (int k = 0; k < 2 && g->n_matched > 0; k++) {
        const dr_cmp_prop *p = pp[k];
        if (!p->have_a || !p->have_b) {
          fprintf(f, "- %s: not in %s\n", nm[k], !p->have_a && !p->have_b ? "either file" : !p->have_a ? "file A" : "file B");
          continue;
        }
        fprintf(f, "- %s: both %d, A only %d, B only %d, neither %d; McNemar exact p = %.3g", nm[k], p->m_both,
                p->m_a_only, p->m_b_only, p->m_neither, p->m_p);
        if (p->m_undetermined) fprintf(f, " (%d pairs left out: undetermined in A or B)", p->m_undetermined);
        fputs("\n", f);
      }
    }
    if (g->ndist > 0) {
      fprintf(f, "\n| quantity | unit | n A | n B | mean A | mean B | median A | median B | p95 A | p95 B | "
                 "median shift | Mann-Whitney p | KS D | KS p |\n"
                 "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
      for (int k = 0; k < g->ndist; k++) {
        const dr_cmp_dist *d = &g->dist[k];
        fprintf(f, "| %s%s | %s | %zu | %zu | ", d->name,
                !strcmp(d->name, "loads_arm_root_moment_max") ? " (max of 4)" : "", d->unit, d->na, d->nb);
        const double v[10] = {d->mean_a, d->mean_b, d->med_a, d->med_b, d->p95_a, d->p95_b, d->shift, d->mw_p, d->ks_d, d->ks_p};
        for (int q = 0; q < 10; q++) {
          num(f, v[q]);
          fputs(q < 9 ? " | " : " |\n", f);
        }
      }
    }
  }
}
