/* mpi_campaign.c: campaigns over MPI ranks, rank 0 gathering and writing (mpi_campaign.h).
 *
 * Messages (MPI_BYTE unless said):
 *   rank r -> 0  T_REQ  int want           asks for up to `want` more trials
 *                T_RES  records            finished trials (may be none: a heartbeat)
 *                T_ERR  text               r cannot go on (the run fails with text)
 *                T_SIG  int sig            r received SIGINT/SIGTERM: the run stops as if
 *                                          rank 0 had (exit 128 + sig, resumable)
 *                T_BYE  (empty)            answer to T_STOP, the last message of r
 *   0 -> rank r  T_WORK int pairs (p, i)   to-do positions and trial indices; none: no more
 *                T_STOP int rc             stop; exit with rc
 * A record: i32 p, i32 ts_n, i32 msg_len, the packed row, ts_n * DR_SERIES_NCHAN doubles,
 * msg_len bytes of message. Only the master thread of a rank calls MPI (FUNNELED). */
#define _POSIX_C_SOURCE 200809L
#include "mpi_campaign.h"

#include <stdio.h>

#ifndef DROPRIG_HAVE_MPI

int dr_mpi_built(void) { return 0; }

dr_rc dr_mpi_campaign_main(const char *cfg, const dr_campaign_overrides *ov, const dr_campaign_run_opts *o) {
  (void)cfg, (void)ov, (void)o;
  fprintf(stderr, "droprig campaign: option '--mpi': this droprig was built without MPI; configure with "
          "-DDROPRIG_MPI=ON (Debian: libopenmpi-dev openmpi-bin), see docs/cluster.md\n");
  return DR_CAMPAIGN_USAGE;
}

#else

#include <mpi.h>
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "progress.h"

enum { T_REQ = 1, T_RES = 2, T_ERR = 3, T_BYE = 4, T_SIG = 5, T_WORK = 10, T_STOP = 11 };

#define HEARTBEAT_S 5.0

int dr_mpi_built(void) { return 1; }

static void nap(void) {
  struct timespec ts = {0, 500000}; /* 0.5 ms */
  nanosleep(&ts, NULL);
}

/* ------------------------------------------------------------------ buffers */

typedef struct buf {
  unsigned char *p;
  size_t n, cap;
} buf;

static int buf_put(buf *b, const void *data, size_t n) {
  if (b->n + n > b->cap) {
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->n + n) cap *= 2;
    unsigned char *q = realloc(b->p, cap);
    if (!q) return -1;
    b->p = q;
    b->cap = cap;
  }
  if (n && data) memcpy(b->p + b->n, data, n);
  b->n += n;
  return 0;
}

/* receives the probed message into b (b->n = its length) */
static int recv_probed(const MPI_Status *st, buf *b) {
  int count;
  MPI_Get_count(st, MPI_BYTE, &count);
  b->n = 0;
  if (buf_put(b, NULL, (size_t)count) != 0) return -1;
  MPI_Recv(b->p, count, MPI_BYTE, st->MPI_SOURCE, st->MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return 0;
}

static uint64_t fnv(uint64_t h, const void *data, size_t n) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}

static uint64_t campaign_hash(const dr_campaign *c) {
  uint64_t h = 1469598103934665603ULL;
  const char *s[3] = {c->config_yaml, c->config_resolved, c->campaign_resolved};
  for (int i = 0; i < 3; i++) h = fnv(h, s[i], strlen(s[i]) + 1);
  int32_t v[2] = {c->n_trials, (int32_t)c->schema.row_size};
  return fnv(h, v, sizeof v);
}

/* ------------------------------------------------------------------ rank 0 */

typedef struct host {
  const dr_campaign *c;
  int size;
  int *out;          /* per rank: trials handed out, not back */
  int *done;         /* per rank: trials it handed back (rank 0: unused) */
  double *heard;     /* per rank: MPI_Wtime of its last message */
  int n_out;
  int exhausted;     /* a claim came back empty: nothing is left to hand out */
  double timeout;    /* s */
  buf msg;
  buf work;
} host;

static int host_fail(char *err, size_t errlen, int r, const char *what) {
  snprintf(err, errlen, "MPI rank %d failed: %s", r, what);
  return -1;
}

static int host_poll(void *user, dr_campaign_feed *f, int stop, char *err, size_t errlen) {
  host *h = user;
  const size_t rsz = h->c->schema.row_size;
  for (;;) {
    int flag;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) break;
    int r = st.MPI_SOURCE;
    if (recv_probed(&st, &h->msg) != 0) return host_fail(err, errlen, 0, "out of memory for a message");
    h->heard[r] = MPI_Wtime();
    if (st.MPI_TAG == T_REQ) {
      int want = 0, first = 0, n = 0;
      if (h->msg.n == sizeof want) memcpy(&want, h->msg.p, sizeof want);
      if (!stop) n = dr_campaign_feed_claim(f, want, &first);
      if (stop) continue; /* the T_STOP that follows answers it */
      if (n == 0) h->exhausted = 1;
      h->work.n = 0;
      for (int k = 0; k < n; k++) {
        int32_t pair[2] = {first + k, dr_campaign_feed_index(f, first + k)};
        if (buf_put(&h->work, pair, sizeof pair) != 0) return host_fail(err, errlen, 0, "out of memory");
      }
      MPI_Send(h->work.p, (int)h->work.n, MPI_BYTE, r, T_WORK, MPI_COMM_WORLD);
      h->out[r] += n;
      h->n_out += n;
    } else if (st.MPI_TAG == T_RES) {
      size_t at = 0;
      while (at + 12 <= h->msg.n) {
        int32_t hdr[3];
        memcpy(hdr, h->msg.p + at, sizeof hdr);
        size_t tsb = (size_t)(hdr[1] > 0 ? hdr[1] : 0) * DR_SERIES_NCHAN * sizeof(double);
        size_t ml = (size_t)(hdr[2] > 0 ? hdr[2] : 0);
        if (at + 12 + rsz + tsb + ml > h->msg.n) return host_fail(err, errlen, r, "a truncated result message");
        const unsigned char *row = h->msg.p + at + 12;
        double *ts = NULL;
        if (tsb) { /* aligned copy for the writer */
          if (!(ts = malloc(tsb))) return host_fail(err, errlen, 0, "out of memory for a series");
          memcpy(ts, row + rsz, tsb);
        }
        char text[1024] = "";
        if (ml) snprintf(text, sizeof text, "%.*s", (int)ml, (const char *)row + rsz + tsb);
        int bad = dr_campaign_feed_put(f, hdr[0], row, ts, hdr[1], text);
        free(ts);
        if (bad) return host_fail(err, errlen, r, "it returned a trial it was not given (or out of memory)");
        h->out[r]--;
        h->n_out--;
        h->done[r]++;
        at += 12 + rsz + tsb + ml;
      }
    } else if (st.MPI_TAG == T_SIG) {
      int sig = 0;
      if (h->msg.n == sizeof sig) memcpy(&sig, h->msg.p, sizeof sig);
      dr_campaign_signal_raise(sig > 0 ? sig : 15);
      stop = 1;
    } else if (st.MPI_TAG == T_ERR) {
      char text[1024];
      snprintf(text, sizeof text, "%.*s", (int)h->msg.n, (const char *)h->msg.p);
      return host_fail(err, errlen, r, text);
    } else {
      return host_fail(err, errlen, r, "it stopped before it was told to");
    }
  }
  if (stop) return 1;
  double now = MPI_Wtime();
  for (int r = 1; r < h->size; r++)
    if (h->out[r] > 0 && now - h->heard[r] > h->timeout) {
      char text[256];
      snprintf(text, sizeof text, "no message for %.0f s while it holds %d trials (dead or hung? "
               "DROPRIG_MPI_TIMEOUT sets the limit)", now - h->heard[r], h->out[r]);
      return host_fail(err, errlen, r, text);
    }
  return h->exhausted && h->n_out == 0 ? 1 : 0;
}

/* tells every rank to stop and waits for each one's T_BYE (whatever else comes is
 * dropped); 0, or -1 when a rank did not answer within the timeout */
static int host_shutdown(host *h, int rc) {
  int32_t code = rc;
  int left = h->size - 1;
  unsigned char *bye = calloc((size_t)h->size, 1);
  for (int r = 1; r < h->size; r++) MPI_Send(&code, (int)sizeof code, MPI_BYTE, r, T_STOP, MPI_COMM_WORLD);
  double t0 = MPI_Wtime();
  while (left > 0) {
    int flag;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      if (MPI_Wtime() - t0 > h->timeout) break;
      nap();
      continue;
    }
    if (recv_probed(&st, &h->msg) != 0) break;
    if (st.MPI_TAG == T_BYE && bye && !bye[st.MPI_SOURCE]) bye[st.MPI_SOURCE] = 1, left--;
  }
  free(bye);
  return left > 0 ? -1 : 0;
}

/* ------------------------------------------------------------------ ranks 1.. */

typedef struct pos {
  int32_t p, index;
} pos;

typedef struct worker {
  const dr_campaign *c;
  int threads;
  pos *q;          /* to-do, FIFO */
  int qhead, qn, qcap;
  int running;     /* trials being computed */
  buf res;         /* finished records not sent yet */
  int stop;        /* compute threads: finish the current trial and leave */
  int oom;
  int n_run;
} worker;

static void worker_compute(worker *wk) {
  const dr_campaign *c = wk->c;
  void *row = malloc(c->schema.row_size);
  dr_workspace ws = {NULL}; /* this thread's physics world, reused from trial to trial */
  for (;;) {
    pos it = {-1, -1};
    int stop;
#pragma omp critical(dr_mpi_worker)
    {
      stop = wk->stop;
      if (!stop && wk->qhead < wk->qn) {
        it = wk->q[wk->qhead++];
        wk->running++;
      }
    }
    if (stop) break;
    if (it.p < 0) {
      nap();
      continue;
    }
    int keep = dr_campaign_stores_series(c, it.index);
    dr_series ser;
    dr_series_init(&ser);
    char terr[1024] = "";
    int bad = !row;
    if (row && dr_campaign_run_trial_ws(c, it.index, row, NULL, keep ? &ser : NULL, &ws, terr, sizeof terr) == 0)
      terr[0] = '\0';
    int32_t hdr[3] = {it.p, keep ? ser.n : 0, (int32_t)strlen(terr)};
#pragma omp critical(dr_mpi_worker)
    {
      if (!bad)
        bad = buf_put(&wk->res, hdr, sizeof hdr) || buf_put(&wk->res, row, c->schema.row_size) ||
              buf_put(&wk->res, ser.data, (size_t)hdr[1] * DR_SERIES_NCHAN * sizeof(double)) ||
              buf_put(&wk->res, terr, (size_t)hdr[2]);
      if (bad) wk->oom = 1;
      wk->running--;
      wk->n_run++;
    }
    dr_series_free(&ser);
  }
  dr_workspace_free(&ws);
  free(row);
}

/* the service thread of a rank > 0; returns the rc of rank 0's T_STOP (or of a failure) */
static int worker_serve(worker *wk, int rank) {
  int asked = 0, no_more = 0, sent_err = 0, rc = DR_CAMPAIGN_FAIL;
  double last_sent = MPI_Wtime();
  buf out = {0}, in = {0};
  for (;;) {
    int queued, running, oom;
#pragma omp critical(dr_mpi_worker)
    {
      queued = wk->qn - wk->qhead;
      running = wk->running;
      oom = wk->oom;
      buf t = out; /* swap the records out */
      out = wk->res;
      wk->res = t;
      wk->res.n = 0;
    }
    int sig = dr_campaign_signal();
    if ((oom || sig) && !sent_err) {
      const char *text = "out of memory for its results";
      if (oom) MPI_Send(text, (int)strlen(text), MPI_BYTE, 0, T_ERR, MPI_COMM_WORLD);
      else MPI_Send(&sig, (int)sizeof sig, MPI_BYTE, 0, T_SIG, MPI_COMM_WORLD);
      sent_err = 1;
#pragma omp critical(dr_mpi_worker)
      wk->stop = 1; /* no more trials here; rank 0 stops the job */
    }
    if (!sent_err) {
      double now = MPI_Wtime();
      if (out.n > 0 || now - last_sent > HEARTBEAT_S) {
        MPI_Send(out.p, (int)out.n, MPI_BYTE, 0, T_RES, MPI_COMM_WORLD);
        last_sent = now;
      }
      int want = 2 * wk->threads - queued - running;
      if (!asked && !no_more && want > 0) {
        MPI_Send(&want, (int)sizeof want, MPI_BYTE, 0, T_REQ, MPI_COMM_WORLD);
        asked = 1;
      }
    }
    out.n = 0;
    int flag, got_stop = 0;
    MPI_Status st;
    while (MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), flag) {
      if (recv_probed(&st, &in) != 0) {
        in.n = 0;
        wk->oom = 1;
        continue;
      }
      if (st.MPI_TAG == T_STOP) {
        int32_t code = DR_CAMPAIGN_FAIL;
        if (in.n == sizeof code) memcpy(&code, in.p, sizeof code);
        rc = code;
        got_stop = 1;
        break;
      }
      if (st.MPI_TAG != T_WORK) continue;
      asked = 0;
      int n = (int)(in.n / sizeof(pos));
      if (n == 0) no_more = 1;
#pragma omp critical(dr_mpi_worker)
      {
        if (wk->qhead == wk->qn) wk->qhead = wk->qn = 0;
        if (wk->qn + n > wk->qcap) {
          int cap = 2 * (wk->qn + n);
          pos *q = realloc(wk->q, (size_t)cap * sizeof *q);
          if (q) wk->q = q, wk->qcap = cap;
          else wk->oom = 1, n = 0;
        }
        if (n) memcpy(wk->q + wk->qn, in.p, (size_t)n * sizeof(pos));
        wk->qn += n;
      }
    }
    if (got_stop) break;
    nap();
  }
#pragma omp critical(dr_mpi_worker)
  wk->stop = 1;
  (void)rank;
  free(out.p);
  free(in.p);
  return rc;
}

static int worker_run(const dr_campaign *c, int threads, int rank) {
  worker wk;
  memset(&wk, 0, sizeof wk);
  wk.c = c;
  wk.threads = threads;
  int rc = DR_CAMPAIGN_FAIL;
#pragma omp parallel num_threads(threads + 1)
  {
    if (omp_get_thread_num() == 0) rc = worker_serve(&wk, rank);
    else worker_compute(&wk);
  }
  MPI_Send(NULL, 0, MPI_BYTE, 0, T_BYE, MPI_COMM_WORLD);
  free(wk.q);
  free(wk.res.p);
  return rc;
}

/* ------------------------------------------------------------------ the command */

dr_rc dr_mpi_campaign_main(const char *cfg, const dr_campaign_overrides *ov, const dr_campaign_run_opts *o) {
  int provided = 0, rank = 0, size = 1;
  if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    fprintf(stderr, "droprig campaign: --mpi: MPI_Init_thread failed\n");
    return DR_CAMPAIGN_FAIL;
  }
  dr_campaign_signals_install(); /* after MPI_Init, which may install its own */
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  char host_name[MPI_MAX_PROCESSOR_NAME] = "?";
  int hl;
  MPI_Get_processor_name(host_name, &hl);
  char err[2048];
  dr_campaign *c = NULL;
  int bad = dr_campaign_load(cfg, ov, &c, err, sizeof err) != 0 ? 1 : 0, rc = DR_CAMPAIGN_OK;
  if (!bad && provided < MPI_THREAD_FUNNELED) {
    snprintf(err, sizeof err, "--mpi: the MPI library gives no MPI_THREAD_FUNNELED support");
    bad = 1;
  }
  /* every rank loaded the very campaign rank 0 did */
  uint64_t mine = bad ? 0 : campaign_hash(c), ref = mine;
  MPI_Bcast(&ref, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  if (!bad && mine != ref) {
    snprintf(err, sizeof err, "%s: rank %d (%s) loaded a campaign that differs from rank 0's (different files "
             "on its node?)", cfg, rank, host_name);
    bad = 2;
  }
  int rank0_bad = rank == 0 ? bad : 0, any_bad = 0;
  MPI_Bcast(&rank0_bad, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Allreduce(&bad, &any_bad, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (any_bad) {
    if (bad && (rank == 0 || !rank0_bad)) {
      if (rank == 0 || bad == 2) fprintf(stderr, "droprig campaign: %s\n", err);
      else fprintf(stderr, "droprig campaign: MPI rank %d (%s): %s\n", rank, host_name, err);
    }
    dr_campaign_free(c);
    MPI_Finalize();
    return DR_CAMPAIGN_USAGE;
  }
  int threads = o->threads > 0 ? o->threads : omp_get_num_procs(), all_threads = 0;
  MPI_Reduce(&threads, &all_threads, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  /* mpirun binds each rank to one core by default (np <= 2): threads would share it */
  int procs = omp_get_num_procs(), min_procs = procs, over = threads > procs, any_over = 0;
  MPI_Reduce(&procs, &min_procs, 1, MPI_INT, MPI_MIN, 0, MPI_COMM_WORLD);
  MPI_Reduce(&over, &any_over, 1, MPI_INT, MPI_MAX, 0, MPI_COMM_WORLD);
  if (rank == 0 && any_over && !o->quiet)
    fprintf(stderr, "droprig campaign: warning: a rank may use only %d processor%s for its --threads; mpirun binds "
            "ranks to cores (use mpirun --bind-to none or --map-by slot:PE=T; srun: --cpus-per-task=T)\n",
            min_procs, min_procs == 1 ? "" : "s");
  if (rank > 0) {
    rc = worker_run(c, threads, rank);
  } else {
    host h;
    memset(&h, 0, sizeof h);
    h.c = c;
    h.size = size;
    const char *to = getenv("DROPRIG_MPI_TIMEOUT");
    h.timeout = to && atof(to) > 0 ? atof(to) : 120;
    h.out = calloc((size_t)size, sizeof *h.out);
    h.heard = calloc((size_t)size, sizeof *h.heard);
    h.done = calloc((size_t)size, sizeof *h.done);
    dr_campaign_stats st;
    memset(&st, 0, sizeof st);
    if (!h.out || !h.heard || !h.done) {
      snprintf(err, sizeof err, "out of memory");
      rc = DR_CAMPAIGN_FAIL;
    } else {
      for (int r = 0; r < size; r++) h.heard[r] = MPI_Wtime();
      dr_campaign_remote remote = {&h, host_poll};
      rc = size > 1 ? dr_campaign_execute_remote(c, o, &remote, &st, err, sizeof err)
                    : dr_campaign_execute(c, o, &st, err, sizeof err);
    }
    if (size > 1 && host_shutdown(&h, rc) != 0) {
      fprintf(stderr, "droprig campaign: %s%sMPI ranks did not stop within %.0f s; aborting the job\n",
              rc != DR_CAMPAIGN_OK ? err : "", rc != DR_CAMPAIGN_OK ? "; " : "", h.timeout);
      MPI_Abort(MPI_COMM_WORLD, rc != DR_CAMPAIGN_OK ? rc : DR_CAMPAIGN_FAIL);
    }
    if (rc != DR_CAMPAIGN_OK) {
      fprintf(stderr, "droprig campaign: %s\n", err);
    } else if (!o->quiet && st.threads > 0) {
      fprintf(stderr, "droprig campaign: %d trials run (%d of %d in the file) in %.2f s, %.1f trials/s on %d MPI "
              "rank%s, %d threads -> %s\n", st.n_run, st.n_rows, c->n_trials, st.wall_s,
              st.wall_s > 0 ? st.n_run / st.wall_s : 0.0, size, size == 1 ? "" : "s", all_threads, o->out_path);
      if (size > 1) { /* how the work was shared */
        int remote = 0;
        for (int r = 1; r < size; r++) remote += h.done[r];
        fprintf(stderr, "droprig campaign: trials per MPI rank: %d", st.n_run - remote);
        for (int r = 1; r < size; r++) fprintf(stderr, " %d", h.done[r]);
        fprintf(stderr, "\n");
      }
      if (st.n_not_ok > 0)
        fprintf(stderr, "droprig campaign: warning: %d trials ended with status != ok (see the status column)\n",
                st.n_not_ok);
      if (dr_progress_summary(stderr, o->out_path, err, sizeof err) != 0)
        fprintf(stderr, "droprig campaign: warning: no retention summary: %s\n", err);
    }
    free(h.out);
    free(h.heard);
    free(h.done);
    free(h.msg.p);
    free(h.work.p);
  }
  dr_campaign_free(c);
  MPI_Finalize();
  return rc;
}

#endif
