/* test_stats.c: Wilson intervals, McNemar, quantiles, Latin-hypercube strata. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "stats.h"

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
  RUN_TEST(test_lhs);
  return TEST_SUMMARY();
}
