/* compare.h: two campaign files side by side (`droprig compare A.h5 B.h5 -o DIR`).
 *
 * Groups: all trials, then device off and device on where both files have ok trials of
 * that half (the `device` column). Only status-ok rows count. Per group:
 *   proportions  retained (dr_summary_retained), tipped_over and rested (result fields
 *                0/1, when a file has them; else "not in this file"): rate over the
 *                determined trials (outcomes.h: a tipped_over of -1, did not rest, is
 *                undetermined and counted apart, never as tipped) and Wilson 95 %
 *                interval per file, difference B - A with Newcombe's 95 % interval
 *   loads        tilt_at_impact, max_tilt, arm / gear / total peak force, largest arm root
 *                moment (max over the four arms): n, mean, median, p95 per file, median
 *                shift B - A, Mann-Whitney U (normal approximation, two-sided p) and
 *                two-sample Kolmogorov-Smirnov D and p
 *   matched      when both files have the same seed: trial indices present (ok) in both
 *                with the same device value share their random streams; McNemar on
 *                retained (b: retained in A only, c: in B only, exact p) and on tipped_over
 *                (pairs with both halves determined; the others counted in m_undetermined);
 *                n_same_inputs counts the pairs whose common p_ columns, release height and
 *                controller mode are identical (common random numbers)
 * All the statistics are computed here; no HDF5 writes. */
#ifndef DR_COMPARE_H
#define DR_COMPARE_H
#include "dr_rc.h"
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define DR_CMP_MAX_DIST 12

typedef struct dr_cmp_prop {
  int have_a, have_b;     /* the file has the column */
  int na, xa, nb, xb;     /* determined ok trials and successes */
  int ua, ub;             /* ok trials with an undetermined outcome (not in na, nb) */
  double ra, loa, hia;    /* rate and Wilson interval, file A (NaN rate when na == 0) */
  double rb, lob, hib;
  double diff, dlo, dhi;  /* rb - ra, Newcombe 95 % interval */
  /* matched pairs (same seed and index) */
  int m_both, m_a_only, m_b_only, m_neither;
  int m_undetermined;     /* matched pairs left out: undetermined in A or B */
  double m_p;             /* McNemar exact two-sided p */
} dr_cmp_prop;

typedef struct dr_cmp_dist {
  char name[64];
  char unit[16];
  size_t na, nb;
  double mean_a, mean_b, med_a, med_b, p95_a, p95_b;
  double shift;            /* med_b - med_a */
  double mw_u, mw_z, mw_p; /* Mann-Whitney (U of A) */
  double ks_d, ks_p;
} dr_cmp_dist;

typedef struct dr_cmp_group {
  int device;             /* -1 all, 0 off, 1 on */
  dr_cmp_prop retained, tipped, rested;
  int ndist;
  dr_cmp_dist dist[DR_CMP_MAX_DIST];
  int n_matched;          /* matched ok pairs (0 when the seeds differ) */
  int n_same_inputs;      /* of which with identical common inputs */
} dr_cmp_group;

typedef struct dr_compare {
  char a[1024], b[1024];
  uint64_t seed_a, seed_b;
  size_t rows_a, rows_b;   /* /trials rows */
  size_t ok_a, ok_b;
  int n_common_params;     /* p_ columns in both */
  int ngroups;
  dr_cmp_group g[3];
} dr_compare;

/* reads both files and fills out. DR_OK, or DR_BAD_INPUT (a file is missing, not HDF5 or
 * not a campaign file) / DR_FAIL (read error, out of memory) with err naming the file. */
dr_rc dr_compare_files(const char *a, const char *b, dr_compare *out, char *err, size_t errlen);

/* Markdown: tables of every group; png (may be NULL) is the name of a figure to link */
void dr_compare_write_md(const dr_compare *c, FILE *f, const char *png);

#endif
