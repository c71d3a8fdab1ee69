/* campaign_merge.c: `droprig merge`: shards of one campaign combined into one file, read a
 * block of rows at a time (see campaign.h). */
#define _POSIX_C_SOURCE 200809L
#include "campaign_impl.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dr_assert.h"
#include "droprig.h"
#include "summary.h"


/* ------------------------------------------------------------------ merge */

/* one merge input: its /trials read a block at a time, the block last read cached */
typedef struct merge_in {
  dr_h5_trials_reader *rd;
  size_t nrows;
  char *cache;            /* rows [first, first + nc) of the input, room for cap */
  size_t first, nc, cap;
} merge_in;

dr_rc dr_campaign_merge(const char *const *inputs, int n, const char *out, int force, int allow_partial,
                        int *missing, char *err, size_t errlen) {
  if (missing) *missing = 0;
  if (n < 1) {
    snprintf(err, errlen, "merge: no input files");
    return DR_CAMPAIGN_USAGE;
  }
  if (dr_output_check(out, 0, err, errlen) != DR_OK) return DR_CAMPAIGN_USAGE; /* "", a device, a FIFO */
  dr_remove_stale_tmps(out, ".tmp."); /* a killed merge's ALL.h5.tmp.PID */
  struct stat so;
  int out_exists = stat(out, &so) == 0;
  if (out_exists && !force) {
    snprintf(err, errlen, "%s exists; use --force to overwrite it", out);
    return DR_CAMPAIGN_USAGE;
  }
  dr_h5_meta_read first;
  if (dr_h5_read_meta(inputs[0], &first, err, errlen) != 0) return DR_CAMPAIGN_USAGE;
  dr_campaign *c = NULL;
  int rc = DR_CAMPAIGN_USAGE;
  merge_in *in = calloc((size_t)n, sizeof *in);
  dr_schema *sch = malloc(sizeof *sch);
  unsigned char *have = NULL;
  uint64_t *src = NULL;
  char *rows = NULL;
  dr_summary_cols sc;
  int have_sc = 0;
  dr_h5 *h = NULL;
  double run_time = 0;
  char tmp[4096];
  if (!in || !sch) {
    snprintf(err, errlen, "merge: out of memory");
    rc = DR_CAMPAIGN_FAIL;
    goto done;
  }
  if (dr_campaign_load_stored(inputs[0], &c, err, errlen) != 0) goto done;
  for (int i = 0; i < n; i++) {
    struct stat si;
    if (out_exists && stat(inputs[i], &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino) {
      snprintf(err, errlen, "merge: output %s is also an input", out);
      goto done;
    }
    dr_h5_meta_read m;
    if (dr_h5_read_meta(inputs[i], &m, err, errlen) != 0) goto done;
    const char *what = strcmp(m.config_yaml, first.config_yaml) ? "config_yaml (campaign file text)"
                       : m.seed != first.seed                   ? "seed"
                       : m.n_trials != first.n_trials           ? "n_trials"
                                                                : NULL;
    dr_h5_meta_read_free(&m);
    if (what) {
      snprintf(err, errlen, "merge: %s and %s are not shards of one campaign: their %s differ", inputs[0],
               inputs[i], what);
      goto done;
    }
    const char *which;
    int eq = dr_campaign_file_same_resolved(c, inputs[i], &which, err, errlen);
    if (eq <= 0) {
      if (eq == 0)
        snprintf(err, errlen, "merge: %s and %s are not shards of one campaign: their %s differ", inputs[0],
                 inputs[i], which);
      goto done;
    }
    if (dr_h5_trials_open(inputs[i], sch, &in[i].rd, &in[i].nrows, err, errlen) != 0) goto done;
    if (!dr_schema_equal(sch, &c->schema)) {
      snprintf(err, errlen, "merge: %s: /trials columns differ from %s's campaign (another droprig version?)",
               inputs[i], inputs[0]);
      goto done;
    }
    double t;
    char e2[256];
    if (dr_h5_read_attr_f64(inputs[i], "/", "run_time_s", &t, e2, sizeof e2) == 0) run_time += t;
  }
  rc = DR_CAMPAIGN_FAIL;
  /* which trials the inputs hold, before anything is written: src[ix] = the first row of ix
     (input order, then file order: dr_rows_sort_dedupe's choice), read a block at a time */
  size_t rsz = c->schema.row_size, blk = DR_WRITE_BLOCK / rsz > 0 ? DR_WRITE_BLOCK / rsz : 1;
  size_t iblk = blk / (size_t)n > 16 ? blk / (size_t)n : 16; /* rows cached per input */
  int distinct = 0;
  if (!(have = calloc((size_t)(c->n_trials ? c->n_trials : 1), 1)) ||
      !(src = calloc((size_t)(c->n_trials ? c->n_trials : 1), sizeof *src)) || !(rows = malloc(blk * rsz))) {
    snprintf(err, errlen, "merge: out of memory");
    goto done;
  }
  for (int i = 0; i < n; i++) {
    if (!(in[i].cache = malloc(iblk * rsz))) {
      snprintf(err, errlen, "merge: out of memory");
      goto done;
    }
    in[i].cap = iblk;
    if (in[i].nrows >= UINT32_MAX) {
      snprintf(err, errlen, "merge: %s: too many rows (%zu)", inputs[i], in[i].nrows);
      goto done;
    }
    for (size_t at = 0; at < in[i].nrows; at += blk) {
      size_t m = in[i].nrows - at < blk ? in[i].nrows - at : blk;
      if (dr_h5_trials_read(in[i].rd, at, m, rows, err, errlen) != 0) goto done;
      for (size_t r = 0; r < m; r++) {
        int ix = *dr_row_i32(&c->schema, rows, r, 0);
        if (ix >= 0 && ix < c->n_trials && !src[ix]) {
          src[ix] = ((uint64_t)i << 32 | (uint64_t)(at + r)) + 1;
          distinct++;
        }
      }
    }
  }
  {
    if (missing) *missing = c->n_trials - distinct;
    if (distinct < c->n_trials && !allow_partial) {
      int first = 0;
      while (first < c->n_trials && src[first]) first++;
      snprintf(err, errlen, "merge: %d of %d trials are in none of the inputs (first missing: trial %d; a shard "
               "missing or unfinished?); nothing written. --allow-partial merges them anyway",
               c->n_trials - distinct, c->n_trials, first);
      goto done;
    }
  }
  /* built under a temporary name, renamed into place when complete */
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld", out, (long)getpid());
  dr_h5_meta meta = {dr_version(), c->config_yaml, c->seed, c->n_trials, "0/1", NULL};
  if (dr_h5_create(tmp, 1, &meta, &c->schema, &h, err, errlen) != 0) goto done;
  if (dr_campaign_write_root_attrs(h, c, err, errlen) != 0) goto bad;
  /* the rows by index, appended a block at a time (in order: dr_h5_finish rewrites nothing),
     and the /summary columns from the same blocks */
  if (dr_summary_cols_init(&sc, &c->schema, (size_t)distinct) != 0) {
    snprintf(err, errlen, "merge: out of memory for the /summary columns");
    goto bad;
  }
  have_sc = 1;
  {
    size_t put = 0, nb = 0;
    for (int ix = 0; ix < c->n_trials; ix++) {
      if (src[ix]) {
        merge_in *mi = &in[(src[ix] - 1) >> 32];
        size_t r = (size_t)((src[ix] - 1) & 0xffffffffu);
        if (r < mi->first || r >= mi->first + mi->nc) { /* shards are sorted: each block read once */
          mi->first = r;
          mi->nc = mi->nrows - r < mi->cap ? mi->nrows - r : mi->cap;
          if (dr_h5_trials_read(mi->rd, mi->first, mi->nc, mi->cache, err, errlen) != 0) goto bad;
        }
        memcpy(rows + nb * rsz, mi->cache + (r - mi->first) * rsz, rsz);
        nb++;
      }
      if (nb && (nb == blk || ix == c->n_trials - 1)) {
        if (dr_h5_append(h, rows, nb, err, errlen) != 0) goto bad;
        dr_summary_cols_put(&sc, &c->schema, rows, put, nb);
        put += nb;
        nb = 0;
      }
    }
    DR_ASSERT(put == (size_t)distinct);
  }
  for (int i = 0; i < n; i++) {
    int *idx = NULL, nts = 0;
    if (dr_h5_list_timeseries(inputs[i], &idx, &nts, err, errlen) != 0) goto bad;
    for (int k = 0; k < nts; k++) {
      if (idx[k] < 0 || idx[k] >= c->n_trials || have[idx[k]]) continue;
      dr_h5_timeseries ts;
      if (dr_h5_read_timeseries(inputs[i], idx[k], &ts, err, errlen) != 0 ||
          dr_h5_write_timeseries(h, idx[k], ts.nsamples, ts.nchan, ts.data, (const char *const *)ts.names,
                                 (const char *const *)ts.units, err, errlen) != 0) {
        dr_h5_timeseries_free(&ts);
        free(idx);
        goto bad;
      }
      dr_h5_timeseries_free(&ts);
      have[idx[k]] = 1;
    }
    free(idx);
  }
  {
    if (dr_summary_write_input(h, &c->schema, &sc.in, c->paired, err, errlen) != 0) goto bad;
    int complete = distinct == c->n_trials;
    char mf[4096];
    size_t len = 0;
    mf[0] = '\0';
    for (int i = 0; i < n && len < sizeof mf - 2; i++)
      len += (size_t)snprintf(mf + len, sizeof mf - len, "%s%s", i ? "\n" : "", inputs[i]);
    if (dr_h5_write_attr_str(h, "/", "merged_from", mf, err, errlen) != 0 ||
        dr_h5_write_attr_f64(h, "/", "run_time_s", run_time, err, errlen) != 0 ||
        dr_h5_write_attr_int(h, "/", "complete", complete, err, errlen) != 0)
      goto bad;
  }
  {
    dr_h5 *hh = h;
    h = NULL;
    if (dr_h5_finish(hh, err, errlen) != 0) {
      unlink(tmp);
      goto done;
    }
  }
  if (dr_h5_commit(tmp, out, err, errlen) != 0) goto done;
  rc = DR_CAMPAIGN_OK;
  goto done;
bad:
  dr_h5_close(h);
  h = NULL;
  unlink(tmp); /* no half-merged file */
done:
  if (in)
    for (int i = 0; i < n; i++) {
      dr_h5_trials_close(in[i].rd);
      free(in[i].cache);
    }
  free(in);
  if (have_sc) dr_summary_cols_free(&sc);
  free(rows);
  free(src);
  free(sch);
  free(have);
  dr_campaign_free(c);
  dr_h5_meta_read_free(&first);
  return rc;
}
