/* stats.c: campaign statistics (see stats.h). */
#include "stats.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>

#include "rng.h"

void dr_wilson_interval(int successes, int n, double z, double *lo, double *hi) {
  assert(lo && hi);
  assert(n >= 0 && successes >= 0 && successes <= n);
  assert(z >= 0.0);
  if (n == 0) {
    *lo = 0.0;
    *hi = 1.0;
    return;
  }
  double nn = (double)n, p = (double)successes / nn, z2 = z * z;
  double denom = 1.0 + z2 / nn;
  double center = (p + z2 / (2.0 * nn)) / denom;
  double half = z * sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  double l = center - half, h = center + half;
  /* at p = 0 or 1 the bound is exactly 0 or 1 analytically; rounding leaves ~1e-17 */
  if (successes == 0) l = 0.0;
  if (successes == n) h = 1.0;
  *lo = l < 0.0 ? 0.0 : l;
  *hi = h > 1.0 ? 1.0 : h;
}

/* P[X <= k] for X ~ Bin(n, 1/2), k <= n/2, summed relative to the largest term (term k,
 * since terms grow up to n/2): 0.5^n alone underflows past n ~ 1074 */
static double binom_half_cdf(int k, int n) {
  assert(k >= 0 && 2 * (long)k <= (long)n);
  double log_k = -(double)n * log(2.0); /* log(C(n,i) 2^-n), stepped up to i = k */
  for (int i = 0; i < k; i++) log_k += log((double)(n - i) / (double)(i + 1));
  double rel = 1.0, sum = 1.0; /* term i / term k, walking down from i = k */
  for (int i = k; i > 0; i--) {
    rel *= (double)i / (double)(n - i + 1); /* C(n,i-1)/C(n,i) */
    sum += rel;
    if (rel < 1e-300) break; /* the rest cannot change the sum */
  }
  double p = exp(log_k) * sum;
  return p > 1.0 ? 1.0 : p;
}

void dr_mcnemar(int b, int c, double *chi2, double *p_exact) {
  assert(b >= 0 && c >= 0);
  int n = b + c;
  if (chi2) {
    double d = fabs((double)b - (double)c) - 1.0;
    *chi2 = (n == 0 || d <= 0.0) ? 0.0 : d * d / (double)n;
  }
  if (p_exact) {
    if (n == 0) {
      *p_exact = 1.0;
    } else {
      double p = 2.0 * binom_half_cdf(b < c ? b : c, n);
      *p_exact = p > 1.0 ? 1.0 : p;
    }
  }
}

double dr_chi2_sf1(double x) {
  if (!(x > 0.0)) return 1.0;
  return erfc(sqrt(0.5 * x)); /* P[|Z| > sqrt(x)] */
}

static int cmp_double(const void *pa, const void *pb) {
  double a = *(const double *)pa, b = *(const double *)pb;
  return (a > b) - (a < b);
}

double dr_quantile_sorted(const double *v, size_t n, double q) {
  assert(q >= 0.0 && q <= 1.0);
  if (n == 0) return NAN;
  assert(v);
  double h = (double)(n - 1) * q;
  size_t lo = (size_t)floor(h);
  if (lo >= n - 1) return v[n - 1];
  double frac = h - (double)lo;
  return v[lo] + frac * (v[lo + 1] - v[lo]);
}

double dr_quantile(double *v, size_t n, double q) {
  assert(q >= 0.0 && q <= 1.0);
  if (n == 0) return NAN;
  assert(v);
  for (size_t i = 0; i < n; i++) assert(!isnan(v[i])); /* NaN breaks qsort's ordering */
  qsort(v, n, sizeof *v, cmp_double);
  return dr_quantile_sorted(v, n, q);
}

double dr_mean(const double *v, size_t n) {
  if (n == 0) return NAN;
  double s = 0.0;
  for (size_t i = 0; i < n; i++) s += v[i];
  return s / (double)n;
}

double dr_stddev(const double *v, size_t n) {
  if (n < 2) return NAN;
  double m = dr_mean(v, n), s = 0.0;
  for (size_t i = 0; i < n; i++) s += (v[i] - m) * (v[i] - m); /* two-pass: no cancellation */
  return sqrt(s / (double)(n - 1));
}

void dr_lhs_strata(uint64_t seed, uint64_t dim, size_t n, size_t *perm_out) {
  assert(n == 0 || perm_out);
  dr_rng r = dr_rng_make(seed, dim, DR_RNG_STREAM_LHS);
  for (size_t i = 0; i < n; i++) perm_out[i] = i;
  for (size_t i = n; i > 1; i--) { /* Fisher-Yates: swap slot i-1 with a uniform j <= i-1 */
    size_t j = (size_t)dr_rng_below(&r, (uint64_t)i);
    size_t t = perm_out[i - 1];
    perm_out[i - 1] = perm_out[j];
    perm_out[j] = t;
  }
}

double dr_lhs_u(size_t stratum, size_t n, double U) {
  assert(stratum < n);
  double u = ((double)stratum + U) / (double)n;
  return u < 1.0 ? u : nextafter(1.0, 0.0);
}
