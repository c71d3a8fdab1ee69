/* stats.h: campaign statistics: binomial confidence intervals, paired tests, quantiles,
 * Latin-hypercube strata. Pure functions without hidden state (thread-safe). */
#ifndef DR_STATS_H
#define DR_STATS_H
#include <stddef.h>
#include <stdint.h>

/* Wilson score interval for a binomial proportion successes/n at normal quantile z
 * (1.959964 for 95 %). Requires 0 <= successes <= n and z >= 0 (asserted); n == 0 gives
 * the uninformative [0, 1]. lo, hi are clamped into [0, 1]. */
void dr_wilson_interval(int successes, int n, double z, double *lo, double *hi);

/* McNemar test on the discordant pair counts b (pass->fail) and c (fail->pass), b, c >= 0.
 * chi2: statistic with continuity correction (|b - c| - 1)^2 / (b + c), 0 when b + c == 0
 * or |b - c| <= 1. p_exact: exact two-sided binomial p-value
 * min(1, 2 * P[X <= min(b, c)]), X ~ Bin(b + c, 1/2); 1 when b + c == 0. Either output
 * pointer may be NULL. */
void dr_mcnemar(int b, int c, double *chi2, double *p_exact);

/* upper tail P[X > x] of the chi-square distribution with one degree of freedom
 * (the asymptotic p-value that goes with dr_mcnemar's chi2) */
double dr_chi2_sf1(double x);

/* q-quantile (0 <= q <= 1, asserted) with linear interpolation between order statistics
 * (Hyndman-Fan type 7, numpy's default): h = (n - 1) q, v[floor h] + frac(h) * (next - it).
 * SORTS v IN PLACE (ascending) so several quantiles of one sample cost one sort; copy
 * first if the order matters. v must not hold NaN (asserted). n == 0 returns NAN. */
double dr_quantile(double *v, size_t n, double q);

/* the same on an already ascending array (no sorting, v untouched) */
double dr_quantile_sorted(const double *v, size_t n, double q);

/* arithmetic mean; NAN when n == 0 */
double dr_mean(const double *v, size_t n);

/* sample standard deviation (divisor n - 1); NAN when n < 2 */
double dr_stddev(const double *v, size_t n);

/* Latin-hypercube strata for dimension dim: perm_out[0..n-1] receives a permutation of
 * 0..n-1, a Fisher-Yates shuffle driven by dr_rng_make(seed, dim, DR_RNG_STREAM_LHS), so
 * the same (seed, dim, n) always gives the same permutation. Sample i of dimension dim
 * then uses u = (perm_out[i] + U) / n with U uniform on [0,1), see dr_lhs_u. */
void dr_lhs_strata(uint64_t seed, uint64_t dim, size_t n, size_t *perm_out);

/* u = (stratum + U) / n, clamped below 1 against rounding; stratum < n (asserted) */
double dr_lhs_u(size_t stratum, size_t n, double U);

#endif
