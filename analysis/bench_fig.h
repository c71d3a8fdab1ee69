/* bench_fig.h: the figures and the CSV of `droprig bench --figures DIR` (the README's scaling
 * figures): cost per trial against release height and against sim.after_contact, wall time
 * per trial and peak memory against campaign size. */
#ifndef DR_BENCH_FIG_H
#define DR_BENCH_FIG_H
#include <stddef.h>

#include "campaign.h"
#include "dr_rc.h"

/* writes DIR/bench_height.png, bench_after_contact.png, bench_trial_count.png,
 * bench_memory.png and bench.csv (columns measure, x, x_unit, value, unit; one row per
 * measured point; measure: the dr_bench_data member, campaign.h), each under a temporary name
 * and renamed into place. DR_OK, or DR_FAIL with err naming the file. */
dr_rc dr_bench_figures(const dr_bench_data *d, const char *dir, char *err, size_t errlen);

#endif
