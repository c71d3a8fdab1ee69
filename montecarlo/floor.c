/* floor.c: the numerical floor of a campaign's outcomes (floor.h): the trials again at dt / 2,
 * the outcomes that flip counted per device group, /summary/floor written beside the others. */
#define _POSIX_C_SOURCE 200809L
#include "floor.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "h5log.h"
#include "schema.h"

static const char *const outcome_name[DR_FLOOR_N] = {
#define DR_FLOOR_NAME(id, name, col) name,
    DR_FLOOR_OUTCOMES(DR_FLOOR_NAME)
#undef DR_FLOOR_NAME
};
static const char *const outcome_col[DR_FLOOR_N] = {
#define DR_FLOOR_COL(id, name, col) col,
    DR_FLOOR_OUTCOMES(DR_FLOOR_COL)
#undef DR_FLOOR_COL
};

const char *dr_floor_outcome_name(int k) { return k >= 0 && k < DR_FLOOR_N ? outcome_name[k] : "?"; }

/* the columns of one file: index, status, device (0 when absent) and the outcomes (-1 when a
 * column is absent); malloc'd, freed by the caller */
typedef struct cols {
  size_t n;
  int *index, *status, *device, *out[DR_FLOOR_N];
} cols;

static void cols_free(cols *c) {
  free(c->index);
  free(c->status);
  free(c->device);
  for (int k = 0; k < DR_FLOOR_N; k++) free(c->out[k]);
}

static dr_rc cols_read(const char *path, cols *c, char *err, size_t errlen) {
  memset(c, 0, sizeof *c);
  dr_h5r *f = NULL;
  dr_h5r_table *t = NULL;
  dr_rc rc = dr_h5r_open_campaign(path, &f, err, errlen);
  if (rc == DR_OK) rc = dr_h5r_table_open(f, "/trials", &t, err, errlen);
  if (rc != DR_OK) goto done;
  c->n = dr_h5r_table_nrows(t);
  size_t m = c->n ? c->n : 1;
  int **all[3 + DR_FLOOR_N] = {&c->index, &c->status, &c->device};
  for (int k = 0; k < DR_FLOOR_N; k++) all[3 + k] = &c->out[k];
  for (int k = 0; k < 3 + DR_FLOOR_N; k++)
    if (!(*all[k] = calloc(m, sizeof(int)))) {
      snprintf(err, errlen, "%s: out of memory reading /trials", path);
      rc = DR_FAIL;
      goto done;
    }
  if ((rc = dr_h5r_column_int(t, "index", c->index, err, errlen)) != DR_OK ||
      (rc = dr_h5r_column_int(t, "status", c->status, err, errlen)) != DR_OK)
    goto done;
  if (dr_h5r_table_find(t, "device") >= 0 && (rc = dr_h5r_column_int(t, "device", c->device, err, errlen)) != DR_OK)
    goto done;
  for (int k = 0; k < DR_FLOOR_N; k++) {
    if (dr_h5r_table_find(t, outcome_col[k]) < 0) {
      free(c->out[k]);
      c->out[k] = NULL;
    } else if ((rc = dr_h5r_column_int(t, outcome_col[k], c->out[k], err, errlen)) != DR_OK) {
      goto done;
    }
  }
done:
  dr_h5r_table_close(t);
  dr_h5r_close(f);
  return rc;
}

dr_rc dr_floor_count(const char *path, const char *floor_path, dr_floor *f, char *err, size_t errlen) {
  cols a, b;
  double dt = f->dt, dtf = f->dt_floor;
  memset(f, 0, sizeof *f);
  f->dt = dt;
  f->dt_floor = dtf;
  dr_rc rc = cols_read(path, &a, err, errlen);
  if (rc == DR_OK) rc = cols_read(floor_path, &b, err, errlen);
  else memset(&b, 0, sizeof b);
  if (rc != DR_OK) goto done;
  /* both tables are sorted by index (dr_h5_finish): a merge join */
  for (size_t i = 0, j = 0; i < a.n && j < b.n;) {
    if (a.index[i] < b.index[j]) { i++; continue; }
    if (a.index[i] > b.index[j]) { j++; continue; }
    if (a.status[i] == 0 && b.status[j] == 0) {
      int dev = a.device[i] == 1;
      f->paired |= dev;
      for (int k = 0; k < DR_FLOOR_N; k++) {
        if (!a.out[k] || !b.out[k]) continue;
        if (k == DR_FLOOR_TIPPED && (a.out[k][i] < 0 || b.out[k][j] < 0)) continue; /* -1: did not rest */
        f->n[k][dev]++;
        f->flips[k][dev] += (a.out[k][i] > 0) != (b.out[k][j] > 0);
      }
    }
    i++;
    j++;
  }
done:
  cols_free(&a);
  cols_free(&b);
  return rc;
}

/* copies file src to dst (truncated); 0 ok */
static int copy_file(const char *src, const char *dst) {
  FILE *in = fopen(src, "rb"), *out = in ? fopen(dst, "wb") : NULL;
  char buf[1 << 16];
  size_t k;
  int rc = in && out ? 0 : -1;
  while (rc == 0 && (k = fread(buf, 1, sizeof buf, in)) > 0)
    if (fwrite(buf, 1, k, out) != k) rc = -1;
  if (in && ferror(in)) rc = -1;
  if (in) fclose(in);
  if (out && fclose(out) != 0) rc = -1;
  return rc;
}

static int add(dr_schema *t, const char *name, int type, const char *unit, const char *doc) {
  return dr_schema_add(t, name, type, 1, unit, doc);
}

/* /summary/floor into the open file h */
static dr_rc write_floor(dr_h5 *h, const dr_floor *f, int substeps, char *err, size_t errlen) {
  dr_schema t;
  dr_schema_init(&t);
  add(&t, "outcome", DR_COL_I32, "-", "0 retained, 1 tipped_over, 2 arms_over_allowable (loads_arms_damaged > 0)");
  add(&t, "device", DR_COL_I32, "-", "0 device off (or an unpaired campaign), 1 device on");
  add(&t, "n", DR_COL_I32, "-",
      "trials with status ok in the campaign and in its rerun at dt / 2 (tipped_over: that rested in both)");
  add(&t, "flips", DR_COL_I32, "-", "of them, trials whose outcome differs between dt and dt / 2");
  add(&t, "rate", DR_COL_F64, "-", "flips / n (NaN when n = 0)");
  dr_schema_finish(&t);
  int ndev = f->paired ? 2 : 1, nrows = DR_FLOOR_N * ndev;
  void *rows = calloc((size_t)nrows, t.row_size);
  if (!rows) {
    snprintf(err, errlen, "%s: out of memory writing /summary/floor", dr_h5_path(h));
    return DR_FAIL;
  }
  for (int k = 0, r = 0; k < DR_FLOOR_N; k++)
    for (int d = 0; d < ndev; d++, r++) {
      *dr_row_i32(&t, rows, (size_t)r, 0) = k;
      *dr_row_i32(&t, rows, (size_t)r, 1) = d;
      *dr_row_i32(&t, rows, (size_t)r, 2) = f->n[k][d];
      *dr_row_i32(&t, rows, (size_t)r, 3) = f->flips[k][d];
      *dr_row_f64(&t, rows, (size_t)r, 4) = f->n[k][d] ? (double)f->flips[k][d] / f->n[k][d] : NAN;
    }
  dr_rc rc = dr_h5_write_summary_table(h, "floor", &t, rows, (size_t)nrows, err, errlen);
  free(rows);
  if (rc == DR_OK) rc = dr_h5_write_attr_f64(h, "/summary/floor", "dt", f->dt, err, errlen);
  if (rc == DR_OK) rc = dr_h5_write_attr_f64(h, "/summary/floor", "dt_floor", f->dt_floor, err, errlen);
  if (rc == DR_OK) rc = dr_h5_write_attr_int(h, "/summary/floor", "contact_substeps", substeps, err, errlen);
  if (rc == DR_OK)
    rc = dr_h5_write_attr_str(h, "/summary/floor", "outcomes", "0 retained, 1 tipped_over, 2 arms_over_allowable",
                              err, errlen);
  return rc;
}

dr_rc dr_floor_run(dr_campaign *c, const dr_campaign_run_opts *o, dr_floor *f, char *err, size_t errlen) {
  if (dr_disp_has_key(&c->disp, "sim.dt")) {
    snprintf(err, errlen, "--floor: sim.dt is dispersed in %s; the floor halves one fixed sim.dt", c->source);
    return DR_BAD_INPUT;
  }
  memset(f, 0, sizeof *f);
  f->dt = c->base.sim_dt;
  f->dt_floor = c->base.sim_dt / 2;
  c->base.sim_dt = f->dt_floor; /* every trial's spec starts from the base (dr_campaign_trial_spec) */
  size_t len = strlen(o->out_path) + 32;
  char *fpath = malloc(len), *tmp = malloc(len);
  if (!fpath || !tmp) {
    free(fpath);
    free(tmp);
    snprintf(err, errlen, "out of memory");
    return DR_FAIL;
  }
  snprintf(fpath, len, "%s.floor.h5", o->out_path);
  snprintf(tmp, len, "%s.floor.tmp", o->out_path);
  dr_campaign_run_opts o2 = *o;
  o2.out_path = fpath;
  o2.resume = 0;
  o2.force = 1;
  o2.quiet = 1;
  o2.progress = 0;
  o2.has_max_failed = 0;
  dr_rc rc = dr_campaign_execute(c, &o2, NULL, err, errlen);
  if (rc == DR_OK) rc = dr_floor_count(o->out_path, fpath, f, err, errlen);
  if (rc == DR_OK && copy_file(o->out_path, tmp) != 0) {
    snprintf(err, errlen, "%s: cannot copy to %s to add /summary/floor", o->out_path, tmp);
    unlink(tmp); /* a partial copy (a full disk) */
    rc = DR_FAIL;
  }
  if (rc == DR_OK) {
    dr_h5 *h = NULL;
    rc = dr_h5_open_resume(tmp, &c->schema, &h, NULL, err, errlen);
    if (rc == DR_OK) {
      rc = write_floor(h, f, c->base.sim_contact_substeps, err, errlen);
      /* dr_h5_close reports nothing: flush first, so a failed write (a full disk) is not committed */
      if (rc == DR_OK) rc = dr_h5_flush(h, err, errlen);
      dr_h5_close(h);
    }
    if (rc == DR_OK) rc = dr_h5_commit(tmp, o->out_path, err, errlen);
    else unlink(tmp);
  }
  unlink(fpath); /* the rerun's file and, when it was stopped, its journal: an interrupted --floor leaves the
                    campaign's file as it was, without /summary/floor */
  snprintf(tmp, len, "%s.floor.h5.journal", o->out_path);
  unlink(tmp);
  free(fpath);
  free(tmp);
  c->base.sim_dt = f->dt;
  return rc;
}
