/* test_compare.c: dr_compare_files on synthetic campaign files with known outcomes: rates,
 * Newcombe differences and matched-pair (McNemar) counts equal the counts set here, the
 * tip-over rows use `tipped_over` when both files have it (its -1, did not rest, counted as
 * undetermined: not in the rate, not in the McNemar pairs) and say "not in this file"
 * otherwise, load shifts use the two-sample tests on exactly the ok rows of each half, and
 * different seeds match nothing. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compare.h"
#include "dr_test.h"
#include "h5log.h"
#include "stats.h"

#define N 60

/* outcome patterns of trial i in file f (0 = A, 1 = B) */
static int retained(int f, int i) { return f ? (i % 3 != 0) : (i % 4 != 0); }
/* tipped_over: 1, 0, or -1 (did not rest: undetermined, outcomes.h), never counted as tipped */
static int tipcode(int f, int i) {
  if (i % 9 == 4 + f) return -1;
  return f ? (i % 5 == 0) : (i % 7 == 0);
}
static int tipped(int f, int i) { return tipcode(f, i) == 1; }
static int tipdet(int f, int i) { return tipcode(f, i) >= 0; }
static double force(int f, int i) { return 100.0 + i + (f ? 25.0 : 0.0); }
static int status(int f, int i) { return f && i == 13 ? 1 : 0; } /* one nan trial in B */

static void write_file(const char *path, int f, uint64_t seed, int with_tip) {
  dr_schema s;
  dr_schema_init(&s);
  dr_schema_add(&s, "index", DR_COL_I32, 1, "-", NULL);
  dr_schema_add(&s, "status", DR_COL_I32, 1, "-", NULL);
  dr_schema_add(&s, "device", DR_COL_I32, 1, "-", NULL);
  dr_schema_add(&s, "retained", DR_COL_I32, 1, "-", NULL);
  if (with_tip) dr_schema_add(&s, "tipped_over", DR_COL_I32, 1, "-", NULL);
  dr_schema_add(&s, "loads_arm_peak_force", DR_COL_F64, 1, "N", NULL);
  dr_schema_add(&s, "p_x", DR_COL_F64, 1, "-", NULL);
  dr_schema_finish(&s);
  dr_h5_meta meta = {"test", "", seed, N, NULL, NULL};
  dr_h5 *h;
  char err[1024];
  ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0);
  char *rows = calloc(N, s.row_size);
  for (int i = 0; i < N; i++) {
    void *r = rows + (size_t)i * s.row_size;
    *dr_row_i32(&s, r, 0, 0) = i;
    *dr_row_i32(&s, r, 0, 1) = status(f, i);
    *dr_row_i32(&s, r, 0, 2) = i % 2;
    *dr_row_i32(&s, r, 0, 3) = retained(f, i);
    if (with_tip) *dr_row_i32(&s, r, 0, 4) = tipcode(f, i);
    *dr_row_f64(&s, r, 0, dr_schema_find(&s, "loads_arm_peak_force")) = force(f, i);
    *dr_row_f64(&s, r, 0, dr_schema_find(&s, "p_x")) = i * 0.5;
  }
  ENSURE(dr_h5_append(h, rows, N, err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  free(rows);
}

static void test_counts(void) {
  const char *a = "cmp_a.h5", *b = "cmp_b.h5", *c = "cmp_c.h5", *d = "cmp_d.h5";
  write_file(a, 0, 9, 1);
  write_file(b, 1, 9, 1);
  write_file(c, 1, 9, 0);  /* no tipped_over */
  write_file(d, 1, 10, 1); /* other seed */
  dr_compare *r = malloc(sizeof *r);
  char err[1024];
  ENSURE(dr_compare_files(a, b, r, err, sizeof err) == 0);
  ENSURE(r->ngroups == 3 && r->g[0].device == -1 && r->g[1].device == 0 && r->g[2].device == 1);
  for (int gi = 0; gi < 3; gi++) {
    int dev = r->g[gi].device;
    int n[2] = {0, 0}, x[2] = {0, 0}, t[2] = {0, 0}, nt[2] = {0, 0}, ut[2] = {0, 0};
    int b_ = 0, c_ = 0, tb = 0, tc = 0, tu = 0, m = 0;
    double fa[N], fb[N];
    size_t na = 0, nb = 0;
    for (int i = 0; i < N; i++) {
      if (dev >= 0 && i % 2 != dev) continue;
      for (int f = 0; f < 2; f++)
        if (!status(f, i))
          n[f]++, x[f] += retained(f, i), t[f] += tipped(f, i), nt[f] += tipdet(f, i), ut[f] += !tipdet(f, i);
      if (!status(0, i)) fa[na++] = force(0, i);
      if (!status(1, i)) fb[nb++] = force(1, i);
      if (status(0, i) || status(1, i)) continue;
      m++;
      b_ += retained(0, i) && !retained(1, i), c_ += !retained(0, i) && retained(1, i);
      if (!tipdet(0, i) || !tipdet(1, i)) tu++;
      else tb += tipped(0, i) && !tipped(1, i), tc += !tipped(0, i) && tipped(1, i);
    }
    const dr_cmp_group *g = &r->g[gi];
    ENSURE(g->retained.na == n[0] && g->retained.xa == x[0] && g->retained.nb == n[1] && g->retained.xb == x[1]);
    ENSURE(g->tipped.have_a && g->tipped.have_b && g->tipped.xa == t[0] && g->tipped.xb == t[1]);
    /* rates over the determined trials; the undetermined counted apart */
    ENSURE(g->tipped.na == nt[0] && g->tipped.nb == nt[1] && g->tipped.ua == ut[0] && g->tipped.ub == ut[1]);
    ENSURE(ut[0] > 0 && ut[1] > 0);
    ENSURE_NEAR(g->tipped.ra, (double)t[0] / nt[0], 1e-15);
    double dd, lo, hi, p;
    dr_newcombe_diff(x[0], n[0], x[1], n[1], 1.959963984540054, &dd, &lo, &hi);
    ENSURE_NEAR(g->retained.diff, dd, 1e-15);
    ENSURE_NEAR(g->retained.dlo, lo, 1e-15);
    ENSURE_NEAR(g->retained.dhi, hi, 1e-15);
    ENSURE(g->n_matched == m && g->n_same_inputs == m);
    ENSURE(g->retained.m_a_only == b_ && g->retained.m_b_only == c_);
    dr_mcnemar(b_, c_, NULL, &p);
    ENSURE_NEAR(g->retained.m_p, p, 1e-15);
    ENSURE(g->tipped.m_a_only == tb && g->tipped.m_b_only == tc && g->tipped.m_undetermined == tu && tu > 0);
    ENSURE(!g->rested.have_a && !g->rested.have_b);
    /* the arm force distribution: B is A shifted by +25 N */
    const dr_cmp_dist *fd = NULL;
    for (int k = 0; k < g->ndist; k++)
      if (!strcmp(g->dist[k].name, "loads_arm_peak_force")) fd = &g->dist[k];
    ENSURE(fd != NULL);
    if (fd) {
      double U, pm, D, pk;
      dr_mann_whitney(fa, na, fb, nb, &U, NULL, &pm);
      dr_ks_2samp(fa, na, fb, nb, &D, &pk);
      ENSURE(fd->na == na && fd->nb == nb);
      ENSURE_NEAR(fd->mw_u, U, 1e-12);
      ENSURE_NEAR(fd->mw_p, pm, 1e-15);
      ENSURE_NEAR(fd->ks_d, D, 1e-15);
      ENSURE(fabs(fd->shift - 25) <= 1.0); /* medians of ok rows, one row missing in B */
    }
  }
  /* without tipped_over in B */
  ENSURE(dr_compare_files(a, c, r, err, sizeof err) == 0);
  ENSURE(r->g[0].tipped.have_a && !r->g[0].tipped.have_b && isnan(r->g[0].tipped.diff));
  char *md = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&md, &len);
  dr_compare_write_md(r, f, NULL);
  fclose(f);
  ENSURE(strstr(md, "| tipped over | ") && strstr(md, "| not in this file |"));
  ENSURE(strstr(md, "- tipped over: not in file B") != NULL);
  ENSURE(strstr(md, " undetermined") != NULL);
  free(md);
  /* another seed: no matched trials */
  ENSURE(dr_compare_files(a, d, r, err, sizeof err) == 0);
  ENSURE(r->g[0].n_matched == 0 && isnan(r->g[0].retained.m_p));
  ENSURE(dr_compare_files(a, "cmp_missing.h5", r, err, sizeof err) == DR_BAD_INPUT && strstr(err, "cmp_missing.h5"));
  free(r);
  unlink(a), unlink(b), unlink(c), unlink(d);
}

int main(void) {
  RUN_TEST(test_counts);
  return TEST_SUMMARY();
}
