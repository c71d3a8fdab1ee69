/* campaign_run.c: running a campaign: one trial (its spec, run and packed /trials row), the
 * trials in parallel with one writer thread that journals them and builds the HDF5 file
 * (checkpoints, progress), and work shared with a remote side (the feed). See campaign.h. */
#define _POSIX_C_SOURCE 200809L
#include "campaign_impl.h"

#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dr_assert.h"
#include "droprig.h"
#include "progress.h"
#include "summary.h"
#include "trial.h"

#define DR_MAX_MESSAGES 10     /* per-trial warnings printed before going quiet */
#define DR_CHECKPOINT_S 30.0   /* s between HDF5 checkpoints of a running campaign (default) */

/* ------------------------------------------------------------------ one trial */

int dr_campaign_local_index(const dr_campaign *c, int index, int *point) {
  int p = c->n_designs > 0 && c->n_per_point > 0 ? index / c->n_per_point : 0;
  if (point) *point = p;
  return c->n_designs > 0 && c->n_per_point > 0 ? index % c->n_per_point : index;
}

int dr_campaign_draw_of(const dr_campaign *c, int index, int *k) {
  index = dr_campaign_local_index(c, index, NULL);
  if (k) *k = c->paired ? index % 2 : 0;
  return c->paired ? index / 2 : index;
}

dr_rc dr_campaign_trial_spec(const dr_campaign *c, int index, dr_spec *spec, double *values, char *err,
                             size_t errlen) {
  double v[DR_DISP_MAX * 3];
  int k, draw = dr_campaign_draw_of(c, index, &k), point;
  dr_campaign_local_index(c, index, &point);
  *spec = c->base;
  if (c->n_designs > 0 && point < c->n_designs) /* a sweep's point: its /designs row (no design key is dispersed) */
    for (int j = 0; j < c->design_nvars; j++)
      dr_spec_put(spec, c->design_key[j], 0, c->design_value[point * DR_CAMPAIGN_MAX_DESIGN_VARS + j]);
  if (c->sampling == DR_SAMPLING_SALTELLI) dr_disp_sample_saltelli(&c->disp, c->seed, (uint64_t)draw, v);
  else dr_disp_sample(&c->disp, c->sampling == DR_SAMPLING_LHS ? &c->lhs : NULL, c->seed, (uint64_t)draw, v);
  dr_disp_apply(&c->disp, v, spec);
  if (c->paired) spec->controller_mode = k ? c->device_mode : DR_MODE_OFF;
  if (values) memcpy(values, v, (size_t)c->disp.ndims * sizeof *v);
  char src[96];
  if (c->n_designs > 0) snprintf(src, sizeof src, "trial %d (design %d, draw %d)", index, point, draw);
  else snprintf(src, sizeof src, "trial %d (draw %d)", index, draw);
  /* a draw the model cannot run (dr_spec_check_runnable: e.g. a carriage 100 times lighter than the
     battery) is refused like one out of range: recorded as status error with this message, never
     run into a NaN blow-up */
  dr_rc rc = dr_spec_validate(spec, src, err, errlen);
  return rc == DR_OK ? dr_spec_check_runnable(spec, src, err, errlen) : rc;
}

int dr_campaign_stores_series(const dr_campaign *c, int index) {
  index = dr_campaign_local_index(c, index, NULL);
  if (index < c->ts_first) return 1;
  return c->ts_n > 0 &&
         bsearch(&index, c->ts_list, (size_t)c->ts_n, sizeof *c->ts_list, dr_campaign_cmp_int) != NULL;
}

static void pack_row(const dr_campaign *c, int index, const dr_spec *sp, const double *values,
                     const dr_result *r, int status, void *row) {
  const dr_schema *s = &c->schema;
  memset(row, 0, s->row_size); /* padding bytes too: rows compare with memcmp */
  int k, draw = dr_campaign_draw_of(c, index, &k);
  *dr_row_i32(s, row, 0, 0) = index;
  *dr_row_i32(s, row, 0, 1) = status;
  *dr_row_i32(s, row, 0, c->col_draw) = draw;
  *dr_row_i32(s, row, 0, c->col_device) = sp->controller_mode != DR_MODE_OFF;
  *dr_row_f64(s, row, 0, c->col_height) = sp->release_height;
  *dr_row_i32(s, row, 0, c->col_mode) = sp->controller_mode;
  for (int d = 0; d < c->disp.ndims; d++) *dr_row_f64(s, row, 0, c->col_p0 + d) = values[d];
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  for (int i = 0; i < nf; i++) {
    int col = c->res_col[i];
    if (col < 0) continue;
    for (int j = 0; j < s->cols[col].count; j++) {
      double v = dr_result_get(r, &f[i], j);
      if (s->cols[col].type == DR_COL_I32) dr_row_i32(s, row, 0, col)[j] = (int)v;
      else dr_row_f64(s, row, 0, col)[j] = v;
    }
  }
  if (c->n_designs > 0) dr_campaign_local_index(c, index, dr_row_i32(s, row, 0, c->col_design));
  dr_schema_fill_split(s, row, 1); /* com_x, ... (h5log.h) */
}

const char *dr_campaign_row_check(const dr_campaign *c, const void *row) {
  const dr_schema *s = &c->schema;
  void *r = (void *)row;
  int index = *dr_row_i32(s, r, 0, 0), status = *dr_row_i32(s, r, 0, 1);
  if (index < 0 || index >= c->n_trials) return "index";
  if (status < DR_STATUS_OK || status > DR_STATUS_ERROR) return "status";
  double values[DR_DISP_MAX * 3];
  dr_spec sp;
  char e[512];
  dr_campaign_trial_spec(c, index, &sp, values, e, sizeof e); /* a spec that does not validate: status 3 */
  if (*dr_row_i32(s, r, 0, c->col_draw) != dr_campaign_draw_of(c, index, NULL)) return "draw";
  if (*dr_row_i32(s, r, 0, c->col_device) != (sp.controller_mode != DR_MODE_OFF)) return "device";
  if (memcmp(dr_row_f64(s, r, 0, c->col_height), &sp.release_height, sizeof(double))) return "cfg_release_height";
  if (*dr_row_i32(s, r, 0, c->col_mode) != sp.controller_mode) return "cfg_controller_mode";
  for (int d = 0; d < c->disp.ndims; d++)
    if (memcmp(dr_row_f64(s, r, 0, c->col_p0 + d), &values[d], sizeof(double))) return s->cols[c->col_p0 + d].name;
  if (status == DR_STATUS_OK) {
    static const char *const finite[] = {"fall_time", "impact_speed"};
    for (int k = 0; k < 2; k++) {
      int col = dr_schema_find(s, finite[k]);
      if (col >= 0 && s->cols[col].type == DR_COL_F64 && !isfinite(*dr_row_f64(s, r, 0, col))) return finite[k];
    }
  }
  return NULL;
}

dr_rc dr_campaign_run_trial(const dr_campaign *c, int index, void *row, dr_result *res,
                            dr_series *series, char *err, size_t errlen) {
  return dr_campaign_run_trial_ws(c, index, row, res, series, NULL, err, errlen);
}

dr_rc dr_campaign_run_trial_ws(const dr_campaign *c, int index, void *row, dr_result *res, dr_series *series,
                               dr_workspace *ws, char *err, size_t errlen) {
  double values[DR_DISP_MAX * 3];
  dr_spec sp;
  dr_result local;
  dr_result *r = res ? res : &local;
  dr_rc rc = dr_campaign_trial_spec(c, index, &sp, values, err, errlen);
  if (rc == 0) {
    dr_model *m = malloc(sizeof *m);
    char inner[768];
    if (!m) {
      snprintf(err, errlen, "trial %d: out of memory", index);
      rc = DR_FAIL;
    } else if (dr_model_build(&sp, m, inner, sizeof inner) != 0) {
      snprintf(err, errlen, "trial %d: model: %s", index, inner);
      rc = DR_BAD_INPUT;
    } else {
      dr_observer obs;
      if (series) obs = dr_series_observer(series);
      uint64_t stream = (uint64_t)dr_campaign_local_index(c, index, NULL);
      if (dr_trial_run_ws(m, c->seed, stream, r, series ? &obs : NULL, ws, inner, sizeof inner) != 0) {
        snprintf(err, errlen, "trial %d: %s", index, inner);
        rc = DR_FAIL;
      }
    }
    free(m);
  }
  if (rc != 0) dr_result_init(r);
  pack_row(c, index, &sp, values, r, rc == 0 ? r->status : DR_STATUS_ERROR, row);
  if (rc != 0) r->status = DR_STATUS_ERROR;
  return rc;
}

/* ------------------------------------------------------------------ running */

typedef struct slot {
  void *row;        /* packed row, NULL when the trial could not allocate */
  double *ts;       /* series samples (owned), or NULL */
  int ts_n;
  char *msg;        /* set-up error of the trial, or NULL */
} slot;


typedef struct writer {
  const dr_campaign *c;
  run_state *rs;
  slot *slots;
  int *queue;       /* positions of finished trials, in completion order */
  int nq, qhead;    /* nq: guarded by the critical section dr_campaign_queue */
  int since_flush;
  int written, ok_rows, retained_rows, not_ok;
  int has_retained; /* the results have a `retained` field */
  int failed;       /* journal, HDF5 or memory failure: stop */
  int max_failed;   /* stop when the file holds more failed trials (< 0: no limit) */
  int too_many_failed;
  char err[1024];
  double h5_s;
  int nmsg;
  /* checkpoints: the HDF5 file rebuilt from the journal while the run goes on */
  double ckpt_every, ckpt_last, ckpt_cost;
  double t_run_start;
  /* progress */
  int show;         /* the one-line display on a terminal */
  int plain;        /* plain lines every few seconds when stderr is not a terminal (CI logs) */
  dr_progress pl;
  double t_start, t_last;
  int total, present; /* trials of this shard; rows present before this run */
  /* work shared with a remote side (dr_campaign_execute_remote) */
  const int *todo;
  int ntodo, next;  /* to-do positions; next: the next one to hand out */
  int stop;         /* stop handing out (failure, --max-failed) */
  int remote_run;   /* trials handed in by dr_campaign_feed_put */
  dr_workspace *ws; /* per OpenMP thread (omp_get_thread_num): its reused physics world */
  int nws;
} writer;

static void progress(writer *w, int final) {
  if (w->plain)
    dr_progress_line(&w->pl, omp_get_wtime(), w->present + w->written, w->written, w->ok_rows,
                     w->has_retained ? w->retained_rows : -1, final);
  if (!w->show) return;
  double now = omp_get_wtime();
  if (!final && now - w->t_last < 0.2) return; /* at most 5 updates per second */
  w->t_last = now;
  double el = now - w->t_start;
  double rate = el > 0 ? w->written / el : 0;
  int done = w->present + w->written;
  char eta[32] = "-";
  if (rate > 0) {
    double s = (w->total - done) / rate;
    if (s >= 3600) snprintf(eta, sizeof eta, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
    else snprintf(eta, sizeof eta, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
  }
  char ret[48] = "";
  if (w->has_retained && w->ok_rows > 0)
    snprintf(ret, sizeof ret, "  retained %.1f%%", 100.0 * w->retained_rows / w->ok_rows);
  fprintf(stderr, "\r\033[Kcampaign: %d/%d trials  %.1f trials/s  ETA %s%s%s", done, w->total, rate, eta, ret,
          final ? "\n" : "");
  fflush(stderr);
}

/* ---- journal contents */

static int cmp_ts(const void *a, const void *b) {
  const ts_ref *x = a, *y = b;
  if (x->index != y->index) return (x->index > y->index) - (x->index < y->index);
  return (x->offset > y->offset) - (x->offset < y->offset);
}

int dr_campaign_write_root_attrs(dr_h5 *h, const dr_campaign *c, char *err, size_t errlen) {
  if (dr_h5_write_attr_str(h, "/", "config_resolved", c->config_resolved, err, errlen) ||
      dr_h5_write_attr_str(h, "/", "campaign_resolved", c->campaign_resolved, err, errlen))
    return -1;
  return 0;
}

/* builds the HDF5 file from the journal (synced first) as OUT.tmp and renames it onto
 * OUT. final: the summary, run_time_s and complete = 1; else a checkpoint (complete = 0,
 * no summary). */
static int write_output(run_state *rs, int final, double run_time, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  if (dr_journal_sync(rs->j, err, errlen) != 0) return -1;
  dr_h5_meta meta = {dr_version(), c->config_yaml, c->seed, c->n_trials, rs->shard, rs->created};
  dr_h5 *h = NULL;
  if (dr_h5_create(rs->tmp, 1, &meta, &c->schema, &h, err, errlen) != 0) return -1;
  size_t rsz = c->schema.row_size, n = (size_t)rs->n_distinct;
  size_t blk = DR_WRITE_BLOCK / rsz > 0 ? DR_WRITE_BLOCK / rsz : 1; /* ~260 rows of ~1 kB */
  if (blk > n) blk = n;
  char *rows = blk ? malloc(blk * rsz) : NULL;
  double *data = NULL;
  size_t datacap = 0;
  dr_summary_cols sc;
  int rc = -1, have_sc = 0;
  if (blk && !rows) {
    snprintf(err, errlen, "%s: out of memory", rs->out);
    goto bad;
  }
  if (dr_campaign_write_root_attrs(h, c, err, errlen) != 0) goto bad;
  if (rs->nts) qsort(rs->ts, rs->nts, sizeof *rs->ts, cmp_ts);
  for (size_t i = 0; i < rs->nts; i++) {
    const ts_ref *t = &rs->ts[i];
    if (i + 1 < rs->nts && rs->ts[i + 1].index == t->index) continue; /* a rerun's later copy wins */
    if (!rs->row_off[t->index]) continue;                              /* its row was torn off */
    size_t need = (size_t)t->nsamples * (size_t)t->nchan;
    if (need > datacap) {
      double *d = realloc(data, need * sizeof *d);
      if (!d) {
        snprintf(err, errlen, "%s: out of memory for the series of trial %d", rs->out, t->index);
        goto bad;
      }
      data = d;
      datacap = need;
    }
    if (dr_journal_read_at(rs->j, t->offset, data, need * sizeof *data, err, errlen) != 0 ||
        dr_h5_write_timeseries(h, t->index, t->nsamples, t->nchan, data, dr_series_names, dr_series_units, err,
                               errlen) != 0)
      goto bad;
  }
  if (final) {
    if (dr_summary_cols_init(&sc, &c->schema, n) != 0) {
      snprintf(err, errlen, "%s: out of memory for the /summary columns", rs->out);
      goto bad;
    }
    have_sc = 1;
  }
  /* the rows by index, the first journalled one of each (dr_rows_sort_dedupe's choice),
     read back from the journal and appended a block at a time */
  size_t put = 0, nb = 0;
  for (int i = 0; i < c->n_trials; i++) {
    if (rs->row_off[i]) {
      char *row = rows + nb * rsz;
      if (dr_journal_read_at(rs->j, rs->row_off[i], row, rsz, err, errlen) != 0) goto bad;
      if (*dr_row_i32(&c->schema, row, 0, 0) != i) {
        snprintf(err, errlen, "%s: damaged campaign journal (the row of trial %d reads back as trial %d)",
                 dr_journal_path(rs->j), i, *dr_row_i32(&c->schema, row, 0, 0));
        goto bad;
      }
      nb++;
    }
    if (nb && (nb == blk || i == c->n_trials - 1)) {
      if (dr_h5_append(h, rows, nb, err, errlen) != 0) goto bad;
      if (have_sc) dr_summary_cols_put(&sc, &c->schema, rows, put, nb);
      put += nb;
      nb = 0;
    }
  }
  DR_ASSERT(put == n);
  if (final && (dr_summary_write_input(h, &c->schema, &sc.in, c->paired, err, errlen) != 0 ||
                dr_h5_write_attr_f64(h, "/", "run_time_s", run_time, err, errlen) != 0))
    goto bad;
  if (dr_h5_write_attr_int(h, "/", "complete", final ? 1 : 0, err, errlen) != 0) goto bad;
  rc = 0;
bad:
  if (have_sc) dr_summary_cols_free(&sc);
  free(rows);
  free(data);
  if (rc != 0) {
    dr_h5_close(h);
    unlink(rs->tmp);
    return -1;
  }
  if (dr_h5_finish(h, err, errlen) != 0) {
    unlink(rs->tmp);
    return -1;
  }
  return dr_h5_commit(rs->tmp, rs->out, err, errlen);
}

/* journals every queued trial: series first, then the row; fsync every flush_every rows
 * (or at the end); a checkpoint of the HDF5 file when one is due. Master thread only. */
static void drain(writer *w, int final) {
  int from, to;
#pragma omp critical(dr_campaign_queue)
  {
    from = w->qhead;
    to = w->nq;
    w->qhead = to;
  }
  const dr_campaign *c = w->c;
  run_state *rs = w->rs;
  int cst = 1, cret = dr_schema_find(&c->schema, "retained");
  double t0 = omp_get_wtime();
  for (int q = from; q < to; q++) {
    slot *s = &w->slots[w->queue[q]];
    if (s->msg) {
      if (w->nmsg < DR_MAX_MESSAGES) fprintf(stderr, "droprig campaign: warning: %s\n", s->msg);
      else if (w->nmsg == DR_MAX_MESSAGES) fprintf(stderr, "droprig campaign: (further warnings suppressed)\n");
      w->nmsg++;
      free(s->msg);
      s->msg = NULL;
    }
    if (!s->row && !w->failed) {
      w->failed = 1;
      snprintf(w->err, sizeof w->err, "%s: out of memory for a trial row", rs->out);
    }
    if (s->row && !w->failed) {
      int index = *dr_row_i32(&c->schema, s->row, 0, 0);
      if ((s->ts && dr_run_journal_series(rs, index, s->ts_n, s->ts, w->err, sizeof w->err) != 0) ||
          dr_run_journal_row(rs, s->row, w->err, sizeof w->err) != 0) {
        w->failed = 1;
      } else {
        w->written++;
        w->since_flush++;
        int st = *dr_row_i32(&c->schema, s->row, 0, cst);
        if (st == DR_STATUS_OK) {
          w->ok_rows++;
          if (cret >= 0) w->retained_rows += dr_summary_retained(&c->schema, s->row, 0);
        } else {
          w->not_ok++;
        }
      }
    }
    free(s->ts);
    s->ts = NULL;
    free(s->row);
    s->row = NULL;
  }
  if (!w->failed && w->max_failed >= 0 && rs->n_failed > w->max_failed) w->too_many_failed = 1;
  if (!w->failed && w->since_flush > 0 && (w->since_flush >= c->flush_every || final || w->too_many_failed)) {
    if (dr_journal_sync(rs->j, w->err, sizeof w->err) != 0) w->failed = 1;
    w->since_flush = 0;
    double now = omp_get_wtime();
    if (!w->failed && !final && w->ckpt_every > 0 && now - w->ckpt_last >= w->ckpt_every &&
        now - w->ckpt_last >= 20 * w->ckpt_cost) { /* a checkpoint costs at most ~5 % of the run */
      if (write_output(rs, 0, 0, w->err, sizeof w->err) != 0) w->failed = 1;
      w->ckpt_last = omp_get_wtime();
      w->ckpt_cost = w->ckpt_last - now;
    }
  }
  w->h5_s += omp_get_wtime() - t0;
  progress(w, 0);
}

/* runs trial index into slot p and queues it (any thread) */
static void run_slot(writer *w, int index, int p) {
  const dr_campaign *c = w->c;
  slot *s = &w->slots[p];
  s->row = malloc(c->schema.row_size);
  if (s->row) {
    dr_series ser;
    int keep = dr_campaign_stores_series(c, index);
    dr_series_init(&ser);
    char terr[1024];
    int t = omp_get_thread_num();
    dr_workspace *ws = t < w->nws ? &w->ws[t] : NULL;
    if (dr_campaign_run_trial_ws(c, index, s->row, NULL, keep ? &ser : NULL, ws, terr, sizeof terr) != 0) {
      size_t n = strlen(terr) + 1;
      if ((s->msg = malloc(n))) memcpy(s->msg, terr, n);
    }
    if (keep && ser.n > 0) {
      s->ts = ser.data; /* ownership moves to the writer */
      s->ts_n = ser.n;
    } else {
      dr_series_free(&ser);
    }
  }
#pragma omp critical(dr_campaign_queue)
  w->queue[w->nq++] = p;
}


static const char *sig_name(int sig) { return sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "a signal"; }

/* ---- work done elsewhere (campaign.h, dr_campaign_execute_remote) */

int dr_campaign_feed_claim(dr_campaign_feed *f, int n, int *first) {
  writer *w = (writer *)f;
  int stop;
#pragma omp atomic read
  stop = w->stop;
  if (stop || dr_campaign_signal() || n <= 0) return 0;
  int v;
#pragma omp atomic capture
  {
    v = w->next;
    w->next += n;
  }
  if (v >= w->ntodo) return 0;
  *first = v;
  return v + n > w->ntodo ? w->ntodo - v : n;
}

int dr_campaign_feed_index(const dr_campaign_feed *f, int p) {
  const writer *w = (const writer *)f;
  return p >= 0 && p < w->ntodo ? w->todo[p] : -1;
}

dr_rc dr_campaign_feed_put(dr_campaign_feed *f, int p, const void *row, const double *ts, int ts_n, const char *msg) {
  writer *w = (writer *)f;
  const dr_campaign *c = w->c;
  if (p < 0 || p >= w->ntodo || w->slots[p].row) return DR_FAIL;
  if (*dr_row_i32(&c->schema, (void *)row, 0, 0) != w->todo[p]) return DR_FAIL; /* not the trial handed out */
  slot *s = &w->slots[p];
  size_t nts = (size_t)ts_n * DR_SERIES_NCHAN * sizeof(double);
  if (!(s->row = malloc(c->schema.row_size))) return DR_FAIL;
  memcpy(s->row, row, c->schema.row_size);
  if (ts && ts_n > 0) {
    if (!(s->ts = malloc(nts))) return DR_FAIL;
    memcpy(s->ts, ts, nts);
    s->ts_n = ts_n;
  }
  if (msg && *msg) {
    size_t n = strlen(msg) + 1;
    if ((s->msg = malloc(n))) memcpy(s->msg, msg, n);
  }
  w->remote_run++;
#pragma omp critical(dr_campaign_queue)
  w->queue[w->nq++] = p;
  return DR_OK;
}

/* the master thread serves remote->poll and journals; threads others run trials */
static int run_with_remote(writer *w, const dr_campaign_remote *remote, int *todo, int ntodo, int threads) {
  int nlocal = 0, local_done = 0;
  w->todo = todo;
  w->ntodo = ntodo;
  w->stop = w->too_many_failed;
#pragma omp parallel num_threads(threads + 1) reduction(+ : nlocal)
  {
    if (omp_get_thread_num() == 0) {
      for (;;) {
        int stop, ldone;
#pragma omp atomic read
        stop = w->stop;
        char rerr[1024];
        int r = remote->poll(remote->user, (dr_campaign_feed *)w, stop || dr_campaign_signal() != 0, rerr,
                             sizeof rerr);
        drain(w, 0);
        if (r < 0 && !w->failed) {
          w->failed = 1;
          snprintf(w->err, sizeof w->err, "%s", rerr);
        }
        if (w->failed || w->too_many_failed) {
#pragma omp atomic write
          w->stop = 1;
        }
#pragma omp atomic read
        ldone = local_done;
        if (r != 0 && ldone == threads) break;
        struct timespec ts = {0, 500000}; /* 0.5 ms */
        nanosleep(&ts, NULL);
      }
    } else {
      int p;
      while (dr_campaign_feed_claim((dr_campaign_feed *)w, 1, &p) == 1) {
        run_slot(w, todo[p], p);
        nlocal++;
      }
#pragma omp atomic update
      local_done++;
    }
  }
  return nlocal + w->remote_run;
}

dr_rc dr_campaign_execute(const dr_campaign *c, const dr_campaign_run_opts *o, dr_campaign_stats *stats,
                          char *err, size_t errlen) {
  return dr_campaign_execute_remote(c, o, NULL, stats, err, errlen);
}

dr_rc dr_campaign_execute_remote(const dr_campaign *c, const dr_campaign_run_opts *o, const dr_campaign_remote *remote,
                                 dr_campaign_stats *stats, char *err, size_t errlen) {
  double t_start = omp_get_wtime();
  dr_campaign_stats st;
  memset(&st, 0, sizeof st);
  if (stats) *stats = st;
  int sk = o->shard_n > 0 ? o->shard_k : 0, sn = o->shard_n > 0 ? o->shard_n : 1;
  if (sk < 0 || sk >= sn) {
    snprintf(err, errlen, "--shard %d/%d: K must be in [0, N)", sk, sn);
    return DR_CAMPAIGN_USAGE;
  }
  if (o->resume && o->force) {
    snprintf(err, errlen, "--resume and --force exclude each other");
    return DR_CAMPAIGN_USAGE;
  }
  dr_campaign_sigsave sigs;
  dr_campaign_signals_begin(&sigs);
  const char *path = o->out_path;
  run_state rs;
  memset(&rs, 0, sizeof rs);
  rs.c = c;
  rs.out = path;
  snprintf(rs.shard, sizeof rs.shard, "%d/%d", sk, sn);
  int rc = DR_CAMPAIGN_OK, noop = 0;
  int *todo = NULL;
  writer w;
  memset(&w, 0, sizeof w);
  double t0 = omp_get_wtime();
  if (dr_campaign_signal()) {
    snprintf(err, errlen, "interrupted (%s) before the campaign started; nothing was written to %s",
             sig_name(dr_campaign_signal()), path);
    rc = 128 + dr_campaign_signal();
    goto out;
  }
  rc = dr_run_open(&rs, o, &noop, err, errlen);
  if (rc != DR_CAMPAIGN_OK) goto out;
  if (noop) {
    if ((st.n_rows = dr_campaign_file_distinct_rows(c, path, err, errlen)) < 0) {
      st.n_rows = 0;
      rc = DR_CAMPAIGN_USAGE; /* "complete" says the file, but its table is not this campaign's */
      goto out;
    }
    if (!o->quiet) fprintf(stderr, "droprig campaign: %s is already complete; nothing to resume\n", path);
    goto out;
  }
  w.h5_s = omp_get_wtime() - t0;
  /* trials of this shard still to run */
  int total = 0, present = 0, ntodo = 0;
  todo = malloc((size_t)(c->n_trials ? c->n_trials : 1) * sizeof *todo);
  if (todo)
    for (int i = sk; i < c->n_trials; i += sn) {
      total++;
      if (rs.row_off[i]) present++;
      else todo[ntodo++] = i;
    }
  w.c = c;
  w.rs = &rs;
  w.slots = calloc((size_t)(ntodo ? ntodo : 1), sizeof *w.slots);
  w.queue = malloc((size_t)(ntodo ? ntodo : 1) * sizeof *w.queue);
  w.has_retained = dr_schema_find(&c->schema, "retained") >= 0;
  w.show = o->progress > 0 || (o->progress < 0 && !o->quiet && isatty(STDERR_FILENO));
  w.plain = !o->quiet && !w.show && o->progress != 0;
  if (w.plain) dr_progress_start(&w.pl, stderr, total, omp_get_wtime());
  w.t_start = w.t_last = w.ckpt_last = omp_get_wtime();
  w.ckpt_every = o->checkpoint_s == 0 ? DR_CHECKPOINT_S : o->checkpoint_s;
  w.max_failed = o->has_max_failed ? o->max_failed : -1;
  w.total = total;
  w.present = present;
  if (!todo || !w.slots || !w.queue) {
    snprintf(err, errlen, "%s: out of memory for %d trials", path, ntodo);
    rc = DR_CAMPAIGN_FAIL;
    goto out;
  }
  if (w.max_failed >= 0 && rs.n_failed > w.max_failed) w.too_many_failed = 1;
  int threads = o->threads > 0 ? o->threads : omp_get_num_procs();
  st.threads = threads;
  w.nws = threads + 1; /* run_with_remote's team has a thread more */
  w.ws = calloc((size_t)w.nws, sizeof *w.ws);
  if (!w.ws) w.nws = 0; /* a new world per trial then */
  st.n_todo = ntodo;
  int abort_run = w.too_many_failed, nrun = 0;
  progress(&w, 0);
  if (remote) {
    st.n_run = run_with_remote(&w, remote, todo, ntodo, threads);
  } else {
#pragma omp parallel for schedule(dynamic) num_threads(threads) reduction(+ : nrun)
  for (int p = 0; p < ntodo; p++) {
    int stop;
#pragma omp atomic read
    stop = abort_run;
    if (stop || dr_campaign_signal()) continue; /* stop handing out trials */
    run_slot(&w, todo[p], p);
    nrun++;
    if (omp_get_thread_num() == 0) { /* the master writes: one writer thread */
      drain(&w, 0);
      if (w.failed || w.too_many_failed) {
#pragma omp atomic write
        abort_run = 1;
      }
    }
  }
  st.n_run = nrun;
  }
  drain(&w, 1);
  st.n_not_ok = w.not_ok;
  st.n_rows = rs.n_distinct;
  int all = present + w.written == total;
  int sig = dr_campaign_signal();
  progress(&w, 1);
  t0 = omp_get_wtime();
  if (w.failed) {
    snprintf(err, errlen, "%s; the %d trials journalled before are safe in %s.journal: free the space or fix the "
             "fault, then run the same command with --resume", w.err, rs.n_distinct, path);
    rc = DR_CAMPAIGN_FAIL;
  } else if (all && !w.too_many_failed) {
    if (write_output(&rs, 1, omp_get_wtime() - t_start, err, errlen) != 0) {
      char inner[1024];
      snprintf(inner, sizeof inner, "%s", err);
      snprintf(err, errlen, "%s; every trial is safe in %s.journal: run the same command with --resume once "
               "the fault is fixed", inner, path);
      rc = DR_CAMPAIGN_FAIL;
    } else {
      dr_journal_close(rs.j, 1);
      rs.j = NULL;
      if ((sig = dr_campaign_signal()) != 0) { /* also one that came while finishing */
        snprintf(err, errlen, "interrupted (%s) while finishing: %s is complete (%d trials); nothing to resume",
                 sig_name(sig), path, rs.n_distinct);
        rc = 128 + sig;
      }
    }
  } else {
    /* stopped early: a checkpoint of what is done, the journal kept for --resume */
    int wrc = write_output(&rs, 0, 0, err, errlen);
    char inner[1024];
    snprintf(inner, sizeof inner, "%s", wrc ? err : "");
    if (w.too_many_failed)
      snprintf(err, errlen, "%d trials failed (status != ok), more than --max-failed %d; stopped with %d of %d "
               "trials in %s%s%s", rs.n_failed, w.max_failed, rs.n_distinct, total, path, wrc ? "; " : "", inner);
    else if (wrc)
      snprintf(err, errlen, "interrupted (%s); %s; the %d finished trials are safe in %s.journal: run the same "
               "command with --resume", sig_name(sig), inner, rs.n_distinct, path);
    else
      snprintf(err, errlen,
               "interrupted (%s): %d of %d trials are in %s; run the same command with --resume to continue "
               "(the file is not finished: no summary yet)",
               sig_name(sig), rs.n_distinct, total, path);
    rc = w.too_many_failed || wrc ? DR_CAMPAIGN_FAIL : 128 + (sig ? sig : SIGINT);
  }
  w.h5_s += omp_get_wtime() - t0;
out:
  st.h5_s = w.h5_s;
  free(todo);
  free(w.slots);
  free(w.queue);
  for (int i = 0; i < w.nws; i++) dr_workspace_free(&w.ws[i]);
  free(w.ws);
  dr_journal_close(rs.j, 0);
  dr_run_free(&rs);
  dr_campaign_signals_end(&sigs);
  st.wall_s = omp_get_wtime() - t_start;
  if (stats) *stats = st;
  return rc;
}
