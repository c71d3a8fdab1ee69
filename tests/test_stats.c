/* test_stats.c: Wilson intervals, McNemar, quantiles, sample statistics, Latin-hypercube
 * strata, and the /summary computation (dr_summary_compute) on a hand-counted input. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <droprig/trial.h>

#include "dr_test.h"
#include "stats.h"
#include "summary.h"

#define Z95 1.959964

/* reference values computed from the Wilson formula (independent Python check) */
static void test_wilson(void) {
  static const struct {
    int s, n;
    double lo, hi;
  } cases[] = {
      {0, 10, 0.0, 0.277533},    {5, 10, 0.236593, 0.763407},  {9, 10, 0.595850, 0.982124},
      {95, 100, 0.888250, 0.978456}, {10, 10, 0.722467, 1.0}, {1, 1000, 0.000177, 0.005643},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    double lo, hi;
    dr_wilson_interval(cases[i].s, cases[i].n, Z95, &lo, &hi);
    ENSURE_NEAR(lo, cases[i].lo, 1e-6);
    ENSURE_NEAR(hi, cases[i].hi, 1e-6);
  }
  double lo, hi;
  dr_wilson_interval(0, 10, Z95, &lo, &hi);
  ENSURE(lo == 0.0); /* exactly, not -1e-17 */
  dr_wilson_interval(10, 10, Z95, &lo, &hi);
  ENSURE(hi == 1.0);
  dr_wilson_interval(0, 0, Z95, &lo, &hi);
  ENSURE(lo == 0.0 && hi == 1.0);
}

static void test_mcnemar(void) {
  static const struct {
    int b, c;
    double chi2, p;
  } cases[] = {
      /* exact p = min(1, 2 sum_{i<=min} C(n,i) / 2^n), e.g. 10/2: 2 * 79 / 4096 */
      {10, 2, 49.0 / 12.0, 0.03857421875},
      {0, 6, 25.0 / 6.0, 0.03125},
      {3, 12, 64.0 / 15.0, 0.03515625},
      {5, 5, 0.0, 1.0},
      {1, 0, 0.0, 1.0},
      {20, 40, 361.0 / 60.0, 0.01348929373119186},
      {600, 700, 9801.0 / 1300.0, 0.0060157938610449525},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    double chi2, p;
    dr_mcnemar(cases[i].b, cases[i].c, &chi2, &p);
    ENSURE_NEAR(chi2, cases[i].chi2, 1e-12);
    ENSURE_NEAR(p / cases[i].p, 1.0, 1e-9);
  }
  double chi2 = -1.0, p = -1.0;
  dr_mcnemar(0, 0, &chi2, &p);
  ENSURE(chi2 == 0.0 && p == 1.0);
  dr_mcnemar(4, 1, NULL, &p); /* 2 * (1 + 5) / 32 */
  ENSURE_NEAR(p, 0.375, 1e-15);
  /* big n where 0.5^n underflows: symmetric counts give p = 1, skewed ones tiny but > 0 */
  dr_mcnemar(2000, 2000, NULL, &p);
  ENSURE_NEAR(p, 1.0, 1e-12);
  dr_mcnemar(1800, 2200, NULL, &p);
  ENSURE(p > 0.0 && p < 1e-8);
  ENSURE_NEAR(dr_chi2_sf1(49.0 / 12.0), 0.04330814281079198, 1e-12);
  ENSURE_NEAR(dr_chi2_sf1(3.841458820694124), 0.05, 1e-9);
  ENSURE(dr_chi2_sf1(0.0) == 1.0);
}

static void test_quantile_mean(void) {
  /* sorted: 1 1 2 3 4 5 6 9; type 7: h = 7q */
  double v[8] = {3, 1, 4, 1, 5, 9, 2, 6};
  ENSURE_NEAR(dr_mean(v, 8), 3.875, 1e-15);
  ENSURE_NEAR(dr_stddev(v, 8), 2.748376143938713, 1e-12);
  ENSURE_NEAR(dr_quantile(v, 8, 0.5), 3.5, 1e-15);   /* h 3.5: 3 + 0.5 (4 - 3) */
  ENSURE(v[0] == 1 && v[7] == 9);                     /* sorted in place */
  ENSURE_NEAR(dr_quantile(v, 8, 0.25), 1.75, 1e-15); /* h 1.75: 1 + 0.75 (2 - 1) */
  ENSURE_NEAR(dr_quantile(v, 8, 0.9), 6.9, 1e-12);   /* h 6.3: 6 + 0.3 (9 - 6) */
  ENSURE(dr_quantile(v, 8, 0.0) == 1.0);
  ENSURE(dr_quantile(v, 8, 1.0) == 9.0);
  ENSURE_NEAR(dr_quantile_sorted(v, 8, 0.95), 7.95, 1e-12); /* h 6.65 */
  double one = 42.0;
  ENSURE(dr_quantile(&one, 1, 0.3) == 42.0);
  ENSURE(isnan(dr_quantile(NULL, 0, 0.5)));
  ENSURE(isnan(dr_mean(NULL, 0)));
  ENSURE(isnan(dr_stddev(&one, 1)));
}

static void test_sample_stats(void) {
  double v[8] = {3, 1, 4, 1, 5, 9, 2, 6};
  dr_sample_stats st = dr_sample_stats_of(v, 8);
  ENSURE(st.n == 8);
  ENSURE_NEAR(st.mean, 3.875, 1e-15);
  ENSURE_NEAR(st.p50, 3.5, 1e-15);
  ENSURE_NEAR(st.p95, 7.95, 1e-12); /* type 7: h = 6.65, 6 + 0.65 (9 - 6) */
  ENSURE(st.max == 9.0);
  dr_sample_stats e = dr_sample_stats_of(NULL, 0);
  ENSURE(e.n == 0 && isnan(e.mean) && isnan(e.p50) && isnan(e.p95) && isnan(e.max));
}

/* 10 trials by hand: heights 15/25, modes 0/3, one failed trial, paired draws 0..4 */
static void test_summary_compute(void) {
  enum { N = 10 };
  /*                       0   1   2   3   4   5   6   7   8   9 */
  const double status[N] = {0, 0, 0, 0, 0, 0, 0, 3, 0, 0};
  const double height[N] = {15, 15, 15, 15, 25, 25, 25, 25, 15, 15};
  const double mode[N] = {0, 3, 0, 3, 0, 3, 0, 3, 0, 3};
  const double device[N] = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
  const double draw[N] = {0, 0, 1, 1, 2, 2, 3, 3, 4, 4};
  const double retained[N] = {1, 1, 0, 1, 0, 1, 1, 0, 1, 0};
  const double orient[N] = {1, 1, 2, 1, 3, 1, 1, 0, 9, 1}; /* 9: out of range -> none */
  const double tipped[N] = {0, 1, 0, -1, 0, 0, 1, 0, 0, 0};
  const double imp_hub[N] = {1, 2, 3, 4, 5, 6, NAN, 8, 9, 10};
  dr_summary_input in = {0};
  in.n = N;
  in.status = status;
  in.height = height;
  in.mode = mode;
  in.retained = retained;
  in.orientation = orient;
  in.tipped_over = tipped;
  in.draw = draw;
  in.device = device;
  in.impulse[DR_CLASS_HUB] = imp_hub;
  dr_summary sm;
  ENSURE(dr_summary_compute(&in, 1, &sm) == 0);
  /* groups (15,0) (15,3) (25,0) (25,3) */
  ENSURE(sm.ngroups == 4 && sm.has_tipover && !sm.retained_fallback);
  if (sm.ngroups == 4) {
    const dr_summary_group *g = sm.group;
    ENSURE(g[0].height == 15 && g[0].mode == 0 && g[0].n == 3 && g[0].retained == 2 && g[0].n_failed == 0);
    ENSURE(g[1].height == 15 && g[1].mode == 3 && g[1].n == 3 && g[1].retained == 2);
    ENSURE(g[3].height == 25 && g[3].mode == 3 && g[3].n == 1 && g[3].retained == 1 && g[3].n_failed == 1);
    ENSURE_NEAR(g[0].rate, 2.0 / 3.0, 1e-15);
    double lo, hi;
    dr_wilson_interval(2, 3, 1.959963984540054, &lo, &hi);
    ENSURE(g[0].wilson_lo == lo && g[0].wilson_hi == hi);
    /* orientation of (15,0): rows 0 upright, 2 side, 8 out of range -> none */
    ENSURE(g[0].orient[DR_ORIENT_UPRIGHT] == 1 && g[0].orient[DR_ORIENT_SIDE] == 1 &&
           g[0].orient[DR_ORIENT_NONE] == 1 && g[0].orient[DR_ORIENT_INVERTED] == 0);
    ENSURE(g[2].orient[DR_ORIENT_INVERTED] == 1 && g[2].orient[DR_ORIENT_UPRIGHT] == 1);
    /* tip-over of (15,3): upright rows 1 (tipped), 3 (not rested), 9 (not tipped) */
    ENSURE(g[1].tip_n == 2 && g[1].tipped == 1 && g[1].tip_not_rested == 1);
    ENSURE(g[3].tip_n == 1 && g[3].tipped == 0); /* row 7 failed: not counted */
  }
  /* loads: modes 0 and 3, every class, ok trials only, NaN left out */
  ENSURE(sm.nloads == 2 * DR_NCLASS);
  if (sm.nloads == 2 * DR_NCLASS) {
    const dr_summary_loads *l0 = &sm.loads[DR_CLASS_HUB], *l3 = &sm.loads[DR_NCLASS + DR_CLASS_HUB];
    ENSURE(l0->mode == 0 && l0->part_class == DR_CLASS_HUB && l0->n == 5);
    ENSURE(l0->impulse.n == 4 && l0->impulse.mean == (1 + 3 + 5 + 9) / 4.0 && l0->impulse.max == 9);
    ENSURE_NEAR(l0->impulse.p50, 4.0, 1e-15); /* 1 3 5 9 */
    ENSURE(l3->mode == 3 && l3->n == 4 && l3->impulse.n == 4 && l3->impulse.max == 10); /* row 7 failed */
    ENSURE(sm.loads[DR_CLASS_ARM].impulse.n == 0 && isnan(sm.loads[DR_CLASS_ARM].impulse.mean));
  }
  /* pairs: 15 m draws 0 (both), 1 (on only), 4 (off only); 25 m draw 2 (on only), 3 failed */
  ENSURE(sm.npairs == 2);
  if (sm.npairs == 2) {
    const dr_summary_pair *p = sm.pair;
    ENSURE(p[0].height == 15 && p[0].n_pairs == 3 && p[0].both == 1 && p[0].on_only == 1 && p[0].off_only == 1 &&
           p[0].neither == 0 && p[0].n_unpaired == 0);
    ENSURE(p[0].delta_rate == 0.0);
    ENSURE(p[1].height == 25 && p[1].n_pairs == 1 && p[1].on_only == 1 && p[1].n_unpaired == 1);
    double chi2, pv;
    dr_mcnemar(0, 1, &chi2, &pv);
    ENSURE(p[1].mcnemar_chi2 == chi2 && p[1].mcnemar_p == pv && p[1].delta_rate == 1.0);
  }
  dr_summary_free(&sm);
  ENSURE(sm.group == NULL && sm.ngroups == 0);

  /* without `retained`: the max_tilt rule; without mode: one mode 0; not paired: no pairs */
  const double tilt[3] = {10, 45, NAN}, st3[3] = {0, 0, 0};
  dr_summary_input in2 = {0};
  in2.n = 3;
  in2.status = st3;
  in2.max_tilt = tilt;
  ENSURE(dr_summary_compute(&in2, 0, &sm) == 0);
  ENSURE(sm.retained_fallback && !sm.has_tipover && sm.npairs == 0 && sm.pair == NULL);
  ENSURE(sm.ngroups == 1 && sm.group[0].mode == 0 && isnan(sm.group[0].height));
  ENSURE(sm.group[0].n == 3 && sm.group[0].retained == 1);
  ENSURE(sm.group[0].orient[DR_ORIENT_NONE] == 3);
  dr_summary_free(&sm);
}

static void test_lhs(void) {
  enum { N = 1000 };
  size_t *p = malloc(N * sizeof *p), *q = malloc(N * sizeof *q), *r = malloc(N * sizeof *r);
  unsigned char *hit = calloc(N, 1);
  ENSURE(p && q && r && hit);
  if (!p || !q || !r || !hit) {
    free(p);
    free(q);
    free(r);
    free(hit);
    return;
  }
  dr_lhs_strata(2024, 3, N, p);
  int once = 1;
  for (size_t i = 0; i < N; i++) {
    if (p[i] >= N || hit[p[i]]) once = 0;
    else hit[p[i]] = 1;
  }
  ENSURE(once); /* every stratum exactly once */
  dr_lhs_strata(2024, 3, N, q);
  ENSURE(memcmp(p, q, N * sizeof *p) == 0); /* reproducible */
  dr_lhs_strata(2024, 4, N, r);
  ENSURE(memcmp(p, r, N * sizeof *p) != 0); /* other dimension, other permutation */
  size_t fixed = 0;
  for (size_t i = 0; i < N; i++) fixed += p[i] == i;
  ENSURE(fixed < 10); /* a shuffle, not the identity (expected ~1 fixed point) */
  double u = dr_lhs_u(p[0], N, 0.5);
  ENSURE(u >= (double)p[0] / N && u < (double)(p[0] + 1) / N);
  ENSURE(dr_lhs_u(N - 1, N, 1.0 - 1e-17) < 1.0);
  size_t one;
  dr_lhs_strata(1, 0, 1, &one);
  ENSURE(one == 0);
  free(p);
  free(q);
  free(r);
  free(hit);
}

int main(void) {
  RUN_TEST(test_wilson);
  RUN_TEST(test_mcnemar);
  RUN_TEST(test_quantile_mean);
  RUN_TEST(test_sample_stats);
  RUN_TEST(test_summary_compute);
  RUN_TEST(test_lhs);
  return TEST_SUMMARY();
}
