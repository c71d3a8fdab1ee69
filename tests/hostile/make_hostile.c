/* make_hostile.c: writes the HDF5 cases of the hostile corpus (tests/hostile/README.md) from
 * one good, finished campaign file: make_hostile GOOD.h5 OUTDIR. Each case is a copy of GOOD
 * with one thing forged by the raw HDF5 API (droprig's writer would refuse to write it):
 *   index_f64.h5      /trials member `index` stored as float64
 *   status_f64.h5     /trials member `status` stored as float64
 *   rows_forged.h5    /trials declares 200,000,000 rows (its extent; fill values), n_trials unchanged
 *   rows_open.h5      the same, marked unfinished (complete = 0: what --resume reads)
 *   resume_ts_cols.h5 unfinished, /timeseries/<first> with 3 columns instead of 15
 *   resume_nan.h5     unfinished, an ok row with a NaN result
 *   resume_status.h5  unfinished, a row with status 99
 *   resume_perm.h5    unfinished, two rows' index values swapped (their inputs no longer theirs)
 *   not_compound.h5   /trials a plain 1-D float64 dataset
 *   no_trials.h5      an HDF5 file without /trials
 * Exit 0, or 1 naming what failed. */
#define _POSIX_C_SOURCE 200809L
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5log.h"

static const char *good, *outdir;

static void die(const char *what) {
  fprintf(stderr, "make_hostile: %s\n", what);
  exit(1);
}

static void copy_file(const char *dst) {
  FILE *a = fopen(good, "rb"), *b = fopen(dst, "wb");
  if (!a || !b) die(dst);
  char buf[1 << 16];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, a)) > 0)
    if (fwrite(buf, 1, n, b) != n) die(dst);
  fclose(a);
  if (fclose(b) != 0) die(dst);
}

static void set_complete(hid_t f, long long v) {
  if (H5Aexists(f, "complete") > 0) H5Adelete(f, "complete");
  hid_t sp = H5Screate(H5S_SCALAR), a = H5Acreate2(f, "complete", H5T_STD_I64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0 || H5Awrite(a, H5T_NATIVE_LLONG, &v) < 0) die("complete attribute");
  H5Aclose(a);
  H5Sclose(sp);
}

/* /trials rewritten from rows (packed per s): member f64_col (or none) as float64, rows
 * stored, extent rows declared (>= n: fill rows after); every column in /trials (the
 * format 1 layout), so GOOD's /trials_arrays goes */
static void write_trials(hid_t f, const dr_schema *s, const void *rows, size_t n, const char *f64_col,
                         hsize_t extent) {
  H5Ldelete(f, "/trials", H5P_DEFAULT);
  if (H5Lexists(f, "/trials_arrays", H5P_DEFAULT) > 0) H5Ldelete(f, "/trials_arrays", H5P_DEFAULT);
  size_t sz = 0, off[DR_SCHEMA_MAX_COLS];
  for (int i = 0; i < s->ncols; i++) {
    int as_f64 = s->cols[i].type == DR_COL_F64 || (f64_col && !strcmp(s->cols[i].name, f64_col));
    off[i] = sz;
    sz += (size_t)s->cols[i].count * (as_f64 ? 8 : 4);
  }
  hid_t t = H5Tcreate(H5T_COMPOUND, sz);
  for (int i = 0; i < s->ncols; i++) {
    int as_f64 = s->cols[i].type == DR_COL_F64 || (f64_col && !strcmp(s->cols[i].name, f64_col));
    hid_t base = as_f64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT, mt = base;
    hsize_t d = (hsize_t)s->cols[i].count;
    if (d > 1) mt = H5Tarray_create2(base, 1, &d);
    H5Tinsert(t, s->cols[i].name, off[i], mt);
    if (d > 1) H5Tclose(mt);
  }
  char *buf = calloc(n ? n : 1, sz);
  for (size_t r = 0; r < n; r++)
    for (int i = 0; i < s->ncols; i++) {
      int as_f64 = s->cols[i].type == DR_COL_F64 || (f64_col && !strcmp(s->cols[i].name, f64_col));
      for (int k = 0; k < s->cols[i].count; k++) {
        char *dst = buf + r * sz + off[i] + (size_t)k * (as_f64 ? 8 : 4);
        if (s->cols[i].type == DR_COL_F64) memcpy(dst, &dr_row_f64(s, (void *)rows, r, i)[k], 8);
        else if (as_f64) {
          double v = dr_row_i32(s, (void *)rows, r, i)[k];
          memcpy(dst, &v, 8);
        } else memcpy(dst, &dr_row_i32(s, (void *)rows, r, i)[k], 4);
      }
    }
  hsize_t dims = n, maxd = H5S_UNLIMITED, chunk = 64;
  hid_t sp = H5Screate_simple(1, &dims, &maxd), pl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(pl, 1, &chunk);
  hid_t d = H5Dcreate2(f, "/trials", t, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
  if (d < 0 || (n && H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)) die("write /trials");
  if (extent > n && H5Dset_extent(d, &extent) < 0) die("extent");
  H5Dclose(d);
  H5Pclose(pl);
  H5Sclose(sp);
  H5Tclose(t);
  free(buf);
}

static hid_t open_copy(const char *name, char *path, size_t n) {
  snprintf(path, n, "%s/%s", outdir, name);
  copy_file(path);
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) die(path);
  return f;
}

int main(int argc, char **argv) {
  if (argc != 3) die("usage: make_hostile GOOD.h5 OUTDIR");
  good = argv[1];
  outdir = argv[2];
  dr_schema *s = malloc(sizeof *s);
  void *rows = NULL;
  size_t n = 0;
  char err[1024], p[4096];
  if (dr_h5_read_trials(good, s, &rows, &n, err, sizeof err) != 0 || n < 6) die(err);
  int cst = dr_schema_find(s, "status"), cft = dr_schema_find(s, "fall_time");
  if (cst != 1 || cft < 0 || s->cols[cft].type != DR_COL_F64) die("GOOD has no status / fall_time columns");
  hid_t f;
  f = open_copy("index_f64.h5", p, sizeof p);
  write_trials(f, s, rows, n, "index", n);
  H5Fclose(f);
  f = open_copy("status_f64.h5", p, sizeof p);
  write_trials(f, s, rows, n, "status", n);
  H5Fclose(f);
  f = open_copy("rows_forged.h5", p, sizeof p);
  write_trials(f, s, rows, n, NULL, 200000000);
  H5Fclose(f);
  f = open_copy("rows_open.h5", p, sizeof p);
  write_trials(f, s, rows, n, NULL, 200000000);
  set_complete(f, 0);
  H5Fclose(f);
  /* unfinished, the first stored series with 3 columns */
  f = open_copy("resume_ts_cols.h5", p, sizeof p);
  set_complete(f, 0);
  {
    hid_t g = H5Gopen2(f, "/timeseries", H5P_DEFAULT);
    char name[64] = "";
    if (g < 0 || H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, 0, name, sizeof name, H5P_DEFAULT) <= 0)
      die("GOOD has no /timeseries");
    H5Ldelete(g, name, H5P_DEFAULT);
    double v[4][3] = {{0, 1, 2}, {1, 1, 2}, {2, 1, 2}, {3, 1, 2}};
    hsize_t dims[2] = {4, 3};
    hid_t sp = H5Screate_simple(2, dims, NULL), d = H5Dcreate2(g, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT,
                                                              H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0) die("ts_cols");
    H5Dclose(d);
    H5Sclose(sp);
    H5Gclose(g);
  }
  H5Fclose(f);
  /* unfinished files with forged rows */
  size_t rsz = s->row_size;
  char *w = malloc(n * rsz);
  int ok_row = -1;
  for (size_t i = 0; i < n && ok_row < 0; i++)
    if (*dr_row_i32(s, rows, i, cst) == 0) ok_row = (int)i;
  if (ok_row < 0) die("GOOD has no ok row");
  memcpy(w, rows, n * rsz);
  *dr_row_f64(s, w, (size_t)ok_row, cft) = NAN;
  f = open_copy("resume_nan.h5", p, sizeof p);
  write_trials(f, s, w, n, NULL, n);
  set_complete(f, 0);
  H5Fclose(f);
  memcpy(w, rows, n * rsz);
  *dr_row_i32(s, w, 3, cst) = 99;
  f = open_copy("resume_status.h5", p, sizeof p);
  write_trials(f, s, w, n, NULL, n);
  set_complete(f, 0);
  H5Fclose(f);
  memcpy(w, rows, n * rsz);
  *dr_row_i32(s, w, 2, 0) = *dr_row_i32(s, rows, 5, 0);
  *dr_row_i32(s, w, 5, 0) = *dr_row_i32(s, rows, 2, 0);
  f = open_copy("resume_perm.h5", p, sizeof p);
  write_trials(f, s, w, n, NULL, n);
  set_complete(f, 0);
  H5Fclose(f);
  /* /trials not a table; no /trials */
  f = open_copy("not_compound.h5", p, sizeof p);
  H5Ldelete(f, "/trials", H5P_DEFAULT);
  {
    hsize_t dims = 4;
    double v[4] = {0, 1, 2, 3};
    hid_t sp = H5Screate_simple(1, &dims, NULL);
    hid_t d = H5Dcreate2(f, "/trials", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0) die("not_compound");
    H5Dclose(d);
    H5Sclose(sp);
  }
  H5Fclose(f);
  f = open_copy("no_trials.h5", p, sizeof p);
  H5Ldelete(f, "/trials", H5P_DEFAULT);
  H5Fclose(f);
  free(w);
  free(rows);
  free(s);
  return 0;
}
