/* campaign_resume.c: the journal of a running campaign (its META record, rows and series),
 * --resume (from the journal, or from an unfinished HDF5 file without one), opening a run's
 * journal, and the SIGINT/SIGTERM handlers. See campaign.h and journal.h. */
#define _POSIX_C_SOURCE 200809L
#include "campaign_impl.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dr_assert.h"
#include "droprig.h"

static void iso_now(char *buf, size_t len) {
  time_t t = time(NULL);
  struct tm tm;
  if (gmtime_r(&t, &tm) == NULL || strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
    snprintf(buf, len, "1970-01-01T00:00:00Z");
}

/* notes a journalled row (payload at off, never 0: the file magic comes first); the
 * first row of an index is the one kept */
static void rs_add_row(run_state *rs, const void *row, uint64_t off) {
  const dr_schema *s = &rs->c->schema;
  int index = *dr_row_i32(s, (void *)row, 0, 0);
  DR_ASSERT(off > 0 && index >= 0 && index < rs->c->n_trials);
  if (!rs->row_off[index]) {
    rs->row_off[index] = off;
    rs->n_distinct++;
    if (*dr_row_i32(s, (void *)row, 0, 1) != DR_STATUS_OK) rs->n_failed++;
  }
}

static int rs_add_ts(run_state *rs, int index, int nsamples, int nchan, uint64_t off, char *err, size_t errlen) {
  if (rs->nts == rs->tscap) {
    size_t cap = rs->tscap ? 2 * rs->tscap : 64;
    ts_ref *t = realloc(rs->ts, cap * sizeof *t);
    if (!t) {
      snprintf(err, errlen, "%s: out of memory", rs->out);
      return -1;
    }
    rs->ts = t;
    rs->tscap = cap;
  }
  rs->ts[rs->nts++] = (ts_ref){index, nsamples, nchan, off};
  return 0;
}

/* journal META payload: length-prefixed strings, then seed, n_trials, row_size */
#define META_NSTR 7
enum { M_VERSION, M_YAML, M_RESOLVED, M_CAMPAIGN, M_SHARD, M_CREATED, M_SCHEMA };

static char *schema_signature(const dr_schema *s) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  for (int i = 0; i < s->ncols; i++) fprintf(f, "%s:%d:%d\n", s->cols[i].name, s->cols[i].type, s->cols[i].count);
  fclose(f);
  return buf;
}

static int journal_meta(run_state *rs, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  char *sig = schema_signature(&c->schema);
  const char *str[META_NSTR] = {dr_version(), c->config_yaml, c->config_resolved, c->campaign_resolved, rs->shard,
                                rs->created, sig};
  size_t n = 8 + 4 + 4;
  for (int i = 0; i < META_NSTR; i++) n += 4 + (str[i] ? strlen(str[i]) : 0);
  char *p = malloc(n), *q = p;
  if (!p || !sig) {
    free(p);
    free(sig);
    snprintf(err, errlen, "%s: out of memory", rs->out);
    return -1;
  }
  for (int i = 0; i < META_NSTR; i++) {
    uint32_t l = str[i] ? (uint32_t)strlen(str[i]) : 0;
    memcpy(q, &l, 4);
    if (l) memcpy(q + 4, str[i], l);
    q += 4 + l;
  }
  uint64_t seed = c->seed;
  int32_t nt = c->n_trials;
  uint32_t rsz = (uint32_t)c->schema.row_size;
  memcpy(q, &seed, 8);
  memcpy(q + 8, &nt, 4);
  memcpy(q + 12, &rsz, 4);
  int rc = dr_journal_append(rs->j, DR_JREC_META, 0, p, n, NULL, err, errlen);
  free(p);
  free(sig);
  return rc;
}

/* compares a journal META record with this run; 0 same campaign, -1 (err) */
/* dr_campaign_same_resolved over the journal META strings (not NUL-terminated) */
static int meta_same_resolved(const dr_campaign *c, const char *jp, const char *const *str, const uint32_t *len,
                              const char **which, char *err, size_t errlen) {
  char *cfg = malloc((size_t)len[M_RESOLVED] + 1), *camp = malloc((size_t)len[M_CAMPAIGN] + 1);
  int rc = -1;
  if (!cfg || !camp) {
    snprintf(err, errlen, "%s: out of memory", jp);
  } else {
    memcpy(cfg, str[M_RESOLVED], len[M_RESOLVED]);
    cfg[len[M_RESOLVED]] = '\0';
    memcpy(camp, str[M_CAMPAIGN], len[M_CAMPAIGN]);
    camp[len[M_CAMPAIGN]] = '\0';
    rc = dr_campaign_same_resolved(c, jp, cfg, camp, which, err, errlen);
  }
  free(cfg);
  free(camp);
  return rc;
}

static int check_meta(run_state *rs, const dr_jrec *r, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  const char *jp = dr_journal_path(rs->j);
  const char *p = r->data, *end = p + r->len;
  const char *str[META_NSTR];
  uint32_t len[META_NSTR];
  for (int i = 0; i < META_NSTR; i++) {
    if (end - p < 4) goto bad;
    memcpy(&len[i], p, 4);
    if ((uint64_t)(end - p - 4) < len[i]) goto bad;
    str[i] = p + 4;
    p += 4 + len[i];
  }
  if (end - p != 16) goto bad;
  uint64_t seed;
  int32_t nt;
  uint32_t rsz;
  memcpy(&seed, p, 8);
  memcpy(&nt, p + 8, 4);
  memcpy(&rsz, p + 12, 4);
#define SAME(i, s) (len[i] == strlen(s) && memcmp(str[i], s, len[i]) == 0)
  char *sig = schema_signature(&c->schema);
  int rc = -1, same;
  const char *which;
  if (!sig) snprintf(err, errlen, "%s: out of memory", jp);
  else if (!SAME(M_YAML, c->config_yaml))
    snprintf(err, errlen, "%s: --resume: the unfinished run was started from a different campaign config "
             "(its config_yaml differs from %s)", rs->out, c->source);
  else if (seed != c->seed)
    snprintf(err, errlen, "%s: --resume: the unfinished run has seed %llu, this run seed %llu", rs->out,
             (unsigned long long)seed, (unsigned long long)c->seed);
  else if (nt != c->n_trials)
    snprintf(err, errlen, "%s: --resume: the unfinished run has n_trials %d, this run %d (same --trials?)", rs->out,
             (int)nt, c->n_trials);
  else if (!SAME(M_SHARD, rs->shard))
    snprintf(err, errlen, "%s: --resume: the unfinished run is shard %.*s, this run shard %s", rs->out,
             (int)len[M_SHARD], str[M_SHARD], rs->shard);
  else if ((same = meta_same_resolved(c, jp, str, len, &which, err, errlen)) <= 0) {
    if (same == 0)
      snprintf(err, errlen, "%s: --resume: the stored %s differs from this run's (an included file changed?); "
               "start a new file instead", rs->out, which);
  } else if (!SAME(M_SCHEMA, sig) || rsz != c->schema.row_size)
    snprintf(err, errlen, "%s: --resume: the unfinished run has other /trials columns (another droprig "
             "version?); start a new file instead", rs->out);
  else {
    snprintf(rs->created, sizeof rs->created, "%.*s", (int)(len[M_CREATED] < 39 ? len[M_CREATED] : 39),
             str[M_CREATED]);
    rc = 0;
  }
#undef SAME
  free(sig);
  return rc;
bad:
  snprintf(err, errlen, "%s: damaged campaign journal (bad META record)", jp);
  return -1;
}

typedef struct scan_ctx {
  run_state *rs;
  char *err;
  size_t errlen;
} scan_ctx;

/* 2: mismatch or damage (bad input), 1: out of memory */
static int scan_record(void *user, const dr_jrec *r) {
  scan_ctx *sc = user;
  run_state *rs = sc->rs;
  const dr_campaign *c = rs->c;
  if (r->type == DR_JREC_META) {
    if (rs->have_meta) return 0;
    if (check_meta(rs, r, sc->err, sc->errlen) != 0) return 2;
    rs->have_meta = 1;
    return 0;
  }
  if (!rs->have_meta) {
    snprintf(sc->err, sc->errlen, "%s: damaged campaign journal: its first record (the campaign's identity) does "
             "not read, so the trials after it cannot be checked against this campaign; nothing was changed. Move "
             "the journal away: --resume then continues from %s's last checkpoint (if any), --force starts over",
             dr_journal_path(rs->j), rs->out);
    return 2;
  }
  if (r->index < 0 || r->index >= c->n_trials) {
    snprintf(sc->err, sc->errlen, "%s: campaign journal record for trial %d outside [0, %d)", dr_journal_path(rs->j),
             r->index, c->n_trials);
    return 2;
  }
  if (r->type == DR_JREC_ROW) {
    if (r->len != c->schema.row_size || *dr_row_i32(&c->schema, (void *)r->data, 0, 0) != r->index) {
      snprintf(sc->err, sc->errlen, "%s: damaged campaign journal (row of trial %d)", dr_journal_path(rs->j),
               r->index);
      return 2;
    }
    rs_add_row(rs, r->data, r->offset);
    return 0;
  }
  int32_t ns = 0, nc = 0;
  if (r->len >= 8) {
    memcpy(&ns, r->data, 4);
    memcpy(&nc, (const char *)r->data + 4, 4);
  }
  if (r->len < 8 || ns < 1 || nc != DR_SERIES_NCHAN || r->len != 8 + (uint64_t)ns * (uint64_t)nc * 8) {
    snprintf(sc->err, sc->errlen, "%s: damaged campaign journal (series of trial %d)", dr_journal_path(rs->j),
             r->index);
    return 2;
  }
  return rs_add_ts(rs, r->index, ns, nc, r->offset + 8, sc->err, sc->errlen) ? 1 : 0;
}

/* queues one trial's series (before its row: a journalled row implies its series) */
int dr_run_journal_series(run_state *rs, int index, int nsamples, const double *data, char *err, size_t errlen) {
  size_t n = 8 + (size_t)nsamples * DR_SERIES_NCHAN * sizeof(double);
  char *p = malloc(n);
  if (!p) {
    snprintf(err, errlen, "%s: out of memory for the series of trial %d", rs->out, index);
    return -1;
  }
  int32_t ns = nsamples, nc = DR_SERIES_NCHAN;
  memcpy(p, &ns, 4);
  memcpy(p + 4, &nc, 4);
  memcpy(p + 8, data, n - 8);
  uint64_t off;
  int rc = dr_journal_append(rs->j, DR_JREC_SERIES, index, p, n, &off, err, errlen);
  free(p);
  if (rc == 0) rc = rs_add_ts(rs, index, nsamples, DR_SERIES_NCHAN, off + 8, err, errlen);
  return rc;
}

int dr_run_journal_row(run_state *rs, const void *row, char *err, size_t errlen) {
  const dr_schema *s = &rs->c->schema;
  int index = *dr_row_i32(s, (void *)row, 0, 0);
  uint64_t off;
  if (dr_journal_append(rs->j, DR_JREC_ROW, index, row, s->row_size, &off, err, errlen) != 0) return -1;
  rs_add_row(rs, row, off);
  return 0;
}

/* dr_campaign_same_resolved over the config_resolved and campaign_resolved attributes of path */
int dr_campaign_file_same_resolved(const dr_campaign *c, const char *path, const char **which, char *err,
                                   size_t errlen) {
  char *cfg = NULL, *camp = NULL;
  int rc = -1;
  if (dr_h5_read_attr_str(path, "/", "config_resolved", &cfg, err, errlen) == 0 &&
      dr_h5_read_attr_str(path, "/", "campaign_resolved", &camp, err, errlen) == 0)
    rc = dr_campaign_same_resolved(c, path, cfg, camp, which, err, errlen);
  free(cfg);
  free(camp);
  return rc;
}

/* --resume from the HDF5 file alone (no journal): it must belong to this very campaign */
static int check_resume(const dr_campaign *c, const char *path, const char *shard, char *created, size_t clen,
                        char *err, size_t errlen) {
  dr_h5_meta_read m;
  if (dr_h5_read_meta(path, &m, err, errlen) != 0) return -1;
  int rc = 0;
  if (strcmp(m.config_yaml, c->config_yaml) != 0)
    snprintf(err, errlen, "%s: --resume: the file was written from a different campaign config "
             "(its config_yaml differs from %s)", path, c->source), rc = -1;
  else if (m.seed != c->seed)
    snprintf(err, errlen, "%s: --resume: the file has seed %llu, this run seed %llu", path,
             (unsigned long long)m.seed, (unsigned long long)c->seed), rc = -1;
  else if (m.n_trials != c->n_trials)
    snprintf(err, errlen, "%s: --resume: the file has n_trials %d, this run %d (same --trials?)", path,
             m.n_trials, c->n_trials), rc = -1;
  else if (strcmp(m.shard, shard) != 0)
    snprintf(err, errlen, "%s: --resume: the file is shard %s, this run shard %s", path, m.shard, shard), rc = -1;
  if (rc == 0) snprintf(created, clen, "%s", m.created);
  dr_h5_meta_read_free(&m);
  if (rc) return -1;
  const char *which;
  int eq = dr_campaign_file_same_resolved(c, path, &which, err, errlen);
  if (eq == 0)
    snprintf(err, errlen, "%s: --resume: the stored %s differs from this run's (an included file "
             "changed?); start a new file instead", path, which);
  return eq == 1 ? 0 : -1;
}

/* 1 when the HDF5 file at path is a finished campaign file (complete = 1; files of
 * droprig before the journal: run_time_s present), 0 if not */
static int file_complete(const char *path) {
  double v;
  char e[512];
  if (dr_h5_read_attr_f64(path, "/", "complete", &v, e, sizeof e) == 0) return v == 1;
  return dr_h5_read_attr_f64(path, "/", "run_time_s", &v, e, sizeof e) == 0;
}

/* marks in has[n_trials] the trial indices of the n rows behind rd (schema fs), reading blk
 * rows at a time into rows, and counts the newly marked ones in *count (also those before a
 * read error); 0, or -1 on a read error (err) */
static int mark_file_indices(dr_h5_trials_reader *rd, const dr_schema *fs, size_t n, size_t blk, char *rows,
                             unsigned char *has, int n_trials, int *count, char *err, size_t errlen) {
  for (size_t at = 0; at < n; at += blk) {
    size_t m = n - at < blk ? n - at : blk;
    if (dr_h5_trials_read(rd, at, m, rows, err, errlen) != 0) return -1;
    for (size_t i = 0; i < m; i++) {
      int ix = *dr_row_i32(fs, rows, i, 0);
      if (ix >= 0 && ix < n_trials && !has[ix]) {
        has[ix] = 1;
        (*count)++;
      }
    }
  }
  return 0;
}

/* distinct trial indices in /trials of path (a finished file: its rows), read a block at a
 * time; -1 when it does not read as a campaign table (err) */
int dr_campaign_file_distinct_rows(const dr_campaign *c, const char *path, char *err, size_t errlen) {
  dr_schema *fs = malloc(sizeof *fs);
  dr_h5_trials_reader *rd = NULL;
  unsigned char *has = calloc((size_t)(c->n_trials ? c->n_trials : 1), 1);
  char *rows = NULL;
  size_t n = 0;
  int count = -1;
  if (!fs || !has) {
    snprintf(err, errlen, "%s: out of memory", path);
  } else if (dr_h5_trials_open(path, fs, &rd, &n, err, errlen) == 0) {
    { /* an older droprig's finished file may have fewer columns: its own schema reads it */
      size_t blk = DR_WRITE_BLOCK / fs->row_size > 0 ? DR_WRITE_BLOCK / fs->row_size : 1;
      count = 0;
      if (!(rows = malloc(blk * fs->row_size)) ||
          mark_file_indices(rd, fs, n, blk, rows, has, c->n_trials, &count, err, errlen) != 0)
        count = -1;
    }
  }
  dr_h5_trials_close(rd);
  free(rows);
  free(has);
  free(fs);
  return count;
}

/* --resume of an unfinished file without a journal (written by droprig before the
 * journal, or its journal deleted): the journal is seeded from the file's rows + series.
 * The file is read a block of rows at a time: first which indices have a row, then the
 * series of those (journalled and synced first: a journalled row implies its series), then
 * the first row of each index in file order (dr_rows_sort_dedupe's choice), synced per
 * block, so the journal's queue holds one block, not the file. */
static int seed_from_file(run_state *rs, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  dr_schema *fs = malloc(sizeof *fs);
  dr_h5_trials_reader *rd = NULL;
  char *rows = NULL;
  unsigned char *has = NULL;
  size_t n = 0, rsz = c->schema.row_size, blk = DR_WRITE_BLOCK / rsz > 0 ? DR_WRITE_BLOCK / rsz : 1;
  int *idx = NULL, nts = 0, rc = DR_CAMPAIGN_USAGE, nbad = 0;
  char first_bad[160] = "";
  if (!fs) {
    snprintf(err, errlen, "%s: out of memory", rs->out);
    return DR_CAMPAIGN_FAIL;
  }
  if (dr_h5_trials_open(rs->out, fs, &rd, &n, err, errlen) != 0) goto done;
  if (!dr_schema_equal(fs, &c->schema)) {
    snprintf(err, errlen, "%s: --resume: /trials columns differ from this campaign's (another droprig version?)",
             rs->out);
    goto done;
  }
  if (dr_h5_list_timeseries(rs->out, &idx, &nts, err, errlen) != 0) goto done;
  rc = DR_CAMPAIGN_FAIL;
  if (blk > n) blk = n ? n : 1;
  if (!(rows = malloc(blk * rsz)) || !(has = calloc((size_t)(c->n_trials ? c->n_trials : 1), 1))) {
    snprintf(err, errlen, "%s: out of memory", rs->out);
    goto done;
  }
  int present = 0;
  if (mark_file_indices(rd, &c->schema, n, blk, rows, has, c->n_trials, &present, err, errlen) != 0) {
    rc = DR_CAMPAIGN_USAGE;
    goto done;
  }
  for (int k = 0; k < nts; k++) {
    if (idx[k] < 0 || idx[k] >= c->n_trials || !has[idx[k]]) continue;
    dr_h5_timeseries ts;
    if (dr_h5_read_timeseries(rs->out, idx[k], &ts, err, errlen) != 0) {
      rc = DR_CAMPAIGN_USAGE;
      goto done;
    }
    if (ts.nchan != DR_SERIES_NCHAN) {
      snprintf(err, errlen, "%s: --resume: /timeseries/%d has %d columns, this droprig stores %d (another droprig "
               "version, or not its file?); start a new file instead", rs->out, idx[k], ts.nchan, DR_SERIES_NCHAN);
      dr_h5_timeseries_free(&ts);
      rc = DR_CAMPAIGN_USAGE;
      goto done;
    }
    int bad = dr_run_journal_series(rs, idx[k], ts.nsamples, ts.data, err, errlen) != 0;
    dr_h5_timeseries_free(&ts);
    if (bad) goto done;
  }
  if (dr_journal_sync(rs->j, err, errlen) != 0) goto done;
  for (size_t at = 0; at < n; at += blk) {
    size_t m = n - at < blk ? n - at : blk;
    if (dr_h5_trials_read(rd, at, m, rows, err, errlen) != 0) {
      rc = DR_CAMPAIGN_USAGE;
      goto done;
    }
    for (size_t i = 0; i < m; i++) {
      int ix = *dr_row_i32(&c->schema, rows, i, 0);
      if (ix < 0 || ix >= c->n_trials || rs->row_off[ix]) continue; /* fill row, or a later copy */
      const char *col = dr_campaign_row_check(c, rows + i * rsz);
      if (col) { /* not what this campaign wrote for trial ix: dropped, the trial runs again */
        if (!nbad++) snprintf(first_bad, sizeof first_bad, "row %zu, trial %d: column %s", at + i, ix, col);
        continue;
      }
      if (dr_run_journal_row(rs, rows + i * rsz, err, errlen) != 0) goto done;
    }
    if (dr_journal_sync(rs->j, err, errlen) != 0) goto done;
  }
  rc = dr_journal_sync(rs->j, err, errlen) == 0 ? DR_CAMPAIGN_OK : DR_CAMPAIGN_FAIL;
  if (nbad)
    fprintf(stderr, "droprig campaign: warning: %s: %d rows of /trials are not what this campaign writes for their "
            "trial (first: %s): dropped, those trials run again. The file was altered or damaged\n", rs->out, nbad,
            first_bad);
done:
  dr_h5_trials_close(rd);
  free(has);
  free(rows);
  free(idx);
  free(fs);
  return rc;
}

static volatile sig_atomic_t dr_campaign_sig = 0;
static int dr_campaign_handlers = 0;

static void on_signal(int sig) { dr_campaign_sig = sig; }

void dr_campaign_signals_install(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND; /* a second signal kills at once; the journal is still valid */
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGXFSZ, SIG_IGN); /* a file-size limit: write() fails with EFBIG, reported as such */
  dr_campaign_handlers = 1;
}

int dr_campaign_signal(void) { return dr_campaign_sig; }

void dr_campaign_signal_raise(int sig) {
  if (!dr_campaign_sig) dr_campaign_sig = sig;
}

void dr_campaign_signals_begin(dr_campaign_sigsave *s) {
  s->own = !dr_campaign_handlers;
  if (s->own) {
    sigaction(SIGINT, NULL, &s->old_int);
    sigaction(SIGTERM, NULL, &s->old_term);
    dr_campaign_sig = 0;
    dr_campaign_signals_install();
  }
}

void dr_campaign_signals_end(const dr_campaign_sigsave *s) {
  if (s->own) {
    sigaction(SIGINT, &s->old_int, NULL);
    sigaction(SIGTERM, &s->old_term, NULL);
    dr_campaign_handlers = 0;
  }
}

void dr_run_free(run_state *rs) {
  free(rs->row_off);
  free(rs->ts);
  rs->row_off = NULL;
  rs->ts = NULL;
}

/* opens (or starts) the journal of o->out_path; returns DR_CAMPAIGN_OK, or a code with
 * err when the run must not start. *noop = 1: --resume of a finished file, nothing to do. */
int dr_run_open(run_state *rs, const dr_campaign_run_opts *o, int *noop, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  const char *path = rs->out;
  char jpath[4096];
  *noop = 0;
  if (strlen(path) + 16 > sizeof jpath) {
    snprintf(err, errlen, "%s: output path too long", path);
    return DR_CAMPAIGN_USAGE;
  }
  snprintf(jpath, sizeof jpath, "%s.journal", path);
  snprintf(rs->tmp, sizeof rs->tmp, "%s.tmp", path);
  struct stat sb;
  int out_exists = stat(path, &sb) == 0;
  if (out_exists && S_ISDIR(sb.st_mode)) {
    snprintf(err, errlen, "%s is a directory, not a campaign file", path);
    return DR_CAMPAIGN_USAGE;
  }
  if (dr_output_check(path, 0, err, errlen) != DR_OK) return DR_CAMPAIGN_USAGE; /* a device, a FIFO */
  if (!(rs->row_off = calloc((size_t)(c->n_trials ? c->n_trials : 1), sizeof *rs->row_off))) {
    snprintf(err, errlen, "%s: out of memory for %d trials", path, c->n_trials);
    return DR_CAMPAIGN_FAIL;
  }
  int created = 0;
  if (!o->resume) {
    if (out_exists && !o->force) {
      snprintf(err, errlen, "%s exists; use --force to overwrite it (or --resume to continue it)", path);
      return DR_CAMPAIGN_USAGE;
    }
    if (!o->force && stat(jpath, &sb) == 0) {
      snprintf(err, errlen, "%s: an unfinished run of a campaign is journalled in %s; use --resume to "
               "continue it or --force to start over", path, jpath);
      return DR_CAMPAIGN_USAGE;
    }
    /* the lock first: --force must not touch a file another campaign is writing */
    int r = dr_journal_open(jpath, 1, &rs->j, &created, err, errlen);
    if (r != 0) return DR_CAMPAIGN_USAGE;
    iso_now(rs->created, sizeof rs->created);
    unlink(rs->tmp);
    if (o->force) unlink(path);
    if (dr_journal_reset(rs->j, err, errlen) != 0 || journal_meta(rs, err, errlen) != 0 ||
        dr_journal_sync(rs->j, err, errlen) != 0) {
      dr_journal_close(rs->j, 1);
      rs->j = NULL;
      return DR_CAMPAIGN_FAIL;
    }
    return DR_CAMPAIGN_OK;
  }
  dr_rc r = dr_journal_open(jpath, 0, &rs->j, NULL, err, errlen);
  if (r != DR_OK) return DR_CAMPAIGN_USAGE;
  if (!rs->j) { /* no journal: the HDF5 file is all there is */
    if (!out_exists) {
      snprintf(err, errlen, "%s: --resume: no such file (run without --resume to start the campaign)", path);
      return DR_CAMPAIGN_USAGE;
    }
    if (check_resume(c, path, rs->shard, rs->created, sizeof rs->created, err, errlen) != 0) return DR_CAMPAIGN_USAGE;
    if (file_complete(path)) {
      *noop = 1;
      return DR_CAMPAIGN_OK;
    }
    if ((r = dr_journal_open(jpath, 1, &rs->j, &created, err, errlen)) != 0) return DR_CAMPAIGN_USAGE;
    if (!rs->created[0]) iso_now(rs->created, sizeof rs->created);
    unlink(rs->tmp);
    int rc = DR_CAMPAIGN_FAIL;
    if (dr_journal_reset(rs->j, err, errlen) == 0 && journal_meta(rs, err, errlen) == 0)
      rc = seed_from_file(rs, err, errlen);
    if (rc != DR_CAMPAIGN_OK) {
      dr_journal_close(rs->j, 1);
      rs->j = NULL;
    }
    return rc;
  }
  /* the journal: validate everything before writing anything */
  scan_ctx sc = {rs, err, errlen};
  int torn = 0;
  int s = dr_journal_scan(rs->j, scan_record, &sc, &torn, err, errlen);
  if (s != 0) {
    dr_journal_close(rs->j, 0);
    rs->j = NULL;
    return s == 1 ? DR_CAMPAIGN_FAIL : DR_CAMPAIGN_USAGE;
  }
  if (!rs->have_meta) { /* killed while the run was starting: nothing in it yet */
    if (out_exists && file_complete(path) &&
        check_resume(c, path, rs->shard, rs->created, sizeof rs->created, err, errlen) == 0) {
      dr_journal_close(rs->j, 1);
      rs->j = NULL;
      *noop = 1;
      return DR_CAMPAIGN_OK;
    }
    if (out_exists && check_resume(c, path, rs->shard, rs->created, sizeof rs->created, err, errlen) != 0) {
      dr_journal_close(rs->j, 0);
      rs->j = NULL;
      return DR_CAMPAIGN_USAGE;
    }
    iso_now(rs->created, sizeof rs->created);
    int rc = DR_CAMPAIGN_FAIL;
    if (dr_journal_reset(rs->j, err, errlen) == 0 && journal_meta(rs, err, errlen) == 0)
      rc = out_exists && !file_complete(path) ? seed_from_file(rs, err, errlen)
                                              : (dr_journal_sync(rs->j, err, errlen) == 0 ? DR_CAMPAIGN_OK
                                                                                          : DR_CAMPAIGN_FAIL);
    return rc;
  }
  int kept, damaged;
  uint64_t bytes;
  dr_journal_damage(rs->j, &kept, &damaged, &bytes);
  if (damaged)
    fprintf(stderr, "droprig campaign: warning: %s: %d damaged stretch%s (%llu bytes) skipped: kept %d whole "
            "records (%d trials), the trials of the damaged records run again. A record damaged after it was "
            "synced points to a disk or memory fault: check the disk\n", dr_journal_path(rs->j), damaged,
            damaged == 1 ? "" : "es", (unsigned long long)bytes, kept, rs->n_distinct);
  if (torn && dr_journal_truncate_tail(rs->j, err, errlen) != 0) return DR_CAMPAIGN_FAIL;
  unlink(rs->tmp);
  return DR_CAMPAIGN_OK;
}
