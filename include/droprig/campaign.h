/* droprig/campaign.h: a Monte Carlo campaign: load a campaign file, run it into an HDF5 file
 * (or resume a stopped run), merge shard files.
 *
 * Public header (C11, standard headers only; no HDF5 type crosses it). A campaign file is a
 * scenario (droprig/model.h) plus a `campaign:` section (trials, seed, sampling, paired, ...)
 * and a `dispersions:` section (KEY: DIST(...)). Usage:
 *   dr_campaign *c;  dr_campaign_load("config/campaign-paper-table3.yaml", NULL, &c, err, n);
 *   dr_campaign_run_opts o = {.out_path = "out.h5"};   (.resume = 1: continue a stopped run)
 *   dr_rc rc = dr_campaign_execute(c, &o, NULL, err, n);
 *   dr_campaign_free(c);
 * A dr_campaign is opaque here; its fields, the campaign key table, the /trials row packing
 * and the MPI feed are internal (montecarlo/campaign.h). Return codes are dr_rc
 * (droprig/errors.h): a stopped run returns DR_INTERRUPTED / DR_TERMINATED and resumes. */
#ifndef DROPRIG_CAMPAIGN_H
#define DROPRIG_CAMPAIGN_H
#include <stddef.h>
#include <stdint.h>

#include "errors.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dr_campaign dr_campaign;

#define DR_CAMPAIGN_MAX_DRAWS 100000000 /* 2 * draws must fit the I32 index column */

typedef struct dr_campaign_overrides {
  int trials;       /* number of draws; <= 0: campaign.trials */
  int has_seed;
  uint64_t seed;    /* used when has_seed */
  const char *const *sets; /* nsets `key=value` scenario overrides (--set), applied after the */
  int nsets;               /* file's keys, before validation; kept in config_resolved */
} dr_campaign_overrides;

/* reads and validates a campaign file: every key, every dispersion, and the sampled specs
 * of the first draw through dr_spec_validate and dr_model_build. Errors name FILE:LINE and
 * the key. DR_OK, or (*out NULL) DR_BAD_INPUT (the file, a key or a value) / DR_FAIL (out
 * of memory) with err. */
dr_rc dr_campaign_load(const char *path, const dr_campaign_overrides *ov, dr_campaign **out,
                       char *err, size_t errlen);
/* the campaign a file was written by, from its stored attributes only: config_resolved
 * and campaign_resolved are read by the campaign file's reader (dr_config_read_text, the
 * scenario keys, then the campaign and dispersions sections) and kept verbatim, so shards
 * compare by the text they hold. A sweep's combined file (attribute n_designs) gives the
 * campaign of every point at once: point 0's texts, /designs' rows per point (n_designs). DR_OK, or (*out NULL) DR_BAD_INPUT (not a campaign file,
 * or not written by `droprig campaign`) / DR_FAIL (read error, out of memory) with err. */
dr_rc dr_campaign_load_stored(const char *h5path, dr_campaign **out, char *err, size_t errlen);
void dr_campaign_free(dr_campaign *c);

typedef struct dr_campaign_run_opts {
  const char *out_path;
  int threads;              /* <= 0: omp_get_num_procs() */
  int resume, force, quiet;
  int shard_k, shard_n;     /* run indices i with i % shard_n == shard_k; 0/1 = all */
  int progress;             /* 1 always, 0 never, -1 when stderr is a TTY and !quiet */
  int has_max_failed;       /* stop with DR_FAIL when more than max_failed rows of */
  int max_failed;           /* the file have status != ok (the file stays resumable) */
  double checkpoint_s;      /* s between HDF5 checkpoints while running; 0: 30 s; < 0: none */
} dr_campaign_run_opts;

typedef struct dr_campaign_stats {
  int threads;
  int n_todo;               /* trials this run had to do */
  int n_run;                /* trials it ran */
  int n_rows;               /* distinct trials in the file at the end */
  int n_not_ok;             /* rows written by this run with status != ok */
  double wall_s;            /* whole execute, including create/finish */
  double h5_s;              /* time writing: journal appends and fsyncs, HDF5 checkpoints and the final file */
} dr_campaign_stats;

/* runs the campaign into o->out_path (create, or --resume). Returns a dr_rc;
 * err holds the message for anything but OK. stats may be NULL.
 *
 * Crash safety (montecarlo/journal.h): finished trials go to the journal OUT.journal (fsync'ed every
 * flush_every rows); the HDF5 file is built from the journal as OUT.tmp and renamed onto
 * OUT at checkpoints (every checkpoint_s, and when stopped) and at the end, when the
 * journal is removed. Whatever is killed when, OUT is absent or a complete HDF5 file,
 * and --resume continues from the journal (or, without one, from OUT) to the table an
 * uninterrupted run writes. At most the rows since the last journal sync are lost.
 * The journal's flock is the output's lock, taken before anything is touched (--force
 * too); a refused --resume writes nothing; --resume of a finished file does nothing.
 * SIGINT/SIGTERM (dr_campaign_signals_install) stop handing out trials at any phase:
 * the journal is synced, a checkpoint written, and 130/143 returned (finishing, when it
 * was already under way, still completes the file). */
dr_rc dr_campaign_execute(const dr_campaign *c, const dr_campaign_run_opts *o, dr_campaign_stats *stats,
                          char *err, size_t errlen);

/* combines shard files of one campaign (same config text, resolved config and seed) into
 * out: /trials as one run would have written it, /timeseries copied, /summary recomputed.
 * *missing (may be NULL) receives the number of trial indices no input had; unless
 * allow_partial that fails (DR_FAIL, nothing written). Written as out.tmp.PID
 * and renamed into place; root attribute complete = 1 when no trial is missing. Memory: 8
 * bytes per trial index (where its first row is), a block of rows per input, and the
 * /summary columns. */
dr_rc dr_campaign_merge(const char *const *inputs, int n, const char *out, int force, int allow_partial,
                        int *missing, char *err, size_t errlen);

/* SIGINT/SIGTERM handlers that ask a running (or starting) campaign to stop, and SIGXFSZ
 * ignored (a file-size limit then fails a write with EFBIG). Install them before loading
 * the campaign so a signal at any phase ends the same way; dr_campaign_execute installs
 * them itself (for its duration) when nobody did. */
void dr_campaign_signals_install(void);
/* the signal received since, 0 if none */
int dr_campaign_signal(void);
/* stop as if sig had arrived (another MPI rank received it); a signal already set stays */
void dr_campaign_signal_raise(int sig);

#ifdef __cplusplus
}
#endif
#endif
