/* campaign.h: the Monte Carlo campaign driver (`droprig campaign`, `replay`, `merge`).
 *
 * A campaign file is a scenario (inline keys and/or `include:`) plus two sections:
 *   campaign:    the keys of DR_CAMPAIGN_KEYS below (trials, seed, sampling, paired, ...)
 *   dispersions: KEY: DIST(...) entries (dispersion.h)
 * Trial index i runs draw d = i (unpaired) or d = i / 2 with controller.mode = off for
 * k = i % 2 == 0 and device_mode for k = 1 (paired), so both halves of a pair share the
 * draw. A trial is a pure function of (resolved base spec, dispersions, seed, n_draws, i).
 *
 * /trials columns, in order: index, status, draw, device (controller.mode != off),
 * cfg_release_height, cfg_controller_mode, one p_<key> per dispersion dimension (the
 * sampled value), then every field of dr_result_fields() except `status` (already column 1),
 * named by its path with '.' -> '_' (I and N kinds I32, D F64, A F64[count]). A trial whose
 * sampled spec fails dr_spec_validate or dr_model_build gets status 3 (error) and NaN
 * results.
 *
 * Root attributes besides h5log's: config_resolved (dr_spec_dump of the base spec),
 * campaign_resolved (the effective campaign settings and dispersions, one `key: value`
 * line each), run_time_s (wall time of the run that finished the file). Replay and merge
 * read only these and the seed/n_trials attributes, never the original include files.
 *
 * Threads: trials run in an OpenMP `parallel for schedule(dynamic)`; each trial builds its
 * own spec and model. Finished rows are queued; the master thread journals queued rows
 * between its own trials and after the loop, and builds the HDF5 file: every journal and
 * HDF5 call comes from that one thread. The file's rows are sorted by index, so the table
 * does not depend on the thread count or completion order.
 *
 * Memory does not grow with the row size: a run keeps per trial index the journal offset of
 * its row (8 bytes) plus ~40 bytes of to-do bookkeeping, and builds /trials by reading the
 * rows back from the journal in 256 KiB blocks; only the final write adds 8 bytes per trial
 * for each /summary input column present (summary.h, at most DR_SUMMARY_NCOLS: the loads
 * quantiles need every value). Resume from a file and merge read /trials in blocks too. */
#ifndef DR_CAMPAIGN_H
#define DR_CAMPAIGN_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <droprig/campaign.h>

#include "dispersion.h"
#include "dr_rc.h"
#include "h5log.h"
#include "result.h"
#include "series.h"

/* return codes of execute/merge: the library's dr_rc (src/dr_rc.h) under their old names */
#define DR_CAMPAIGN_OK DR_OK
#define DR_CAMPAIGN_FAIL DR_FAIL                 /* failure while running (HDF5 write, out of memory) */
#define DR_CAMPAIGN_USAGE DR_BAD_INPUT           /* bad input; nothing was written */
#define DR_CAMPAIGN_INTERRUPTED DR_INTERRUPTED   /* SIGINT: journal synced, checkpoint written */
#define DR_CAMPAIGN_TERMINATED DR_TERMINATED     /* SIGTERM: the same */

/* The keys of the `campaign:` section, one row each. Everything else is generated from this
 * list: the dr_campaign fields, their defaults, the parser and its range checks, the key
 * list of the unknown-key error, and the `campaign.KEY: value` lines of campaign_resolved
 * (in this order), which replay, merge and --resume read back through the same parser
 * (src/config.c, then this table) as the campaign file.
 *   X(name, field, kind, default, lo, hi, choices, unit, doc)
 * kind     INT       int in [lo, hi]
 *          U64       uint64_t, any non-negative integer
 *          BOOL      int 0/1 (true|false, yes|no, on|off, 1|0)
 *          CHOICE    int: index of the value in choices "a|b|c"
 *          SPECENUM  int: a value of the enum spec key named by choices, parsed and
 *                    printed by the spec key code
 *          TS        store_timeseries: text as written (dr_campaign_text), from which
 *                    ts_first, ts_n and ts_list are derived
 * default  text, parsed like a value in the file; NULL: required (no default) */
#define DR_CAMPAIGN_KEYS(X)                                                                          \
  X(trials, trials, INT, NULL, 1, DR_CAMPAIGN_MAX_DRAWS, NULL, "draws",                               \
    "number of draws (paired: two trials each; saltelli: base rows N, the file holds N (d + 2))")  \
  X(seed, seed, U64, "1", 0, 0, NULL, "-", "campaign seed: trial i draws from (seed, i, stream)")     \
  X(sampling, sampling, CHOICE, "random", 0, 0, DR_SAMPLING_CHOICES, "-",                           \
    "independent draws, Latin hypercube, or the Saltelli design for Sobol indices (dr_sampling)")    \
  X(paired, paired, BOOL, "false", 0, 0, NULL, "-",                                                  \
    "each draw twice: controller.mode off (k = 0), then device_mode (k = 1)")                        \
  X(device_mode, device_mode, SPECENUM, "roll_pitch", 0, 0, "controller.mode", "-",                  \
    "controller.mode of the device half of a paired draw")                                           \
  X(store_timeseries, ts_text, TS, "0", 0, 0, NULL, "-",                                             \
    "/timeseries of the first K trial indices, all, or of a list [i, j, ...]")                       \
  X(flush_every, flush_every, INT, "8", 1, 1000000, NULL, "trials", "journalled rows between fsyncs")

typedef char dr_campaign_text[512];
#define DR_CAMPAIGN_TYPE_INT int
#define DR_CAMPAIGN_TYPE_U64 uint64_t
#define DR_CAMPAIGN_TYPE_BOOL int
#define DR_CAMPAIGN_TYPE_CHOICE int
#define DR_CAMPAIGN_TYPE_SPECENUM int
#define DR_CAMPAIGN_TYPE_TS dr_campaign_text

typedef enum {
  DR_CAMPAIGN_KIND_INT,
  DR_CAMPAIGN_KIND_U64,
  DR_CAMPAIGN_KIND_BOOL,
  DR_CAMPAIGN_KIND_CHOICE,
  DR_CAMPAIGN_KIND_SPECENUM,
  DR_CAMPAIGN_KIND_TS
} dr_campaign_kind;

#define DR_CAMPAIGN_KEY_ID(name, field, kind, def, lo, hi, choices, unit, doc) DR_CAMPAIGN_KEY_##name,
enum { DR_CAMPAIGN_KEYS(DR_CAMPAIGN_KEY_ID) DR_CAMPAIGN_NKEYS };
#undef DR_CAMPAIGN_KEY_ID

/* one row of the generated campaign key table */
typedef struct dr_campaign_key {
  const char *name;    /* key below `campaign.` */
  dr_campaign_kind kind;
  size_t offset;       /* of the field in dr_campaign */
  const char *def;     /* default value text, NULL: required */
  long long lo, hi;    /* INT range */
  const char *choices; /* CHOICE: "a|b|c"; SPECENUM: the spec key */
  const char *unit;
  const char *doc;
} dr_campaign_key;

const dr_campaign_key *dr_campaign_keys(int *n);

#define DR_CAMPAIGN_MAX_DESIGN_VARS 4 /* = DR_STUDY_MAX_VARS (sweep.h) */

typedef struct dr_campaign {
  char source[1024];        /* campaign file, or the HDF5 file it was restored from */
  char *config_yaml;        /* full text of the campaign file */
  char *config_resolved;    /* dr_spec_dump of the base spec (stored: the file's text) */
  char *campaign_resolved;  /* effective settings + dispersions (stored: the file's text) */
  dr_spec base;             /* scenario before dispersions */
  dr_disp_set disp;
  dr_disp_lhs lhs;          /* strata (sampling lhs) */
  /* the campaign keys (DR_CAMPAIGN_KEYS: units and meaning there) */
#define DR_CAMPAIGN_FIELD(name, field, kind, def, lo, hi, choices, unit, doc) DR_CAMPAIGN_TYPE_##kind field;
  DR_CAMPAIGN_KEYS(DR_CAMPAIGN_FIELD)
#undef DR_CAMPAIGN_FIELD
  /* derived from them */
  int draws;                /* draws in the file: trials, or trials (d + 2) for saltelli */
  int n_trials;             /* trials in the file: draws, or 2 draws when paired */
  int ts_first;             /* store /timeseries of trial indices < ts_first ... */
  int ts_n, *ts_list;       /* ... or of these (sorted) */
  dr_schema schema;
  int col_draw, col_device, col_height, col_mode, col_p0;
  int *res_col;             /* per dr_result_fields() entry: its column, or -1 (status) */
  /* a design study's combined file (`droprig sweep`, read by dr_campaign_load_stored): n_designs
     points of n_per_point trials; trial index = point * n_per_point + i runs as the point's trial
     i (its draw and random streams), with the point's /designs row put into the spec. 0 for a
     campaign. The schema then ends with the `design` column (col_design). */
  int n_designs, n_per_point, design_nvars, col_design;
  const dr_spec_key *design_key[DR_CAMPAIGN_MAX_DESIGN_VARS];
  double *design_value;     /* n_designs x design_nvars field values (dr_spec_put) */
} dr_campaign;

/* the index of trial index within its design point (index itself for a campaign): the index of
 * its draw and of its random streams (dr_trial_run); *point (may be NULL) receives the point */
int dr_campaign_local_index(const dr_campaign *c, int index, int *point);

/* draw and device half (0 off, 1 on; unpaired: 0) of trial index */
int dr_campaign_draw_of(const dr_campaign *c, int index, int *k);
/* spec of trial index: base + sampled dispersions (+ controller.mode when paired);
 * values[] (>= c->disp.ndims, may be NULL) receives the draws. DR_OK, or DR_BAD_INPUT with err
 * ("trial I (draw D): key ...") when the spec fails dr_spec_validate or dr_spec_check_runnable:
 * the campaign records such a trial as status error (3) and says why on stderr; the first draw
 * failing refuses the campaign before anything is written. */
dr_rc dr_campaign_trial_spec(const dr_campaign *c, int index, dr_spec *spec, double *values, char *err,
                             size_t errlen);
int dr_campaign_stores_series(const dr_campaign *c, int index);
/* runs trial index and packs its /trials row (c->schema.row_size bytes) into row. res and
 * series may be NULL. Returns DR_OK, or non-zero (a dr_rc) when the trial could not be set
 * up: the row then has status error, and err says why. */
dr_rc dr_campaign_run_trial(const dr_campaign *c, int index, void *row, dr_result *res,
                            dr_series *series, char *err, size_t errlen);
/* as dr_campaign_run_trial, in the calling thread's workspace ws (trial.h; NULL: a new world) */
dr_rc dr_campaign_run_trial_ws(const dr_campaign *c, int index, void *row, dr_result *res, dr_series *series,
                               dr_workspace *ws, char *err, size_t errlen);

/* Trials computed elsewhere (mpi_campaign.c: the other MPI ranks). With a remote,
 * dr_campaign_execute_remote runs threads + 1 OpenMP threads: the master thread runs no
 * trials, it calls remote->poll about every 0.5 ms and journals what came in; the other
 * threads take trials. Local threads and the remote side take to-do positions from one
 * counter (dr_campaign_feed_claim), so the sharing is dynamic whatever the trial costs.
 * poll returns 0 while trials it handed out are not back, 1 when none is outstanding and
 * none is left to claim (or, when stop is set, at once: trials out are dropped and run
 * again by --resume), -1 to fail the run with err. Everything else (journal, checkpoints,
 * signals, --max-failed, the file) is the single-process run's. */
typedef struct dr_campaign_feed dr_campaign_feed; /* the running campaign's writer, opaque */
typedef struct dr_campaign_remote {
  void *user;
  int (*poll)(void *user, dr_campaign_feed *f, int stop, char *err, size_t errlen);
} dr_campaign_remote;

dr_rc dr_campaign_execute_remote(const dr_campaign *c, const dr_campaign_run_opts *o, const dr_campaign_remote *remote,
                                 dr_campaign_stats *stats, char *err, size_t errlen);
/* (from poll only) claims up to n consecutive to-do positions starting at *first; returns
 * how many, 0 when none is left or the run is stopping */
int dr_campaign_feed_claim(dr_campaign_feed *f, int n, int *first);
/* trial index of to-do position p (-1 outside) */
int dr_campaign_feed_index(const dr_campaign_feed *f, int p);
/* (from poll only) hands in the finished trial of position p: its packed row, its series
 * (ts_n samples of DR_SERIES_NCHAN doubles, or NULL) and set-up message (or NULL), all
 * copied. DR_OK; DR_FAIL when p was not handed out, the row is not trial p's, or out of
 * memory. */
dr_rc dr_campaign_feed_put(dr_campaign_feed *f, int p, const void *row, const double *ts, int ts_n, const char *msg);

/* what dr_bench_run measured, for the bench's figures and CSV (analysis/bench_fig.h);
 * NAN where a measurement did not run. The list: X(name, count, unit, x, doc) with x the
 * member whose values the member's are measured against (itself: the member is an x axis) */
#define DR_BENCH_NHEIGHT 6
#define DR_BENCH_NAFTER 5
#define DR_BENCH_NPAPER 4
#define DR_BENCH_NSHORT 5
#define DR_BENCH_ARRAYS(X)                                                                           \
  X(height, DR_BENCH_NHEIGHT, "m", height, "release heights (freefall-15m, after_contact 3 s)")      \
  X(height_ms, DR_BENCH_NHEIGHT, "ms", height, "CPU per trial")                                     \
  X(height_fine, DR_BENCH_NHEIGHT, "-", height, "fine sub-steps per trial")                         \
  X(height_steps, DR_BENCH_NHEIGHT, "-", height, "physics steps per trial")                         \
  X(after, DR_BENCH_NAFTER, "s", after, "sim.after_contact (freefall-15m)")                         \
  X(after_ms, DR_BENCH_NAFTER, "ms", after, "CPU per trial")                                        \
  X(after_fine, DR_BENCH_NAFTER, "-", after, "fine sub-steps per trial")                            \
  X(paper_trials, DR_BENCH_NPAPER, "trials", paper_trials, "paper-table3 campaigns, 2 threads")    \
  X(paper_ms, DR_BENCH_NPAPER, "ms", paper_trials, "wall time per trial")                          \
  X(paper_rss_mb, DR_BENCH_NPAPER, "MB", paper_trials, "peak resident memory of the run")          \
  X(short_trials, DR_BENCH_NSHORT, "trials", short_trials, "short-trial campaigns (0.3 m, 0.05 s after contact)") \
  X(short_ms, DR_BENCH_NSHORT, "ms", short_trials, "wall time per trial")                          \
  X(short_rss_mb, DR_BENCH_NSHORT, "MB", short_trials, "peak resident memory of the run")
/* X(name, unit, doc) */
#define DR_BENCH_SCALARS(X)                                                                          \
  X(ratio, "-", "droprig / bare Bullet, freefall-15m 1 s after contact (CPU)")                       \
  X(speedup, "-", "2-thread speedup of the small campaign")                                         \
  X(paper_table3_s, "s", "paper-table3, 2000 trials, 2 threads")                                    \
  X(big_s, "s", "20,000 trials (10,000 paired draws), 2 threads")                                   \
  X(cores_free, "-", "the free-core check: 2-thread speed / 1-thread speed of a fixed loop")
#define DR_BENCH_DECL_A(name, n, unit, x, doc) double name[n];
#define DR_BENCH_DECL_S(name, unit, doc) double name;
typedef struct dr_bench_data {
  DR_BENCH_ARRAYS(DR_BENCH_DECL_A)
  DR_BENCH_SCALARS(DR_BENCH_DECL_S)
} dr_bench_data;
/* `droprig bench` (bench.c): with the same rig and dt, microseconds per bare Bullet step
 * (dr_phys_step on the rig's world, the trial's own step sequence) vs per droprig step
 * (dr_trial_run time / steps), trials/s of a small campaign of `trials` trials on 1 and 2
 * threads, and the share of campaign time spent in h5log calls. Prints to out and fills *data
 * (may be NULL). DR_OK, or DR_FAIL with err. */
dr_rc dr_bench_run(int trials, FILE *out, dr_bench_data *data, char *err, size_t errlen);

#endif
