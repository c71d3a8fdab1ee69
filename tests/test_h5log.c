/* test_h5log.c: campaign HDF5 file: round trip, overwrite refusal, sort/dedupe on finish,
 * resume after a real SIGKILL, timeseries, summary, bad-file errors, in-order appends and
 * the block reader of /trials (with /summary columns put a block at a time), h5dump, the
 * column reader (h5read.h): values, blocks, enums, units, attributes, its error messages, and
 * the two layouts (format 2: arrays in /trials_arrays; format 1: in /trials) read as the same
 * rows by every reader, resumed in place, a damaged pair of tables refused. Files are
 * written in the current directory (ctest: the build's tests/ folder). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <hdf5.h>

#include "dr_test.h"
#include "h5log.h"
#include "h5read.h"
#include "summary.h"

enum { C_INDEX, C_STATUS, C_X, C_M, C_FLAGS };

static void make_schema(dr_schema *s) {
  dr_schema_init(s);
  ENSURE(dr_schema_add(s, "index", DR_COL_I32, 1, "", "trial index") == C_INDEX);
  ENSURE(dr_schema_add(s, "status", DR_COL_I32, 1, "", "0 ok, else failure code") == C_STATUS);
  ENSURE(dr_schema_add(s, "x", DR_COL_F64, 1, "m", "drop height") == C_X);
  ENSURE(dr_schema_add(s, "m", DR_COL_F64, 9, "kg m^2", "inertia, row-major 3x3") == C_M);
  ENSURE(dr_schema_add(s, "flags", DR_COL_I32, 3, "", "three flags") == C_FLAGS);
  dr_schema_finish(s);
}

static void fill_row(const dr_schema *s, void *rows, size_t i, int index, int status) {
  *dr_row_i32(s, rows, i, C_INDEX) = index;
  *dr_row_i32(s, rows, i, C_STATUS) = status;
  *dr_row_f64(s, rows, i, C_X) = 0.5 * index;
  for (int k = 0; k < 9; k++) dr_row_f64(s, rows, i, C_M)[k] = index + 0.1 * k;
  int *f = dr_row_i32(s, rows, i, C_FLAGS);
  f[0] = index;
  f[1] = -index;
  f[2] = 7;
}

/* n rows with indices first..first+n-1, zeroed padding */
static void *make_rows(const dr_schema *s, int first, size_t n) {
  void *rows = calloc(n, s->row_size);
  if (!rows) abort();
  for (size_t i = 0; i < n; i++) fill_row(s, rows, i, first + (int)i, (first + (int)i) % 3);
  return rows;
}

static dr_h5_meta make_meta(int n_trials) {
  dr_h5_meta m;
  memset(&m, 0, sizeof m);
  m.version = "0.1.0-test";
  m.config_yaml = "campaign:\n  trials: 1000\n  seed: 12345\n";
  m.seed = UINT64_C(0xFEEDFACECAFEBEEF); /* > INT64_MAX: checks the unsigned round trip */
  m.n_trials = n_trials;
  m.shard = "2/4";
  return m;
}

static int contains(const char *s, const char *sub) { return strstr(s, sub) != NULL; }

static void test_schema(void) {
  dr_schema s;
  make_schema(&s);
  ENSURE(s.ncols == 5);
  ENSURE(s.cols[C_INDEX].offset == 0 && s.cols[C_STATUS].offset == 8);
  ENSURE(s.cols[C_X].offset == 16 && s.cols[C_M].offset == 24);
  ENSURE(s.cols[C_FLAGS].offset == 96 && s.row_size == 112);
  ENSURE(dr_schema_find(&s, "m") == C_M && dr_schema_find(&s, "nope") == -1);
  ENSURE(dr_schema_add(&s, "x", DR_COL_F64, 1, "", "") == -1);          /* duplicate */
  ENSURE(dr_schema_add(&s, "bad", 7, 1, "", "") == -1);                 /* unknown type */
  ENSURE(dr_schema_add(&s, "bad", DR_COL_F64, 0, "", "") == -1);        /* count */
  ENSURE(dr_schema_add(&s, "u", DR_COL_F64, 1, "0123456789abcdef", "") == -1); /* unit too long */
  ENSURE(s.row_size == 112); /* failed adds leave a finished schema alone */
}

static void test_roundtrip(void) {
  const char *path = "test_h5log_basic.h5";
  char err[512] = "";
  dr_schema s;
  make_schema(&s);
  dr_h5_meta meta = make_meta(600);
  meta.created = "2024-05-01T12:34:56Z";
  dr_h5 *h = NULL;
  ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0);
  if (!h) {
    fprintf(stderr, "%s\n", err);
    return;
  }
  ENSURE(dr_h5_n_trials(h) == 600 && strcmp(dr_h5_path(h), path) == 0);
  void *rows = make_rows(&s, 0, 600);
  for (int b = 0; b < 6; b++) {
    ENSURE(dr_h5_append(h, (char *)rows + (size_t)b * 100 * s.row_size, 100, err, sizeof err) == 0);
    ENSURE(dr_h5_flush(h, err, sizeof err) == 0);
  }
  /* out-of-range index is refused and names the value */
  void *bad = make_rows(&s, 600, 1);
  ENSURE(dr_h5_append(h, bad, 1, err, sizeof err) == DR_FAIL);
  ENSURE(contains(err, path) && contains(err, "600"));
  free(bad);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);

  dr_schema got;
  void *back = NULL;
  size_t n = 0;
  ENSURE(dr_h5_read_trials(path, &got, &back, &n, err, sizeof err) == 0);
  ENSURE(n == 600);
  ENSURE(dr_schema_equal(&got, &s));
  ENSURE(got.row_size == s.row_size);
  ENSURE(strcmp(got.cols[C_M].unit, "kg m^2") == 0);
  ENSURE(strcmp(got.cols[C_X].doc, "drop height") == 0);
  ENSURE(back && n == 600 && memcmp(back, rows, 600 * s.row_size) == 0);
  free(back);
  free(rows);

  dr_h5_meta_read mr;
  ENSURE(dr_h5_read_meta(path, &mr, err, sizeof err) == 0);
  ENSURE(strcmp(mr.version, "0.1.0-test") == 0);
  ENSURE(strcmp(mr.config_yaml, meta.config_yaml) == 0);
  ENSURE(strcmp(mr.created, "2024-05-01T12:34:56Z") == 0);
  ENSURE(strcmp(mr.shard, "2/4") == 0);
  ENSURE(mr.seed == UINT64_C(0xFEEDFACECAFEBEEF));
  ENSURE(mr.n_trials == 600 && mr.format_version == DR_H5_FORMAT_VERSION && DR_H5_FORMAT_VERSION == 2);
  dr_h5_meta_read_free(&mr);

  /* default created = now, ISO-8601 UTC */
  meta.created = NULL;
  meta.shard = NULL;
  ENSURE(dr_h5_create("test_h5log_now.h5", 1, &meta, &s, &h, err, sizeof err) == 0);
  if (h) ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  ENSURE(dr_h5_read_meta("test_h5log_now.h5", &mr, err, sizeof err) == 0);
  ENSURE(mr.created && strlen(mr.created) == 20 && mr.created[10] == 'T' && mr.created[19] == 'Z');
  ENSURE(mr.shard && strcmp(mr.shard, "0/1") == 0);
  dr_h5_meta_read_free(&mr);
  ENSURE(dr_h5_read_trials("test_h5log_now.h5", &got, &back, &n, err, sizeof err) == 0);
  ENSURE(n == 0 && back == NULL);
}

static int read_file(const char *path, char *buf, size_t cap, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  *len = fread(buf, 1, cap, f);
  fclose(f);
  return 0;
}

static void test_refuse_overwrite(void) {
  const char *path = "test_h5log_exists.h5";
  const char *precious = "precious results, not HDF5\n";
  FILE *f = fopen(path, "wb");
  ENSURE(f != NULL);
  if (!f) return;
  fputs(precious, f);
  fclose(f);
  struct stat before, after;
  ENSURE(stat(path, &before) == 0);
  dr_schema s;
  make_schema(&s);
  dr_h5_meta meta = make_meta(10);
  dr_h5 *h = (dr_h5 *)&s; /* must become NULL */
  char err[512] = "";
  ENSURE(dr_h5_create(path, 0, &meta, &s, &h, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(h == NULL);
  ENSURE(contains(err, path) && contains(err, "exists; use --force"));
  ENSURE(stat(path, &after) == 0);
  ENSURE(after.st_size == before.st_size);
  ENSURE(after.st_mtim.tv_sec == before.st_mtim.tv_sec &&
         after.st_mtim.tv_nsec == before.st_mtim.tv_nsec);
  char buf[256];
  size_t len = 0;
  ENSURE(read_file(path, buf, sizeof buf, &len) == 0);
  ENSURE(len == strlen(precious) && memcmp(buf, precious, len) == 0);

  /* a config far above HDF5's 64 KiB compact-attribute limit (strings are variable-length) */
  enum { BIG = 300000 };
  char *big = malloc(BIG + 1);
  if (!big) abort();
  for (size_t i = 0; i < BIG; i++) big[i] = (i % 61 == 60) ? '\n' : (char)('a' + i % 26);
  big[BIG] = '\0';
  meta.config_yaml = big;
  ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0); /* --force */
  if (!h) {
    free(big);
    return;
  }
  void *rows = make_rows(&s, 0, 10);
  ENSURE(dr_h5_append(h, rows, 10, err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  dr_schema got;
  void *back = NULL;
  size_t n = 0;
  ENSURE(dr_h5_read_trials(path, &got, &back, &n, err, sizeof err) == 0);
  ENSURE(n == 10 && back && memcmp(back, rows, 10 * s.row_size) == 0);
  free(back);
  free(rows);
  dr_h5_meta_read mr;
  ENSURE(dr_h5_read_meta(path, &mr, err, sizeof err) == 0);
  ENSURE(mr.config_yaml && strcmp(mr.config_yaml, big) == 0);
  dr_h5_meta_read_free(&mr);
  free(big);
}

static void test_sort_dedupe_on_finish(void) {
  const char *path = "test_h5log_dedupe.h5";
  char err[512] = "";
  dr_schema s;
  make_schema(&s);
  dr_h5_meta meta = make_meta(10);
  dr_h5 *h = NULL;
  ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0);
  if (!h) return;
  static const int order[] = {5, 3, 3, 9, 0, 5, 3};
  enum { N = sizeof order / sizeof order[0] };
  void *rows = calloc(N, s.row_size);
  for (size_t i = 0; i < N; i++) fill_row(&s, rows, i, order[i], 100 + (int)i); /* status = position */
  ENSURE(dr_h5_append(h, rows, 3, err, sizeof err) == 0);
  ENSURE(dr_h5_flush(h, err, sizeof err) == 0);
  ENSURE(dr_h5_append(h, (char *)rows + 3 * s.row_size, N - 3, err, sizeof err) == 0);
  void *all = NULL;
  size_t n = 0;
  ENSURE(dr_h5_read_all(h, &all, &n, err, sizeof err) == 0);
  ENSURE(n == 4);
  free(all);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  dr_schema got;
  ENSURE(dr_h5_read_trials(path, &got, &all, &n, err, sizeof err) == 0);
  ENSURE(n == 4);
  if (n == 4) {
    static const int want_index[] = {0, 3, 5, 9}, want_status[] = {104, 101, 100, 103};
    for (size_t i = 0; i < 4; i++) {
      ENSURE(*dr_row_i32(&got, all, i, C_INDEX) == want_index[i]);
      ENSURE(*dr_row_i32(&got, all, i, C_STATUS) == want_status[i]); /* first row kept */
      ENSURE(*dr_row_f64(&got, all, i, C_X) == 0.5 * want_index[i]);
    }
  }
  free(all);
  /* the in-memory helper does the same */
  size_t m = N;
  ENSURE(dr_rows_sort_dedupe(&s, rows, &m) == 0 && m == 4);
  ENSURE(*dr_row_i32(&s, rows, 1, C_INDEX) == 3 && *dr_row_i32(&s, rows, 1, C_STATUS) == 101);
  free(rows);
}

/* child: flush 300 rows (and a timeseries), leave 100 rows pending, SIGKILL itself */
static void killed_writer(const char *path, const dr_schema *s) {
  char err[512];
  dr_h5_meta meta = make_meta(1000);
  dr_h5 *h = NULL;
  if (dr_h5_create(path, 1, &meta, s, &h, err, sizeof err) != 0) _exit(3);
  void *rows = make_rows(s, 0, 400);
  double ts[6] = {1, 2, 3, 4, 5, 6};
  const char *names[3] = {"t", "z", "vz"};
  for (int b = 0; b < 3; b++) {
    if (b == 1 && dr_h5_write_timeseries(h, 7, 2, 3, ts, names, NULL, err, sizeof err) != 0)
      _exit(4);
    if (dr_h5_append(h, (char *)rows + (size_t)b * 100 * s->row_size, 100, err, sizeof err) != 0)
      _exit(5);
    if (dr_h5_flush(h, err, sizeof err) != 0) _exit(6);
  }
  /* pending: appended and a timeseries written, never flushed */
  if (dr_h5_write_timeseries(h, 350, 2, 3, ts, names, NULL, err, sizeof err) != 0) _exit(7);
  if (dr_h5_append(h, (char *)rows + 300 * s->row_size, 100, err, sizeof err) != 0) _exit(8);
  raise(SIGKILL);
  _exit(9);
}

static void test_resume_after_sigkill(void) {
  const char *path = "test_h5log_killed.h5";
  dr_schema s;
  make_schema(&s);
  fflush(NULL);
  pid_t pid = fork();
  ENSURE(pid >= 0);
  if (pid < 0) return;
  if (pid == 0) killed_writer(path, &s);
  int wst = 0;
  ENSURE(waitpid(pid, &wst, 0) == pid);
  ENSURE(WIFSIGNALED(wst) && WTERMSIG(wst) == SIGKILL);
  if (!(WIFSIGNALED(wst) && WTERMSIG(wst) == SIGKILL)) {
    fprintf(stderr, "child status %d\n", WIFEXITED(wst) ? WEXITSTATUS(wst) : -1);
    return;
  }

  char err[512] = "";
  /* a different configuration is refused clearly */
  dr_schema other;
  make_schema(&other);
  other.cols[C_X].type = DR_COL_I32;
  dr_schema_finish(&other);
  dr_h5 *h = NULL;
  ENSURE(dr_h5_open_resume(path, &other, &h, NULL, err, sizeof err) != 0 && h == NULL);
  ENSURE(contains(err, path) && contains(err, "column 2") && contains(err, "'x'"));
  fprintf(stderr, "   expected error: %s\n", err);

  unsigned char *done = NULL;
  ENSURE(dr_h5_open_resume(path, &s, &h, &done, err, sizeof err) == 0);
  if (!h) {
    fprintf(stderr, "%s\n", err);
    return;
  }
  ENSURE(dr_h5_n_trials(h) == 1000);
  int ndone = 0, prefix = 1;
  for (int i = 0; i < 1000; i++) {
    ndone += done[i];
    if (done[i] != (i < 300)) prefix = 0;
  }
  ENSURE(ndone == 300 && prefix); /* exactly the flushed rows */
  free(done);
  void *all = NULL, *want = make_rows(&s, 0, 1000);
  size_t n = 0;
  ENSURE(dr_h5_read_all(h, &all, &n, err, sizeof err) == 0);
  ENSURE(n == 300 && all && memcmp(all, want, 300 * s.row_size) == 0);
  free(all);
  /* finish the campaign: rows in a scrambled order, one trial rerun twice */
  for (int i = 999; i >= 300; i -= 100) {
    int lo = i - 99;
    ENSURE(dr_h5_append(h, (char *)want + (size_t)lo * s.row_size, 100, err, sizeof err) == 0);
  }
  ENSURE(dr_h5_append(h, (char *)want + 500 * s.row_size, 1, err, sizeof err) == 0);
  double ts[6] = {1, 2, 3, 4, 5, 6};
  const char *names[3] = {"t", "z", "vz"};
  ENSURE(dr_h5_write_timeseries(h, 350, 2, 3, ts, names, NULL, err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);

  /* a run that was never killed gives the identical table */
  dr_h5_meta meta = make_meta(1000);
  ENSURE(dr_h5_create("test_h5log_fresh.h5", 1, &meta, &s, &h, err, sizeof err) == 0);
  if (h) {
    ENSURE(dr_h5_append(h, want, 1000, err, sizeof err) == 0);
    ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  }
  dr_schema g1, g2;
  void *r1 = NULL, *r2 = NULL;
  size_t n1 = 0, n2 = 0;
  ENSURE(dr_h5_read_trials(path, &g1, &r1, &n1, err, sizeof err) == 0);
  ENSURE(dr_h5_read_trials("test_h5log_fresh.h5", &g2, &r2, &n2, err, sizeof err) == 0);
  ENSURE(n1 == 1000 && n2 == 1000 && dr_schema_equal(&g1, &g2));
  ENSURE(r1 && r2 && memcmp(r1, r2, 1000 * s.row_size) == 0);
  ENSURE(r1 && memcmp(r1, want, 1000 * s.row_size) == 0);
  free(r1);
  free(r2);
  free(want);
  int *idx = NULL, nts = 0;
  ENSURE(dr_h5_list_timeseries(path, &idx, &nts, err, sizeof err) == 0);
  ENSURE(nts == 2 && idx && idx[0] == 7 && idx[1] == 350);
  free(idx);
}

static void test_timeseries(void) {
  const char *path = "test_h5log_ts.h5";
  char err[512] = "";
  dr_schema s;
  make_schema(&s);
  dr_h5_meta meta = make_meta(20);
  dr_h5 *h = NULL;
  ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0);
  if (!h) return;
  enum { NS = 5000, NC = 4 };
  double *data = malloc(NS * NC * sizeof *data);
  if (!data) abort();
  for (int i = 0; i < NS * NC; i++) data[i] = 0.001 * i - 3.0;
  const char *names[NC] = {"t", "z", "vz", "load"};
  const char *units[NC] = {"s", "m", "m/s", "N"};
  ENSURE(dr_h5_write_timeseries(h, 12, NS, NC, data, names, units, err, sizeof err) == 0);
  ENSURE(dr_h5_write_timeseries(h, 4, 2, NC, data, names, NULL, err, sizeof err) == 0);
  ENSURE(dr_h5_write_timeseries(h, 4, 3, NC, data, names, units, err, sizeof err) == 0); /* rerun */
  ENSURE(dr_h5_write_timeseries(h, 20, 3, NC, data, names, units, err, sizeof err) == DR_FAIL);
  ENSURE(contains(err, "20"));
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);

  int *idx = NULL, n = 0;
  ENSURE(dr_h5_list_timeseries(path, &idx, &n, err, sizeof err) == 0);
  ENSURE(n == 2 && idx && idx[0] == 4 && idx[1] == 12);
  free(idx);
  dr_h5_timeseries ts;
  ENSURE(dr_h5_read_timeseries(path, 12, &ts, err, sizeof err) == 0);
  ENSURE(ts.index == 12 && ts.nsamples == NS && ts.nchan == NC);
  ENSURE(ts.data && memcmp(ts.data, data, NS * NC * sizeof *data) == 0);
  for (int c = 0; c < NC && ts.names && ts.units; c++) {
    ENSURE(strcmp(ts.names[c], names[c]) == 0);
    ENSURE(strcmp(ts.units[c], units[c]) == 0);
  }
  dr_h5_timeseries_free(&ts);
  ENSURE(dr_h5_read_timeseries(path, 4, &ts, err, sizeof err) == 0);
  ENSURE(ts.nsamples == 3 && ts.units && strcmp(ts.units[2], "m/s") == 0);
  dr_h5_timeseries_free(&ts);
  ENSURE(dr_h5_read_timeseries(path, 5, &ts, err, sizeof err) == DR_FAIL);
  ENSURE(contains(err, path) && contains(err, "/timeseries/5"));
  free(data);
}

static void test_summary_and_attrs(void) {
  const char *path = "test_h5log_summary.h5";
  char err[512] = "";
  dr_schema s;
  make_schema(&s);
  dr_h5_meta meta = make_meta(5);
  dr_h5 *h = NULL;
  ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0);
  if (!h) return;
  dr_schema ss;
  dr_schema_init(&ss);
  dr_schema_add(&ss, "height", DR_COL_F64, 1, "m", "drop height bin");
  dr_schema_add(&ss, "retained", DR_COL_I32, 1, "", "trials retained");
  dr_schema_add(&ss, "ci", DR_COL_F64, 2, "", "Wilson 95% interval");
  dr_schema_finish(&ss);
  void *rows = calloc(3, ss.row_size);
  for (size_t i = 0; i < 3; i++) {
    *dr_row_f64(&ss, rows, i, 0) = 1.0 + (double)i;
    *dr_row_i32(&ss, rows, i, 1) = 10 - (int)i;
    dr_row_f64(&ss, rows, i, 2)[0] = 0.1 * (double)i;
    dr_row_f64(&ss, rows, i, 2)[1] = 0.9;
  }
  ENSURE(dr_h5_write_summary_table(h, "retention", &ss, rows, 3, err, sizeof err) == 0);
  ENSURE(dr_h5_write_summary_table(h, "retention", &ss, rows, 3, err, sizeof err) == 0); /* replace */
  ENSURE(dr_h5_write_summary_table(h, "a/b", &ss, rows, 3, err, sizeof err) == DR_FAIL);
  ENSURE(dr_h5_write_attr_str(h, "/summary", "verdict", "pass", err, sizeof err) == 0);
  ENSURE(dr_h5_write_attr_f64(h, "/summary/retention", "z", 1.959964, err, sizeof err) == 0);
  ENSURE(dr_h5_write_attr_int(h, "/", "n_done", 5, err, sizeof err) == 0);
  ENSURE(dr_h5_write_attr_str(h, "/nowhere", "x", "y", err, sizeof err) == DR_FAIL);
  ENSURE(contains(err, "/nowhere"));
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  dr_schema got;
  void *back = NULL;
  size_t n = 0;
  ENSURE(dr_h5_read_table(path, "/summary/retention", &got, &back, &n, err, sizeof err) == 0);
  ENSURE(n == 3 && dr_schema_equal(&got, &ss) && back && memcmp(back, rows, 3 * ss.row_size) == 0);
  ENSURE(strcmp(got.cols[2].doc, "Wilson 95% interval") == 0);
  free(back);
  free(rows);
  char *v = NULL;
  ENSURE(dr_h5_read_attr_str(path, "/summary", "verdict", &v, err, sizeof err) == 0);
  ENSURE(v && strcmp(v, "pass") == 0);
  free(v);
  double z = 0, nd = 0;
  ENSURE(dr_h5_read_attr_f64(path, "/summary/retention", "z", &z, err, sizeof err) == 0);
  ENSURE(z == 1.959964);
  ENSURE(dr_h5_read_attr_f64(path, "/", "n_done", &nd, err, sizeof err) == 0 && nd == 5.0);
  ENSURE(dr_h5_read_attr_f64(path, "/", "missing", &z, err, sizeof err) == DR_FAIL);
  ENSURE(contains(err, "missing"));
}

static void test_bad_files(void) {
  char err[512] = "";
  dr_schema s, got;
  make_schema(&s);
  void *rows = NULL;
  size_t n = 0;
  const char *text = "test_h5log_text.h5";
  FILE *f = fopen(text, "wb");
  if (f) {
    fputs("index,status\n0,0\n", f);
    fclose(f);
  }
  ENSURE(dr_h5_read_trials(text, &got, &rows, &n, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(contains(err, text) && contains(err, "not a droprig campaign file"));
  fprintf(stderr, "   expected error: %s\n", err);
  dr_h5 *h = NULL;
  ENSURE(dr_h5_open_resume(text, &s, &h, NULL, err, sizeof err) == DR_BAD_INPUT && h == NULL);
  ENSURE(contains(err, "not a droprig campaign file"));

  /* a foreign HDF5 file: valid, but no /trials */
  const char *foreign = "test_h5log_foreign.h5";
  hid_t fid = H5Fcreate(foreign, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ENSURE(fid >= 0);
  if (fid >= 0) {
    hid_t g = H5Gcreate2(fid, "/data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(fid);
  }
  ENSURE(dr_h5_read_trials(foreign, &got, &rows, &n, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(contains(err, foreign) && contains(err, "not a droprig campaign file (no /trials dataset)"));
  fprintf(stderr, "   expected error: %s\n", err);
  dr_h5_meta_read mr;
  ENSURE(dr_h5_read_meta(foreign, &mr, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(dr_h5_open_resume(foreign, &s, &h, NULL, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(contains(err, "no /trials dataset"));
  int *idx = NULL, nts = 0;
  ENSURE(dr_h5_list_timeseries(foreign, &idx, &nts, err, sizeof err) == DR_BAD_INPUT);

  ENSURE(dr_h5_read_trials("test_h5log_does_not_exist.h5", &got, &rows, &n, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(contains(err, "test_h5log_does_not_exist.h5") && contains(err, "No such file"));
  ENSURE(dr_h5_open_resume("test_h5log_does_not_exist.h5", &s, &h, NULL, err, sizeof err) == DR_BAD_INPUT);

  /* a bad schema for create: column 0 must be index */
  dr_schema bad;
  dr_schema_init(&bad);
  dr_schema_add(&bad, "status", DR_COL_I32, 1, "", "");
  dr_schema_add(&bad, "index", DR_COL_I32, 1, "", "");
  dr_schema_finish(&bad);
  dr_h5_meta meta = make_meta(3);
  ENSURE(dr_h5_create("test_h5log_badschema.h5", 1, &meta, &bad, &h, err, sizeof err) == DR_FAIL);
  ENSURE(contains(err, "index"));
  ENSURE(access("test_h5log_badschema.h5", F_OK) != 0); /* nothing left behind */
}

/* the column reader on the round-trip file (test_roundtrip wrote it) and on bad input */
static void test_h5read(void) {
  const char *path = "test_h5log_basic.h5";
  char err[512] = "";
  dr_h5r *r = NULL;
  dr_h5r_table *t = NULL;
  ENSURE(dr_h5r_open(path, &r, err, sizeof err) == 0 && r);
  if (!r) return;
  ENSURE(dr_h5r_exists(r, "/trials") && dr_h5r_exists(r, "/") && !dr_h5r_exists(r, "/summary/nope"));
  ENSURE(dr_h5r_table_open(r, "/trials", &t, err, sizeof err) == 0 && t);
  if (t) {
    ENSURE(dr_h5r_table_nrows(t) == 600);
    int ci = dr_h5r_table_find(t, "index"), cs = dr_h5r_table_find(t, "status"), cx = dr_h5r_table_find(t, "x");
    int cm = dr_h5r_table_find(t, "m"), cf = dr_h5r_table_find(t, "flags");
    ENSURE(ci == C_INDEX && cs == C_STATUS && cx == C_X && cm == C_M && cf == C_FLAGS);
    ENSURE(dr_h5r_table_find(t, "nope") == -1);
    ENSURE(dr_h5r_table_member(t, cx)->kind == DR_H5R_FLOAT && dr_h5r_table_member(t, cx)->count == 1);
    ENSURE(dr_h5r_table_member(t, cm)->count == 9 && dr_h5r_table_member(t, cf)->kind == DR_H5R_INT);
    ENSURE(dr_h5r_table_member(t, cs)->kind == DR_H5R_ENUM); /* status is a code column */
    char name[32];
    ENSURE(dr_h5r_table_enum_name(t, cs, 0, name, sizeof name) == 0 && !strcmp(name, "ok"));
    ENSURE(dr_h5r_table_enum_name(t, cx, 0, name, sizeof name) != 0);
    double *x = malloc(600 * sizeof *x);
    int *st = malloc(600 * sizeof *st);
    ENSURE(dr_h5r_column_f64(t, "x", x, err, sizeof err) == 0 && x[0] == 0.0 && x[599] == 299.5);
    ENSURE(dr_h5r_column_int(t, "status", st, err, sizeof err) == 0 && st[4] == 1 && st[5] == 2);
    ENSURE(dr_h5r_column_int(t, "x", st, err, sizeof err) == DR_FAIL); /* 0.5: not an int */
    ENSURE(contains(err, path) && contains(err, "/trials") && contains(err, "'x'") && contains(err, "row 1"));
    ENSURE(dr_h5r_column_f64(t, "nope", x, err, sizeof err) == DR_FAIL);
    ENSURE(contains(err, path) && contains(err, "/trials has no member 'nope'"));
    ENSURE(dr_h5r_column_f64(t, "m", x, err, sizeof err) != 0 && contains(err, "'m' is not a scalar number"));
    /* a block of rows 10..12 of (flags, x, m): 3 + 1 + 9 doubles per row */
    int sel[3] = {cf, cx, cm};
    double blk[3 * 13];
    ENSURE(dr_h5r_table_read(t, sel, 3, 10, 3, blk, err, sizeof err) == 0);
    ENSURE(blk[0] == 10 && blk[1] == -10 && blk[2] == 7 && blk[3] == 5.0 && blk[4] == 10.0);
    ENSURE(fabs(blk[12] - 10.8) < 1e-12 && blk[13] == 11 && blk[16] == 5.5); /* m[8] of row 10; row 11 */
    ENSURE(dr_h5r_table_read(t, sel, 3, 599, 2, blk, err, sizeof err) == DR_FAIL);
    ENSURE(contains(err, path) && contains(err, "/trials has 600 rows"));
    char **units = NULL;
    ENSURE(dr_h5r_table_member_strings(t, "units", &units) == 1 && units && !strcmp(units[C_M], "kg m^2"));
    dr_h5r_strings_free(units, dr_h5r_table_nmembers(t));
    ENSURE(dr_h5r_table_member_strings(t, "nope", &units) == 0 && units == NULL);
    free(x);
    free(st);
  }
  dr_h5r_table_close(t);
  char *v = NULL;
  double d = 0;
  ENSURE(dr_h5r_attr_str(r, "/", "shard", &v, err, sizeof err) == 0 && v && !strcmp(v, "2/4"));
  free(v);
  ENSURE(dr_h5r_attr_f64(r, "/", "n_trials", &d, err, sizeof err) == 0 && d == 600.0);
  ENSURE(dr_h5r_attr_f64(r, "/", "shard", &d, err, sizeof err) == DR_FAIL && contains(err, "not a scalar number"));
  ENSURE(dr_h5r_attr_str(r, "/", "nope", &v, err, sizeof err) != 0 && v == NULL);
  ENSURE(contains(err, path) && contains(err, "has no attribute nope"));
  ENSURE(dr_h5r_attr_str(r, "/summary/x", "a", &v, err, sizeof err) != 0 && contains(err, "/summary/x does not exist"));
  /* datasets that are not tables */
  ENSURE(dr_h5r_table_open(r, "/columns_nope", &t, err, sizeof err) != 0 && t == NULL);
  ENSURE(contains(err, path) && contains(err, "no /columns_nope dataset"));
  dr_h5r_close(r);

  const char *foreign = "test_h5log_foreign2.h5";
  hid_t fid = H5Fcreate(foreign, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ENSURE(fid >= 0);
  if (fid >= 0) {
    hsize_t dims[1] = {4};
    double vals[4] = {1, 2, 3, 4};
    hid_t sp = H5Screate_simple(1, dims, NULL);
    hid_t ds = H5Dcreate2(fid, "/trials", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vals);
    H5Dclose(ds);
    H5Sclose(sp);
    H5Fclose(fid);
  }
  ENSURE(dr_h5r_open(foreign, &r, err, sizeof err) == 0);
  if (r) {
    /* the campaign table: a foreign file is bad input */
    ENSURE(dr_h5r_table_open(r, "/trials", &t, err, sizeof err) == DR_BAD_INPUT);
    ENSURE(contains(err, foreign) && contains(err, "/trials is not a compound (table) dataset"));
    dr_h5r_close(r);
  }
  ENSURE(dr_h5r_open("test_h5log_text.h5", &r, err, sizeof err) == DR_BAD_INPUT && r == NULL); /* test_bad_files wrote it */
  ENSURE(contains(err, "test_h5log_text.h5: cannot open as HDF5"));
  ENSURE(dr_h5r_open("test_h5log_does_not_exist.h5", &r, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(contains(err, "test_h5log_does_not_exist.h5"));
  /* a campaign file, or a message naming the file and what it lacks */
  ENSURE(dr_h5r_open_campaign(path, &r, err, sizeof err) == 0 && r);
  dr_h5r_close(r);
  ENSURE(dr_h5r_open_campaign("test_h5log_foreign.h5", &r, err, sizeof err) == DR_BAD_INPUT && r == NULL);
  ENSURE(contains(err, "test_h5log_foreign.h5: not a droprig campaign file (no /trials dataset)"));
  ENSURE(dr_h5r_open_campaign("test_h5log_text.h5", &r, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(contains(err, "test_h5log_text.h5: not a droprig campaign file (not an HDF5 file"));
  ENSURE(dr_h5r_open_campaign("test_h5log_does_not_exist.h5", &r, err, sizeof err) != 0);
  ENSURE(contains(err, "test_h5log_does_not_exist.h5: cannot open campaign file: No such file"));
  ENSURE(dr_h5r_open_campaign(".", &r, err, sizeof err) != 0 && contains(err, "is a directory"));
}

/* appends of strictly increasing indices are left as written by dr_h5_finish (nothing read
 * back); a batch that goes back (across appends) is still sorted. The block reader gives
 * dr_h5_read_trials's rows, and /summary columns put block by block equal the whole-table
 * input. */
static void test_in_order_and_blocks(void) {
  const char *path = "test_h5log_blocks.h5";
  char err[512] = "";
  dr_schema s;
  make_schema(&s);
  dr_h5_meta meta = make_meta(20);
  static const int batches[2][2][3] = {{{0, 2, 4}, {5, 9, 11}}, {{0, 2, 4}, {3, 9, 11}}};
  for (int b = 0; b < 2; b++) {
    dr_h5 *h = NULL;
    ENSURE(dr_h5_create(path, 1, &meta, &s, &h, err, sizeof err) == 0);
    if (!h) return;
    void *rows = calloc(6, s.row_size);
    for (int a = 0; a < 2; a++)
      for (int i = 0; i < 3; i++) fill_row(&s, rows, (size_t)(3 * a + i), batches[b][a][i], 0);
    ENSURE(dr_h5_append(h, rows, 3, err, sizeof err) == 0);
    ENSURE(dr_h5_append(h, (char *)rows + 3 * s.row_size, 3, err, sizeof err) == 0);
    ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
    dr_schema got;
    void *all = NULL;
    size_t n = 0;
    ENSURE(dr_h5_read_trials(path, &got, &all, &n, err, sizeof err) == 0 && n == 6);
    for (size_t i = 1; all && i < n; i++) /* sorted either way */
      ENSURE(*dr_row_i32(&got, all, i - 1, C_INDEX) < *dr_row_i32(&got, all, i, C_INDEX));
    if (b == 0 && all) ENSURE(memcmp(all, rows, 6 * s.row_size) == 0); /* as appended */
    /* the block reader: blocks of 4, then 2 */
    dr_schema bs;
    dr_h5_trials_reader *rd = NULL;
    size_t bn = 0;
    ENSURE(dr_h5_trials_open(path, &bs, &rd, &bn, err, sizeof err) == 0 && bn == 6);
    char *blk = calloc(6, s.row_size);
    ENSURE(dr_h5_trials_read(rd, 0, 4, blk, err, sizeof err) == 0);
    ENSURE(dr_h5_trials_read(rd, 4, 2, blk + 4 * s.row_size, err, sizeof err) == 0);
    ENSURE(all && memcmp(blk, all, 6 * s.row_size) == 0);
    ENSURE(dr_h5_trials_read(rd, 5, 2, blk, err, sizeof err) != 0 && contains(err, "past"));
    dr_h5_trials_close(rd);
    /* /summary input: one put of all rows, or puts of 4 then 2 */
    dr_summary_input whole;
    double *cols = NULL;
    dr_summary_cols sc;
    ENSURE(dr_summary_input_from_rows(&got, all, n, &whole, &cols) == 0);
    ENSURE(dr_summary_cols_init(&sc, &got, n) == 0);
    dr_summary_cols_put(&sc, &got, blk, 0, 4);
    dr_summary_cols_put(&sc, &got, blk + 4 * s.row_size, 4, 2);
    ENSURE(whole.status && sc.in.status && memcmp(whole.status, sc.in.status, n * sizeof(double)) == 0);
    ENSURE(!sc.in.height && !whole.height); /* no such column */
    dr_summary_cols_free(&sc);
    free(cols);
    free(blk);
    free(all);
    free(rows);
  }
  remove(path);
}

/* ---- the two layouts: format 2 (scalars in /trials, arrays in /trials_arrays) and format 1
 * (arrays in /trials) read as the same rows; a damaged pair of tables is refused ---- */

enum { L_INDEX, L_STATUS, L_M, L_X, L_FLAGS }; /* arrays in the middle, as in a campaign's row */

static void make_schema_mid(dr_schema *s) {
  dr_schema_init(s);
  ENSURE(dr_schema_add(s, "index", DR_COL_I32, 1, "", "trial index") == L_INDEX);
  ENSURE(dr_schema_add(s, "status", DR_COL_I32, 1, "", "0 ok") == L_STATUS);
  ENSURE(dr_schema_add(s, "m", DR_COL_F64, 9, "kg m^2", "inertia") == L_M);
  ENSURE(dr_schema_add(s, "x", DR_COL_F64, 1, "m", "drop height") == L_X);
  ENSURE(dr_schema_add(s, "flags", DR_COL_I32, 3, "", "three flags") == L_FLAGS);
  dr_schema_finish(s);
}

static void *make_rows_mid(const dr_schema *s, const int *idx, size_t n) {
  void *rows = calloc(n, s->row_size);
  if (!rows) abort();
  for (size_t i = 0; i < n; i++) {
    *dr_row_i32(s, rows, i, L_INDEX) = idx[i];
    *dr_row_i32(s, rows, i, L_STATUS) = idx[i] % 3;
    *dr_row_f64(s, rows, i, L_X) = 0.25 * idx[i];
    for (int k = 0; k < 9; k++) dr_row_f64(s, rows, i, L_M)[k] = idx[i] * 10 + k;
    for (int k = 0; k < 3; k++) dr_row_i32(s, rows, i, L_FLAGS)[k] = idx[i] - k;
  }
  return rows;
}

/* a finished format 2 file of rows (appended in the given order) */
static void write_mid(const char *path, const dr_schema *s, const void *rows, size_t n) {
  char err[512];
  dr_h5_meta meta = make_meta(20);
  dr_h5 *h = NULL;
  ENSURE(dr_h5_create(path, 1, &meta, s, &h, err, sizeof err) == 0);
  if (!h) return;
  ENSURE(dr_h5_append(h, rows, n, err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
}

/* the file's /trials rewritten as format 1: every column of s in order (native types, arrays
 * inside, plain int32 codes), no /trials_arrays, format_version 1 */
static void to_format1(const char *path, const dr_schema *s, const void *rows, size_t n) {
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  ENSURE(f >= 0);
  if (f < 0) return;
  H5Ldelete(f, "/trials", H5P_DEFAULT);
  H5Ldelete(f, "/trials_arrays", H5P_DEFAULT);
  hid_t t = H5Tcreate(H5T_COMPOUND, s->row_size);
  for (int i = 0; i < s->ncols; i++) {
    hid_t mt = s->cols[i].type == DR_COL_F64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT;
    hsize_t d = (hsize_t)s->cols[i].count;
    if (d > 1) mt = H5Tarray_create2(mt, 1, &d);
    H5Tinsert(t, s->cols[i].name, s->cols[i].offset, mt);
    if (d > 1) H5Tclose(mt);
  }
  hsize_t dims = n, maxd = H5S_UNLIMITED, chunk = 16;
  hid_t sp = H5Screate_simple(1, &dims, &maxd), pl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(pl, 1, &chunk);
  hid_t d = H5Dcreate2(f, "/trials", t, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
  ENSURE(d >= 0 && H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows) >= 0);
  H5Dclose(d);
  H5Pclose(pl);
  H5Sclose(sp);
  H5Tclose(t);
  int one = 1;
  H5Adelete(f, "format_version");
  sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(f, "format_version", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
  ENSURE(a >= 0 && H5Awrite(a, H5T_NATIVE_INT, &one) >= 0);
  H5Aclose(a);
  H5Sclose(sp);
  H5Fclose(f);
}

/* every reader gives rows (n, packed per s, sorted) from path: whole, in blocks, by column
 * (units: and the units and docs of s) */
static void check_readers(const char *path, const dr_schema *s, const void *rows, size_t n, int units_too) {
  char err[512] = "";
  dr_schema got;
  void *back = NULL;
  size_t m = 0;
  ENSURE(dr_h5_read_trials(path, &got, &back, &m, err, sizeof err) == 0);
  ENSURE(m == n && dr_schema_equal(&got, s) && got.row_size == s->row_size);
  ENSURE(back && memcmp(back, rows, n * s->row_size) == 0);
  ENSURE(!units_too || (!strcmp(got.cols[L_M].unit, "kg m^2") && !strcmp(got.cols[L_X].doc, "drop height")));
  free(back);
  dr_h5_trials_reader *rd = NULL;
  ENSURE(dr_h5_trials_open(path, &got, &rd, &m, err, sizeof err) == 0 && m == n && dr_schema_equal(&got, s));
  char *blk = calloc(n, s->row_size);
  if (rd && blk) {
    ENSURE(dr_h5_trials_read(rd, 0, 2, blk, err, sizeof err) == 0);
    ENSURE(dr_h5_trials_read(rd, 2, n - 2, blk + 2 * s->row_size, err, sizeof err) == 0);
    ENSURE(memcmp(blk, rows, n * s->row_size) == 0);
  }
  free(blk);
  dr_h5_trials_close(rd);
  dr_h5r *r = NULL;
  dr_h5r_table *t = NULL;
  ENSURE(dr_h5r_open_campaign(path, &r, err, sizeof err) == 0);
  ENSURE(r && dr_h5r_table_open(r, "/trials", &t, err, sizeof err) == 0);
  if (t) {
    ENSURE(dr_h5r_table_nmembers(t) == s->ncols && dr_h5r_table_nrows(t) == n);
    for (int i = 0; i < s->ncols; i++) /* the row's order */
      ENSURE(!strcmp(dr_h5r_table_member(t, i)->name, s->cols[i].name) &&
             dr_h5r_table_member(t, i)->count == s->cols[i].count);
    int sel[3] = {L_FLAGS, L_X, L_M}; /* both tables in one read, out of order */
    double *v = malloc(n * 13 * sizeof *v);
    ENSURE(v && dr_h5r_table_read(t, sel, 3, 0, n, v, err, sizeof err) == 0);
    for (size_t i = 0; v && i < n; i++) {
      int ix = *dr_row_i32(s, (void *)rows, i, L_INDEX);
      ENSURE(v[i * 13] == ix && v[i * 13 + 2] == ix - 2 && v[i * 13 + 3] == 0.25 * ix && v[i * 13 + 4] == ix * 10 &&
             v[i * 13 + 12] == ix * 10 + 8);
    }
    free(v);
    char **units = NULL;
    ENSURE(!units_too || (dr_h5r_table_member_strings(t, "units", &units) == 1 && units &&
                          !strcmp(units[L_M], "kg m^2") && !strcmp(units[L_X], "m") && !strcmp(units[L_FLAGS], "")));
    dr_h5r_strings_free(units, dr_h5r_table_nmembers(t));
  }
  dr_h5r_table_close(t);
  dr_h5r_close(r);
}

/* names of the members of dataset dpath of path, comma-separated */
static void member_names(const char *path, const char *dpath, char *buf, size_t len) {
  buf[0] = '\0';
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = f >= 0 && H5Lexists(f, dpath, H5P_DEFAULT) > 0 ? H5Dopen2(f, dpath, H5P_DEFAULT) : -1;
  hid_t t = d >= 0 ? H5Dget_type(d) : -1;
  for (int i = 0; t >= 0 && i < H5Tget_nmembers(t); i++) {
    char *n = H5Tget_member_name(t, (unsigned)i);
    hid_t mt = H5Tget_member_type(t, (unsigned)i);
    size_t u = strlen(buf);
    snprintf(buf + u, len - u, "%s%s%s", i ? "," : "", n, H5Tget_class(mt) == H5T_ARRAY ? "[]" : "");
    H5Tclose(mt);
    H5free_memory(n);
  }
  if (t >= 0) H5Tclose(t);
  if (d >= 0) H5Dclose(d);
  if (f >= 0) H5Fclose(f);
}

/* an attribute of /trials_arrays or a row of it forged: what = 0 one row fewer, 1 index of row
 * 2 changed, 2 positions giving two members one column, 3 positions removed, 4 a /trials
 * member also in /trials_arrays */
static void damage(const char *path, int what) {
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT), d = H5Dopen2(f, "/trials_arrays", H5P_DEFAULT);
  ENSURE(f >= 0 && d >= 0);
  if (what == 0) {
    hsize_t five = 5;
    ENSURE(H5Dset_extent(d, &five) >= 0);
  } else if (what == 1) {
    int v = 99;
    hsize_t at = 2, one = 1;
    hid_t it = H5Tcreate(H5T_COMPOUND, sizeof v), fs = H5Dget_space(d), ms = H5Screate_simple(1, &one, NULL);
    H5Tinsert(it, "index", 0, H5T_NATIVE_INT);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, &at, NULL, &one, NULL);
    ENSURE(H5Dwrite(d, it, ms, fs, H5P_DEFAULT, &v) >= 0);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Tclose(it);
  } else if (what == 2) {
    int pos[3] = {0, 4, 4};
    hid_t a = H5Aopen(d, "positions", H5P_DEFAULT);
    ENSURE(a >= 0 && H5Awrite(a, H5T_NATIVE_INT, pos) >= 0);
    H5Aclose(a);
  } else if (what == 3) {
    ENSURE(H5Adelete(d, "positions") >= 0);
  } else { /* /trials_arrays rewritten with x added: index, m, flags, x */
    hid_t t = H5Tcreate(H5T_COMPOUND, 4 + 72 + 12 + 8), mt;
    hsize_t d9 = 9, d3 = 3, n = 0;
    H5Tinsert(t, "index", 0, H5T_STD_I32LE);
    H5Tinsert(t, "m", 4, mt = H5Tarray_create2(H5T_IEEE_F64LE, 1, &d9));
    H5Tclose(mt);
    H5Tinsert(t, "flags", 76, mt = H5Tarray_create2(H5T_STD_I32LE, 1, &d3));
    H5Tclose(mt);
    H5Tinsert(t, "x", 88, H5T_IEEE_F64LE);
    hid_t tr = H5Dopen2(f, "/trials", H5P_DEFAULT), sp = H5Dget_space(tr);
    H5Sget_simple_extent_dims(sp, &n, NULL);
    char *buf = calloc(n, 96);
    ENSURE(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0); /* x: not in the file, stays 0 */
    H5Dclose(d);
    H5Ldelete(f, "/trials_arrays", H5P_DEFAULT);
    hid_t fixed = H5Screate_simple(1, &n, NULL);
    d = H5Dcreate2(f, "/trials_arrays", t, fixed, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(fixed);
    ENSURE(d >= 0 && H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    free(buf);
    H5Sclose(sp);
    H5Dclose(tr);
    H5Tclose(t);
  }
  H5Dclose(d);
  H5Fclose(f);
}

static void test_layouts(void) {
  const char *path = "test_h5log_layout.h5";
  char err[512] = "", names[512];
  dr_schema s;
  make_schema_mid(&s);
  static const int order[6] = {4, 0, 5, 2, 1, 3}, sorted[6] = {0, 1, 2, 3, 4, 5};
  void *rows = make_rows_mid(&s, order, 6), *want = make_rows_mid(&s, sorted, 6);
  write_mid(path, &s, rows, 6); /* out of order: finish sorts both tables */
  member_names(path, "/trials", names, sizeof names);
  ENSURE(!strcmp(names, "index,status,x"));
  member_names(path, "/trials_arrays", names, sizeof names);
  ENSURE(!strcmp(names, "index,m[],flags[]"));
  {
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT), d = H5Dopen2(f, "/trials_arrays", H5P_DEFAULT);
    hid_t a = H5Aopen(d, "positions", H5P_DEFAULT);
    int pos[3] = {-1, -1, -1};
    ENSURE(a >= 0 && H5Aread(a, H5T_NATIVE_INT, pos) >= 0 && pos[0] == 0 && pos[1] == L_M && pos[2] == L_FLAGS);
    hid_t c = H5Dopen2(f, "/columns", H5P_DEFAULT), sp = H5Dget_space(c);
    ENSURE(H5Sget_simple_extent_npoints(sp) == 3); /* one row per /trials member */
    H5Sclose(sp);
    H5Dclose(c);
    H5Aclose(a);
    H5Dclose(d);
    H5Fclose(f);
  }
  check_readers(path, &s, want, 6, 1);

  /* format 1: the same rows from every reader; resumed in place it keeps its layout */
  to_format1(path, &s, want, 4);
  member_names(path, "/trials", names, sizeof names);
  ENSURE(!strcmp(names, "index,status,m[],x,flags[]"));
  dr_h5_meta_read mr;
  ENSURE(dr_h5_read_meta(path, &mr, err, sizeof err) == 0 && mr.format_version == 1);
  dr_h5_meta_read_free(&mr);
  check_readers(path, &s, want, 4, 0);
  dr_h5 *h = NULL;
  unsigned char *done = NULL;
  ENSURE(dr_h5_open_resume(path, &s, &h, &done, err, sizeof err) == 0 && h && done);
  if (h) {
    ENSURE(done[0] && done[3] && !done[4] && !done[5]);
    ENSURE(dr_h5_append(h, (char *)want + 5 * s.row_size, 1, err, sizeof err) == 0);
    ENSURE(dr_h5_append(h, (char *)want + 4 * s.row_size, 1, err, sizeof err) == 0);
    ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  }
  free(done);
  member_names(path, "/trials", names, sizeof names);
  ENSURE(!strcmp(names, "index,status,m[],x,flags[]"));
  member_names(path, "/trials_arrays", names, sizeof names);
  ENSURE(!strcmp(names, ""));
  check_readers(path, &s, want, 6, 0);

  /* format 2 resumed in place: rows go to both tables */
  write_mid(path, &s, want, 3);
  ENSURE(dr_h5_open_resume(path, &s, &h, NULL, err, sizeof err) == 0 && h);
  if (h) {
    ENSURE(dr_h5_append(h, (char *)want + 3 * s.row_size, 3, err, sizeof err) == 0);
    ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  }
  check_readers(path, &s, want, 6, 1);

  /* without positions the arrays come after /trials' members */
  damage(path, 3);
  dr_schema got;
  void *back = NULL;
  size_t n = 0;
  ENSURE(dr_h5_read_trials(path, &got, &back, &n, err, sizeof err) == 0 && n == 6 && got.ncols == 5);
  ENSURE(!strcmp(got.cols[2].name, "x") && !strcmp(got.cols[3].name, "m") && !strcmp(got.cols[4].name, "flags"));
  ENSURE(back && dr_row_f64(&got, back, 5, 3)[8] == 58 && *dr_row_f64(&got, back, 5, 2) == 1.25);
  free(back);

  /* a damaged pair is refused by every reader, naming the file and the fault */
  static const char *const says[] = {"has 5 rows but /trials 6", "row 2 has index 2 in /trials but 99",
                                     "attribute positions", "", "'x' is in both"};
  for (int w = 0; w < 5; w++) {
    if (w == 3) continue;
    write_mid(path, &s, want, 6);
    damage(path, w);
    ENSURE(dr_h5_read_trials(path, &got, &back, &n, err, sizeof err) == DR_BAD_INPUT);
    ENSURE(contains(err, path) && contains(err, says[w]));
    fprintf(stderr, "   expected error: %s\n", err);
    dr_h5_trials_reader *rd = NULL;
    ENSURE(dr_h5_trials_open(path, &got, &rd, &n, err, sizeof err) == DR_BAD_INPUT && !rd && contains(err, says[w]));
    dr_h5r *r = NULL;
    dr_h5r_table *t = NULL;
    ENSURE(dr_h5r_open_campaign(path, &r, err, sizeof err) == 0 && r);
    ENSURE(r && dr_h5r_table_open(r, "/trials", &t, err, sizeof err) == DR_BAD_INPUT && !t && contains(err, says[w]));
    dr_h5r_close(r);
    ENSURE(dr_h5_open_resume(path, &s, &h, NULL, err, sizeof err) == DR_BAD_INPUT && !h && contains(err, says[w]));
  }
  free(rows);
  free(want);
  remove(path);
}

static void test_h5dump(void) {
  if (access("/usr/bin/h5dump", X_OK) != 0) {
    fprintf(stderr, "   /usr/bin/h5dump not installed, skipped\n");
    return;
  }
  ENSURE(system("/usr/bin/h5dump -H test_h5log_basic.h5 > test_h5log_dump.txt 2>&1") == 0);
  ENSURE(system("/usr/bin/h5dump -H test_h5log_killed.h5 > /dev/null 2>&1") == 0);
  ENSURE(system("/usr/bin/h5dump -d /timeseries/12 -H test_h5log_ts.h5 > /dev/null 2>&1") == 0);
  char buf[16384];
  size_t len = 0;
  ENSURE(read_file("test_h5log_dump.txt", buf, sizeof buf - 1, &len) == 0);
  buf[len] = '\0';
  ENSURE(contains(buf, "DATASET \"trials\"") && contains(buf, "DATASET \"trials_arrays\"") &&
         contains(buf, "H5T_ARRAY { [9] H5T_IEEE_F64LE }"));
}

int main(void) {
  RUN_TEST(test_schema);
  RUN_TEST(test_roundtrip);
  RUN_TEST(test_refuse_overwrite);
  RUN_TEST(test_sort_dedupe_on_finish);
  RUN_TEST(test_resume_after_sigkill);
  RUN_TEST(test_timeseries);
  RUN_TEST(test_summary_and_attrs);
  RUN_TEST(test_bad_files);
  RUN_TEST(test_h5read);
  RUN_TEST(test_in_order_and_blocks);
  RUN_TEST(test_layouts);
  RUN_TEST(test_h5dump);
  return TEST_SUMMARY();
}
