/* progress.c: campaign progress lines for logs and the final summary line (progress.h). */
#define _POSIX_C_SOURCE 200809L
#include "progress.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "h5log.h"
#include "spec.h"

void dr_progress_start(dr_progress *p, FILE *f, int total, double now_s) {
  memset(p, 0, sizeof *p);
  p->f = f;
  p->plain = f && !isatty(fileno(f));
  p->interval_s = DR_PROGRESS_INTERVAL_S;
  p->t_start = p->t_last = now_s;
  p->total = total;
}

int dr_progress_line(dr_progress *p, double now_s, int done, int run, int ok, int retained, int final) {
  if (!p->plain || (!final && now_s - p->t_last < p->interval_s)) return 0;
  p->t_last = now_s;
  double el = now_s - p->t_start, rate = el > 0 ? run / el : 0.0;
  char eta[32] = "-", ret[64] = "";
  if (rate > 0) {
    long sec = lround((p->total - done) / rate);
    snprintf(eta, sizeof eta, "%ldm%02lds", sec / 60, sec % 60);
  }
  if (retained >= 0 && ok > 0) snprintf(ret, sizeof ret, ", retained %.1f %% of %d ok", 100.0 * retained / ok, ok);
  fprintf(p->f, "droprig campaign: %d/%d trials (%.0f %%), %.1f trials/s, ETA %s%s\n", done, p->total,
          p->total > 0 ? 100.0 * done / p->total : 100.0, rate, eta, ret);
  fflush(p->f);
  p->lines++;
  return 1;
}

dr_rc dr_progress_summary(FILE *f, const char *h5path, char *err, size_t errlen) {
  dr_schema *s = malloc(sizeof *s);
  dr_h5_trials_reader *rd = NULL;
  size_t n = 0;
  if (!s) {
    snprintf(err, errlen, "%s: out of memory", h5path);
    return DR_FAIL;
  }
  dr_rc rc = dr_h5_trials_open(h5path, s, &rd, &n, err, errlen);
  if (rc != DR_OK) {
    free(s);
    return rc;
  }
  int cst = dr_schema_find(s, "status"), cret = dr_schema_find(s, "retained");
  int cmode = dr_schema_find(s, "cfg_controller_mode"), by_mode = cmode >= 0;
  if (cmode < 0) cmode = dr_schema_find(s, "device");
  enum { NM = 16, BLOCK = 1 << 20 }; /* BLOCK: bytes of rows read at a time */
  long cn[NM] = {0}, ck[NM] = {0};
  int ok_cols = cst >= 0 && cret >= 0 && cmode >= 0 && s->cols[cst].type == DR_COL_I32 &&
                s->cols[cret].type == DR_COL_I32 && s->cols[cmode].type == DR_COL_I32;
  size_t blk = s->row_size && BLOCK / s->row_size > 0 ? BLOCK / s->row_size : 1;
  void *rows = ok_cols && n ? malloc(blk * s->row_size) : NULL;
  if (ok_cols && n && !rows) {
    snprintf(err, errlen, "%s: out of memory", h5path);
    rc = DR_FAIL;
  }
  for (size_t at = 0; rows && rc == DR_OK && at < n; at += blk) {
    size_t m = n - at < blk ? n - at : blk;
    if ((rc = dr_h5_trials_read(rd, at, m, rows, err, errlen)) != DR_OK) break;
    for (size_t i = 0; i < m; i++) {
      if (*dr_row_i32(s, rows, i, cst) != 0) continue;
      int md = *dr_row_i32(s, rows, i, cmode);
      if (md < 0 || md >= NM) continue;
      cn[md]++;
      ck[md] += *dr_row_i32(s, rows, i, cret) != 0;
    }
  }
  dr_h5_trials_close(rd);
  if (rc != DR_OK) {
    free(rows);
    free(s);
    return rc;
  }
  fprintf(f, "droprig campaign: ");
  if (!ok_cols) {
    fprintf(f, "retention: not in this file");
  } else {
    fprintf(f, "retention");
    int first = 1;
    for (int m = 0; m < NM; m++) {
      if (!cn[m]) continue;
      char name[32];
      if (by_mode) dr_spec_choice_name(dr_spec_find("controller.mode"), m, name, sizeof name);
      else snprintf(name, sizeof name, "device %s", m ? "on" : "off");
      fprintf(f, "%s %s %.1f %% (%ld of %ld)", first ? "" : ",", name, 100.0 * (double)ck[m] / (double)cn[m], ck[m],
              cn[m]);
      first = 0;
    }
    if (first) fprintf(f, ": no trial with status ok");
  }
  fprintf(f, "; next: droprig report %s -o report\n", h5path);
  free(rows);
  free(s);
  return DR_OK;
}
