/* summary.h: the /summary tables of a campaign file, computed from its /trials rows.
 *
 * Only rows with status == ok count (n); the others are counted in n_failed. Tables:
 *   retention    per (cfg_release_height, cfg_controller_mode), ascending:
 *                release_height, mode, n, retained, rate, wilson_lo, wilson_hi (95 %), n_failed
 *   orientation  per group: release_height, mode, n, upright, side, inverted, none, n_failed
 *   loads        per (mode, part class hub/arm/motor/gear/stage = 0..4): mode, class,
 *                impulse_mean/_p50/_p95/_max, peak_force_mean/_p50/_p95/_max, n
 *                (quantiles Hyndman-Fan type 7; NaN loads are left out)
 *   paired       (paired campaigns) per release height: release_height, n_pairs, both,
 *                off_only (b: retained off, lost on), on_only (c), neither, mcnemar_chi2,
 *                mcnemar_p (exact two-sided binomial), delta_rate (on - off), n_unpaired
 * A trial is retained when the result column `retained` exists and is nonzero; without
 * that column, when max_tilt < 30 deg. The /summary attribute retention_criterion names
 * the rule used. Columns are found by name, so new result fields change nothing here. */
#ifndef DR_SUMMARY_H
#define DR_SUMMARY_H
#include <stddef.h>

#include "h5log.h"

#define DR_SUMMARY_FALLBACK_TILT 30.0 /* deg */

/* 1 if row i is retained by the rule above (status not checked); criterion text if wanted */
int dr_summary_retained(const dr_schema *s, const void *rows, size_t i);
const char *dr_summary_criterion(const dr_schema *s);

/* computes and writes every table of /summary plus its attributes. Single thread (HDF5). */
int dr_summary_write(dr_h5 *h, const dr_schema *s, const void *rows, size_t n, int paired,
                     char *err, size_t errlen);

#endif
