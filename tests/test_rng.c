/* test_rng.c: Philox4x32-10 known answers, per-trial reproducibility, distribution moments. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "dr_test.h"
#include "rng.h"

/* Random123 kat_vectors, "philox4x32 10" lines: counter[4] key[2] -> output[4] */
static void test_philox_known_answers(void) {
  static const uint32_t kat[3][10] = {
      {0, 0, 0, 0, 0, 0, 0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8},
      {0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff, 0x408f276d,
       0x41c83b0e, 0xa20bc7c6, 0x6d5451fd},
      {0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344, 0xa4093822, 0x299f31d0, 0xd16cfe09,
       0x94fdcceb, 0x5001e420, 0x24126ea1},
  };
  for (int k = 0; k < 3; k++) {
    uint32_t out[4];
    dr_philox4x32_10(&kat[k][0], &kat[k][4], out);
    for (int i = 0; i < 4; i++) ENSURE(out[i] == kat[k][6 + i]);
  }
}

static void test_determinism_and_replay(void) {
  dr_rng a = dr_rng_make(42, 7, DR_RNG_STREAM_IMU), b = dr_rng_make(42, 7, DR_RNG_STREAM_IMU);
  uint64_t seq[64];
  int same = 1;
  for (int i = 0; i < 64; i++) {
    seq[i] = dr_rng_u64(&a);
    if (seq[i] != dr_rng_u64(&b)) same = 0;
  }
  ENSURE(same);
  /* a draw depends only on (key, counter): jump straight to draw 37 */
  dr_rng c = dr_rng_make(42, 7, DR_RNG_STREAM_IMU);
  c.counter = 37;
  ENSURE(dr_rng_u64(&c) == seq[37]);
  /* doubles reproduce bit for bit too */
  dr_rng d = dr_rng_make(1, 2, 3), e = dr_rng_make(1, 2, 3);
  int same_d = 1;
  for (int i = 0; i < 1000; i++) {
    double x = dr_rng_truncnormal(&d, 1.0, 2.0, -1.0, 4.0);
    double y = dr_rng_truncnormal(&e, 1.0, 2.0, -1.0, 4.0);
    if (memcmp(&x, &y, sizeof x) != 0) same_d = 0;
  }
  ENSURE(same_d);
}

static int sequences_differ(dr_rng a, dr_rng b) {
  int equal = 0;
  for (int i = 0; i < 16; i++)
    if (dr_rng_u64(&a) == dr_rng_u64(&b)) equal++;
  return equal == 0;
}

static void test_streams_differ(void) {
  dr_rng base = dr_rng_make(42, 7, 0);
  ENSURE(sequences_differ(base, dr_rng_make(42, 8, 0)));  /* next trial */
  ENSURE(sequences_differ(base, dr_rng_make(42, 7, 1)));  /* other stream */
  ENSURE(sequences_differ(base, dr_rng_make(43, 7, 0)));  /* other seed */
  ENSURE(sequences_differ(base, dr_rng_make(42, 0, 7)));  /* swapped trial/stream */
  ENSURE(sequences_differ(dr_rng_make(0, 0, 0), dr_rng_make(0, 0, 1)));
  /* distinct keys for many (trial, stream) pairs of one seed */
  dr_rng r0 = dr_rng_make(5, 0, 0), r1 = dr_rng_make(5, 1, 0), r2 = dr_rng_make(5, 0, 1);
  ENSURE(r0.key != r1.key && r0.key != r2.key && r1.key != r2.key);
}

static void test_uniform_moments(void) {
  dr_rng r = dr_rng_make(2024, 3, 0);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0, mn = 1.0, mx = 0.0;
  for (int i = 0; i < n; i++) {
    double u = dr_rng_uniform(&r);
    sum += u;
    sum2 += (u - 0.5) * (u - 0.5);
    if (u < mn) mn = u;
    if (u > mx) mx = u;
  }
  ENSURE(mn >= 0.0 && mx < 1.0);
  /* 5 standard errors: sd(mean) = sqrt(1/12/n), sd(var) = sqrt((1/80 - 1/144)/n) */
  ENSURE_NEAR(sum / n, 0.5, 5.0 * sqrt(1.0 / 12.0 / n));
  ENSURE_NEAR(sum2 / n, 1.0 / 12.0, 5.0 * sqrt((1.0 / 80.0 - 1.0 / 144.0) / n));
  /* dr_rng_below: unbiased small range */
  int hist[7] = {0};
  for (int i = 0; i < 70000; i++) hist[dr_rng_below(&r, 7)]++;
  for (int k = 0; k < 7; k++) ENSURE_NEAR(hist[k], 10000, 5.0 * sqrt(70000.0 * (1.0 / 7) * (6.0 / 7)));
}

static void test_normal_moments(void) {
  dr_rng r = dr_rng_make(99, 0, DR_RNG_STREAM_GUST);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (int i = 0; i < n; i++) {
    double z = dr_rng_normal(&r);
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  ENSURE_NEAR(sum / n, 0.0, 5.0 / sqrt(n));
  ENSURE_NEAR(sum2 / n, 1.0, 5.0 * sqrt(2.0 / n));
  ENSURE_NEAR(sum4 / n, 3.0, 5.0 * sqrt(96.0 / n)); /* Var[Z^4] = 105 - 9 */
}

static double phi(double x) { return isinf(x) ? 0.0 : exp(-0.5 * x * x) / 2.5066282746310002; }
static double xphi(double x) { return isinf(x) ? 0.0 : x * phi(x); }

/* P[al < Z < be], from the tail that keeps precision */
static double mass(double al, double be) {
  if (al > 0.0) return 0.5 * (erfc(al / sqrt(2.0)) - erfc(be / sqrt(2.0)));
  return 0.5 * (erfc(-be / sqrt(2.0)) - erfc(-al / sqrt(2.0)));
}

static void check_truncnormal(uint64_t trial, double mu, double sigma, double a, double b) {
  double al = (a - mu) / sigma, be = (b - mu) / sigma, z = mass(al, be);
  double m = (phi(al) - phi(be)) / z;
  double mean = mu + sigma * m;
  double var = sigma * sigma * (1.0 + (xphi(al) - xphi(be)) / z - m * m);
  dr_rng r = dr_rng_make(7, trial, 0);
  const int n = 200000;
  double sum = 0.0;
  int inside = 1;
  for (int i = 0; i < n; i++) {
    double x = dr_rng_truncnormal(&r, mu, sigma, a, b);
    if (!(x >= a && x <= b)) inside = 0;
    sum += x;
  }
  ENSURE(inside);
  fprintf(stderr, "   truncnormal mu=%g sigma=%g [%g, %g]: mean %.6f, analytic %.6f\n", mu, sigma,
          a, b, sum / n, mean);
  ENSURE_NEAR(sum / n, mean, 5.0 * sqrt(var / n));
}

static void test_truncnormal(void) {
  check_truncnormal(0, 0.0, 1.0, -1.0, 1.0);      /* narrow, holds the mode: uniform proposal */
  check_truncnormal(1, 0.0, 1.0, -0.5, 3.0);      /* wide: normal rejection */
  check_truncnormal(2, 2.0, 3.0, 2.5, 5.0);       /* narrow right of the mode: uniform */
  check_truncnormal(3, 0.0, 1.0, 3.0, INFINITY);  /* right tail: exponential proposal */
  check_truncnormal(4, 10.0, 2.0, -INFINITY, 6.0); /* left tail: mirrored exponential */
  check_truncnormal(5, 5.0, 0.5, 5.2, 9.0);       /* one-sided-ish with a far upper bound */
  check_truncnormal(6, 0.0, 1.0, 4.0, 4.5);       /* far, narrow tail window */
  check_truncnormal(7, 1.0, 1.0, -INFINITY, INFINITY);
  dr_rng r = dr_rng_make(1, 1, 1);
  ENSURE(dr_rng_truncnormal(&r, 3.0, 0.0, 0.0, 1.0) == 1.0); /* sigma 0: mu clamped */
  ENSURE(dr_rng_truncnormal(&r, 0.0, 1.0, 2.0, 2.0) == 2.0);
}

int main(void) {
  RUN_TEST(test_philox_known_answers);
  RUN_TEST(test_determinism_and_replay);
  RUN_TEST(test_streams_differ);
  RUN_TEST(test_uniform_moments);
  RUN_TEST(test_normal_moments);
  RUN_TEST(test_truncnormal);
  return TEST_SUMMARY();
}
