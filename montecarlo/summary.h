/* summary.h: the /summary tables of a campaign, computed once from its per-trial rows.
 *
 * dr_summary_compute is the one computation: a pure function of the trial columns
 * (dr_summary_input) that returns the tables (dr_summary). The campaign writes them to
 * HDF5 /summary (dr_summary_write), and the report builds the tables a file lacks from the
 * same function (analysis/report_agg.c).
 *
 * Only rows with status == ok count (n); the others are counted in n_failed. Tables:
 *   retention    per (cfg_release_height, cfg_controller_mode), ascending:
 *                release_height, mode, n, retained, rate, wilson_lo, wilson_hi (95 %), n_failed
 *   orientation  per group: release_height, mode, n, upright, side, inverted, none, n_failed
 *   tipover      per group (files with tipped_over and orientation_at_impact): release_height,
 *                mode, n, tipped, rate, wilson_lo, wilson_hi, n_not_rested
 *   loads        per (mode, part class of src/rig.h's DR_PART_CLASSES in order): mode, class,
 *                impulse_mean/_p50/_p95/_max, peak_force_mean/_p50/_p95/_max, n
 *                (dr_sample_stats_of: quantiles Hyndman-Fan type 7; NaN loads are left out)
 *   paired       (paired campaigns) per release height: pairs of one (design, draw),
 *                device off and on (design: sweep files); release_height, n_pairs, both,
 *                off_only (b: retained off, lost on), on_only (c), neither, mcnemar_chi2,
 *                mcnemar_p (exact two-sided binomial), delta_rate (on - off), n_unpaired
 * A trial is retained when the result column `retained` exists and is nonzero; without
 * that column, when max_tilt < 30 deg. The /summary attribute retention_criterion names
 * the rule used. Columns are found by name, so new result fields change nothing here. */
#ifndef DR_SUMMARY_H
#define DR_SUMMARY_H
#include "dr_rc.h"
#include <stddef.h>

#include "h5log.h"
#include "rig.h"
#include "stats.h"

#define DR_SUMMARY_FALLBACK_TILT 30.0 /* deg */
#define DR_SUMMARY_NORIENT 4           /* DR_ORIENT_* of src/result.h: none, upright, side, inverted */

/* the trial columns the tables use, one value per trial (NULL: the file has no such
 * column). Codes are stored as doubles (status DR_STATUS_*, orientation DR_ORIENT_*). */
typedef struct dr_summary_input {
  size_t n;                    /* trials */
  const double *status;        /* DR_STATUS_*; required */
  const double *height;        /* m, group key; NULL: NAN for every trial */
  const double *mode;          /* group key (cfg_controller_mode); NULL: 0 for every trial */
  const double *retained;      /* nonzero and not NaN: retained; NULL: max_tilt rule */
  const double *max_tilt;      /* deg, the fallback rule (NULL and retained NULL: not retained) */
  const double *orientation;   /* DR_ORIENT_*; NULL or out of range: DR_ORIENT_NONE */
  const double *tipped_over;   /* 1 tipped, 0 not, < 0 did not rest; NULL: no tipover table */
  const double *draw;          /* dispersion draw (paired table); NULL or < 0: not paired */
  const double *device;        /* nonzero: device on (paired table) */
  const double *design;        /* design point of a sweep file: pairs are (design, draw); NULL: one point */
  const double *impulse[DR_NCLASS];    /* N s, loads_<class>_impulse */
  const double *peak_force[DR_NCLASS]; /* N, loads_<class>_peak_force */
} dr_summary_input;

/* one (release height, mode) group; groups ascending by height, then mode, every group
 * present among the trials (also one whose trials all failed: n = 0) */
typedef struct dr_summary_group {
  double height;         /* m (NAN when the trials have no height) */
  double mode;           /* cfg_controller_mode (DR_MODE_*) or the caller's key */
  int n;                 /* trials with status ok */
  int retained;          /* of which retained */
  int n_failed;          /* trials with status != ok */
  double rate;           /* retained / n, NAN when n = 0 */
  double wilson_lo, wilson_hi;  /* 95 % Wilson score interval of rate */
  int orient[DR_SUMMARY_NORIENT]; /* ok trials per DR_ORIENT_* at first contact */
  int tip_n;             /* ok, upright at first contact and came to rest */
  int tipped;            /* of which tipped over */
  int tip_not_rested;    /* ok, upright at first contact, still moving at the end */
  double tip_rate, tip_lo, tip_hi; /* tipped / tip_n (NAN when 0) and its Wilson interval */
} dr_summary_group;

/* one (mode, part class) row of the loads table, modes ascending, classes in order */
typedef struct dr_summary_loads {
  double mode;
  int part_class;        /* DR_CLASS_* */
  int n;                 /* ok trials of the mode */
  dr_sample_stats impulse;    /* N s, over the ok trials with a non-NaN value */
  dr_sample_stats peak_force; /* N */
} dr_summary_loads;

/* device-off / device-on pairs of one release height (heights ascending) */
typedef struct dr_summary_pair {
  double height;         /* m */
  int n_pairs;           /* draws whose off and on trials are both ok */
  int both, off_only, on_only, neither; /* retained off and on / off only (b) / on only (c) / none */
  double mcnemar_chi2, mcnemar_p;       /* dr_mcnemar(b, c) */
  double delta_rate;     /* (c - b) / n_pairs, NAN when n_pairs = 0 */
  int n_unpaired;        /* draws of this height without two ok trials */
} dr_summary_pair;

typedef struct dr_summary {
  size_t ngroups, nloads, npairs;
  dr_summary_group *group;
  dr_summary_loads *loads;
  dr_summary_pair *pair;   /* NULL (npairs = 0) unless computed with paired */
  int has_tipover;         /* the input has tipped_over and orientation */
  int retained_fallback;   /* 1: retained by max_tilt (the input has no retained column) */
} dr_summary;

/* retention rule above for trial i (status not checked) */
int dr_summary_input_retained(const dr_summary_input *in, size_t i);

/* computes every table from in (pure: no I/O, no global state; rows with a non-finite
 * height or mode key are in no group). paired: also the paired table. DR_OK, DR_FAIL out
 * of memory (*out then empty). Free with dr_summary_free. */
dr_rc dr_summary_compute(const dr_summary_input *in, int paired, dr_summary *out);
void dr_summary_free(dr_summary *s); /* NULL-safe, leaves *s empty */

/* the input columns of packed /trials rows, by column name (src/result.h's fields and the
 * campaign's cfg_ / draw / device columns): *cols receives one malloc'd block that the
 * input's pointers point into (free it after use). DR_OK, DR_FAIL out of memory. */
dr_rc dr_summary_input_from_rows(const dr_schema *s, const void *rows, size_t n, dr_summary_input *in,
                                 double **cols);

/* the same input filled block by block, for a caller that streams its rows (campaign.c
 * reads them back from its journal): dr_summary_cols_init finds the columns of s and
 * allocates 8 bytes per trial for each one present (at most DR_SUMMARY_NCOLS), put copies
 * rows [start, start + count) of the n, and sc->in is the input once all n are put.
 * dr_summary_input_from_rows is init + one put. DR_OK, DR_FAIL out of memory. */
#define DR_SUMMARY_NCOLS (10 + 2 * DR_NCLASS) /* status ... device, design, then impulse, peak_force per class */
typedef struct dr_summary_cols {
  dr_summary_input in;          /* its pointers point into block */
  double *block;                /* malloc'd: n doubles per present column */
  int col[DR_SUMMARY_NCOLS];    /* schema column of each input slot, -1 absent */
  double *dst[DR_SUMMARY_NCOLS]; /* the slot's n doubles in block, NULL absent */
} dr_summary_cols;
dr_rc dr_summary_cols_init(dr_summary_cols *sc, const dr_schema *s, size_t n);
void dr_summary_cols_put(dr_summary_cols *sc, const dr_schema *s, const void *rows, size_t start, size_t count);
void dr_summary_cols_free(dr_summary_cols *sc); /* NULL-safe, leaves *sc empty */

/* 1 if row i is retained by the rule above (status not checked); criterion text if wanted */
int dr_summary_retained(const dr_schema *s, const void *rows, size_t i);
const char *dr_summary_criterion(const dr_schema *s);

/* computes and writes every table of /summary plus its attributes. Single thread (HDF5).
 * DR_OK, or DR_FAIL (HDF5, out of memory) with err. */
dr_rc dr_summary_write(dr_h5 *h, const dr_schema *s, const void *rows, size_t n, int paired,
                       char *err, size_t errlen);
/* the same from an input already built (dr_summary_cols); s gives the retention criterion */
dr_rc dr_summary_write_input(dr_h5 *h, const dr_schema *s, const dr_summary_input *in, int paired, char *err,
                             size_t errlen);

#endif
