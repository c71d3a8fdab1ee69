/* sensitivity.h: which dispersed parameter drives an outcome (`droprig sensitivity`).
 *
 * Partial rank correlation coefficients (PRCC; Marino et al. 2008, J. Theor. Biol. 254):
 * inputs and output are rank-transformed (ties get their average rank), and PRCC_j is the
 * correlation of rank(x_j) and rank(y) after removing the linear effect of the other
 * ranked inputs, computed from the inverse C of the correlation matrix of [ranks of X,
 * rank y]: PRCC_j = -C_jy / sqrt(C_jj C_yy). It measures monotone, not only linear,
 * influence and is in [-1, 1]. Inputs without variance (constant(), one-option choice)
 * get NaN and are left out of the others' regressions. Intervals: percentile bootstrap
 * over the rows, resample b from dr_rng_make(seed, b, DR_SENS_STREAM_BOOT).
 *
 * Sobol indices from a Saltelli design (dispersion.h, dr_disp_sample_saltelli): values
 * f[i (d + 2) + j] of base row i, j = 0 (A), 1 (B), 2 + m (AB_m). With V the variance of
 * the f_A and f_B values together (divisor 2N):
 *   first order S1_m = mean_i f_B (f_ABm - f_A) / V         (Saltelli et al. 2010, eq. b)
 *   total       ST_m = mean_i (f_A - f_ABm)^2 / (2 V)       (Jansen 1999)
 * Base rows with any non-finite value are dropped. Intervals: bootstrap over base rows.
 *
 * Everything is deterministic: the same input and seed give the same numbers. */
#ifndef DR_SENSITIVITY_H
#define DR_SENSITIVITY_H
#include "dr_rc.h"
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define DR_SENS_STREAM_BOOT 0xFFFD /* dr_rng stream of the bootstrap resamples */
#define DR_SENS_MAX_OUT 16
#define DR_SENS_MAX_PARAM 192

/* ranks 1..n of v (ties: average rank) into rank; DR_OK, DR_FAIL out of memory */
dr_rc dr_rank(const double *v, size_t n, double *rank);

/* PRCC of y against each of the p columns of X (row-major, n x p) into prcc[p]; NaN for
 * constant columns, all NaN when y is constant, the matrix is singular or n < q + 2
 * (q = non-constant columns). DR_OK, DR_FAIL out of memory. */
dr_rc dr_prcc(const double *X, size_t n, int p, const double *y, double *prcc);

/* PRCC with percentile bootstrap intervals at level (0.95: 2.5 and 97.5 % quantiles) from
 * nboot resamples (>= 1) driven by seed; lo/hi NaN where the estimate is NaN. DR_OK, DR_FAIL
 * out of memory (also for the two Sobol functions below). */
dr_rc dr_prcc_boot(const double *X, size_t n, int p, const double *y, int nboot, uint64_t seed, double level,
                   double *prcc, double *lo, double *hi);

/* Sobol indices S1[d], ST[d] from f (N base rows x (d + 2), layout above); *n_used (may
 * be NULL) the base rows with finite values. NaN when fewer than 2 rows or V == 0. */
dr_rc dr_sobol(const double *f, size_t N, int d, double *S1, double *ST, size_t *n_used);
/* the same with bootstrap intervals (any output array may be NULL) */
dr_rc dr_sobol_boot(const double *f, size_t N, int d, int nboot, uint64_t seed, double level, double *S1,
                    double *S1lo, double *S1hi, double *ST, double *STlo, double *SThi, size_t *n_used);

/* ---- a campaign file's sensitivities ---- */

typedef struct dr_sens_group {
  int device;                 /* 0 off, 1 on; -1 all trials (unpaired campaign) */
  size_t n;                   /* ok rows used for PRCC */
  size_t *n_out;              /* [output]: of those, rows with a value (an undetermined
                                 tipped_over, outcomes.h, is left out like a NaN) */
  size_t n_base;              /* saltelli: complete base rows used for Sobol */
  double *prcc, *lo, *hi;     /* [output * nparam + param] */
  double *s1, *s1lo, *s1hi;   /* saltelli only, same layout; else NULL */
  double *st, *stlo, *sthi;
} dr_sens_group;

typedef struct dr_sens_result {
  char path[1024];
  int sampling;               /* dr_sampling of the campaign */
  int nboot;
  uint64_t seed;              /* bootstrap seed (the campaign seed) */
  int nparam;
  char param[DR_SENS_MAX_PARAM][64];  /* p_<key> columns */
  int nout;
  char out[DR_SENS_MAX_OUT][64];      /* output columns (loads_arm_root_moment_max: max of 4) */
  int ngroups;
  dr_sens_group g[2];
} dr_sens_result;

/* reads path's /trials and stored campaign, computes PRCC (and Sobol for saltelli
 * sampling) of every DR_STUDY_OUTCOMES column of outcomes.h the file has (retained,
 * tipped_over over the trials that rested, rested, tilts, |roll| and |pitch| maxima, peak
 * loads of arm, gear, prop, stage and in total, arm root moment) against every p_ column, per device half in paired campaigns.
 * DR_OK, or with err naming the file DR_BAD_INPUT (missing, not a campaign file, a design
 * study file) / DR_FAIL (read error, out of memory). */
dr_rc dr_sens_analyze(const char *path, int nboot, dr_sens_result *out, char *err, size_t errlen);
void dr_sens_free(dr_sens_result *r);
void dr_sens_write_text(const dr_sens_result *r, FILE *f);
void dr_sens_write_json(const dr_sens_result *r, FILE *f);

#endif
