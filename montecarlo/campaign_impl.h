/* campaign_impl.h: what the campaign files share inside montecarlo/ (campaign_load.c,
 * campaign_run.c, campaign_resume.c, campaign_merge.c); not part of the library's API. */
#ifndef DR_CAMPAIGN_IMPL_H
#define DR_CAMPAIGN_IMPL_H
#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "campaign.h"
#include "journal.h"

#define DR_WRITE_BLOCK (1 << 18) /* bytes of rows read back from the journal per /trials append */

/* a stored series in the journal */
typedef struct ts_ref {
  int index, nsamples, nchan;
  uint64_t offset;  /* payload offset of the DR_JREC_SERIES record */
} ts_ref;

/* where the journal holds everything: in memory only the offset of each trial's row and
 * the list of stored series; the rows themselves are read back from the journal when the
 * HDF5 file is built (campaign_run.c), so memory does not grow with the row size */
typedef struct run_state {
  const dr_campaign *c;
  dr_journal *j;
  const char *out;      /* output path */
  char tmp[4096];       /* OUT.tmp: where the HDF5 file is built */
  char shard[32];
  char created[40];     /* creation time of the campaign (first run), ISO-8601 */
  uint64_t *row_off;    /* [n_trials]: journal payload offset of the index's first journalled
                           row (the one the file keeps, as dr_rows_sort_dedupe), 0: none yet */
  int n_distinct, n_failed; /* distinct rows, rows with status != ok */
  ts_ref *ts;
  size_t nts, tscap;
  int have_meta;        /* scan: the journal's META record matched */
} run_state;

/* ---- campaign_load.c */
int dr_campaign_cmp_int(const void *a, const void *b); /* qsort / bsearch of ints */
/* 1 when the texts (cfg, camp) stored in `where` are campaign c's scenario and settings,
 * 0 if not (*which: the attribute that differs), -1 when they do not read (err) */
int dr_campaign_same_resolved(const dr_campaign *c, const char *where, const char *cfg, const char *camp,
                              const char **which, char *err, size_t errlen);

/* ---- campaign_run.c */
/* NULL when the packed row is one this campaign writes for its trial index (in range): its
 * status a DR_STATUS_*, draw, device, cfg_* and p_* the trial's own inputs bit for bit, an ok
 * trial's fall_time and impact_speed finite; else the name of the first column that is not
 * (what journal rows get from their checksum, for rows read from a file) */
const char *dr_campaign_row_check(const dr_campaign *c, const void *row);
/* the root attributes config_resolved and campaign_resolved of c */
int dr_campaign_write_root_attrs(dr_h5 *h, const dr_campaign *c, char *err, size_t errlen);

/* ---- campaign_resume.c */
/* dr_campaign_same_resolved over the config_resolved and campaign_resolved attributes of path */
int dr_campaign_file_same_resolved(const dr_campaign *c, const char *path, const char **which, char *err,
                                   size_t errlen);
/* distinct trial indices in /trials of path (a finished file); -1 when it does not read as
 * this campaign's table (err) */
int dr_campaign_file_distinct_rows(const dr_campaign *c, const char *path, char *err, size_t errlen);
/* opens (or starts) the journal of o->out_path into rs (rs->c, out, shard set); returns
 * DR_CAMPAIGN_OK, or a code with err when the run must not start. *noop = 1: --resume of a
 * finished file, nothing to do. */
int dr_run_open(run_state *rs, const dr_campaign_run_opts *o, int *noop, char *err, size_t errlen);
/* journals one trial's series (before its row: a journalled row implies its series) */
int dr_run_journal_series(run_state *rs, int index, int nsamples, const double *data, char *err, size_t errlen);
/* journals one packed row */
int dr_run_journal_row(run_state *rs, const void *row, char *err, size_t errlen);
void dr_run_free(run_state *rs);

/* signal handlers for one execute: installed unless the caller did (dr_campaign_signals_install),
 * then the caller's restored */
typedef struct dr_campaign_sigsave {
  int own;
  struct sigaction old_int, old_term;
} dr_campaign_sigsave;
void dr_campaign_signals_begin(dr_campaign_sigsave *s);
void dr_campaign_signals_end(const dr_campaign_sigsave *s);

#endif
