/* report_csv.c: /trials as CSV, streamed in row blocks (memory independent of the trial
 * count apart from one bit per trial index for the repeat check). Integer members are
 * written as integers, floats in the shortest form that reads back to the same double,
 * non-finite values as nan / inf / -inf. Members that are not numbers are left out.
 * The export form (dr_export_csv) starts with `#` comment lines (what the file is, then the
 * unit of every column in column order), so pd.read_csv(f, comment="#") reads numbers,
 * writes code columns by their names and adds tip_outcome, the tri-state of outcomes.h,
 * after tipped_over. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5read.h"
#include "report_impl.h"

#define DR_CSV_BLOCK_ROWS 4096

static void fmt_double(char *buf, size_t len, double v) {
  if (isnan(v)) {
    snprintf(buf, len, "nan");
    return;
  }
  if (isinf(v)) {
    snprintf(buf, len, v > 0 ? "inf" : "-inf");
    return;
  }
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, len, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return;
  }
}

typedef struct {
  char name[64];
  int mi;         /* member of /trials */
  int count, is_int;
  size_t off;     /* doubles into the memory row */
  char unit[32];  /* from the `units` attribute, "" when absent */
  int enum_names; /* an enum member written by its code names */
  int tip_outcome; /* tipped_over: followed by the derived column tip_outcome (outcomes.h) */
} csv_col;

typedef struct {
  int units_row;   /* leading `#` lines: the file, then the unit of each column */
  int enum_names;  /* code columns as their names ("ok") instead of numbers */
  int skip_split;  /* leave out array members whose elements are split columns (com_x) */
} csv_opts;

/* does the stored type hold the split element columns of array member `name`? */
static int has_split(const dr_h5r_table *t, const char *name, int count) {
  char buf[96];
  if (count == 3) snprintf(buf, sizeof buf, "%s_x", name);
  else if (count == 9) snprintf(buf, sizeof buf, "%s_xx", name);
  else snprintf(buf, sizeof buf, "%s_0", name);
  return dr_h5r_table_find(t, buf) >= 0;
}

static int bit_test_set(unsigned char **bits, size_t *nbytes, long idx) {
  size_t byte = (size_t)idx / 8;
  if (byte >= *nbytes) {
    size_t n = *nbytes ? *nbytes : 1024;
    while (n <= byte) n *= 2;
    unsigned char *b = realloc(*bits, n);
    if (!b) return -1;
    memset(b + *nbytes, 0, n - *nbytes);
    *bits = b;
    *nbytes = n;
  }
  unsigned char m = (unsigned char)(1u << ((size_t)idx % 8));
  int was = ((*bits)[byte] & m) != 0;
  (*bits)[byte] |= m;
  return was;
}

static int write_csv(const char *h5path, const char *csv_path, FILE *to, const csv_opts *co, size_t *nlines,
                     char *err, size_t errlen) {
  char **units = NULL;
  dr_h5r *f = NULL;
  dr_h5r_table *t = NULL;
  csv_col *cols = NULL;
  int *sel = NULL;
  double *buf = NULL;
  unsigned char *seen = NULL;
  size_t seen_n = 0;
  FILE *out = NULL;
  int rc = DR_REPORT_BAD_INPUT, nm = 0;
  *nlines = 0;

  if (dr_h5r_open_campaign(h5path, &f, err, errlen) != 0 || dr_h5r_table_open(f, "/trials", &t, err, errlen) != 0)
    goto done;
  nm = dr_h5r_table_nmembers(t);
  cols = calloc((size_t)(nm > 0 ? nm : 1), sizeof *cols);
  sel = calloc((size_t)(nm > 0 ? nm : 1), sizeof *sel);
  if (!cols || !sel) goto oom;
  if (co->units_row) dr_h5r_table_member_strings(t, "units", &units);
  int nc = 0;
  size_t rowd = 0;
  int index_col = -1;
  for (int i = 0; i < nm; i++) {
    const dr_h5r_member *m = dr_h5r_table_member(t, i);
    if (m->count < 1) continue;
    if (co->skip_split && m->count > 1 && has_split(t, m->name, m->count)) continue;
    snprintf(cols[nc].name, sizeof cols[nc].name, "%s", m->name);
    cols[nc].mi = sel[nc] = i;
    cols[nc].count = m->count;
    cols[nc].is_int = m->kind == DR_H5R_INT || m->kind == DR_H5R_ENUM;
    cols[nc].off = rowd;
    if (units && units[i]) snprintf(cols[nc].unit, sizeof cols[nc].unit, "%s", units[i]);
    cols[nc].enum_names = m->kind == DR_H5R_ENUM && co->enum_names;
    cols[nc].tip_outcome = co->enum_names && m->count == 1 && !strcmp(m->name, "tipped_over");
    if (!strcmp(m->name, "index") && m->count == 1) index_col = nc;
    rowd += (size_t)m->count;
    nc++;
  }
  if (index_col < 0) {
    snprintf(err, errlen, "%s: /trials has no scalar 'index' column", h5path);
    goto done;
  }
  size_t nrows = dr_h5r_table_nrows(t);
  buf = malloc(DR_CSV_BLOCK_ROWS * (rowd ? rowd : 1) * sizeof *buf);
  if (!buf) goto oom;

  rc = DR_REPORT_FAIL;
  if (to) out = to;
  else if (!(out = fopen(csv_path, "w"))) {
    snprintf(err, errlen, "%s: cannot write: %s", csv_path, strerror(errno));
    goto done;
  }
  if (co->units_row) {
    const char *base = strrchr(h5path, '/');
    fprintf(out, "# droprig export of %s: /trials, one line per trial; pandas: pd.read_csv(FILE, comment=\"#\")\n",
            base ? base + 1 : h5path);
    fputs("# units:", out);
    for (int k = 0; k < nc; k++) {
      for (int e = 0; e < cols[k].count; e++)
        fprintf(out, "%s%s", k || e ? "," : "", cols[k].unit[0] ? cols[k].unit : "-");
      if (cols[k].tip_outcome) fputs(",-", out);
    }
    fputc('\n', out);
  }
  for (int k = 0; k < nc; k++) {
    if (cols[k].count == 1) fprintf(out, "%s%s", k ? "," : "", cols[k].name);
    else
      for (int e = 0; e < cols[k].count; e++) fprintf(out, "%s%s_%d", k || e ? "," : "", cols[k].name, e);
    if (cols[k].tip_outcome) fputs(",tip_outcome", out);
  }
  fputc('\n', out);
  char num[64];
  for (size_t start = 0; start < nrows; start += DR_CSV_BLOCK_ROWS) {
    size_t cnt = nrows - start < DR_CSV_BLOCK_ROWS ? nrows - start : DR_CSV_BLOCK_ROWS;
    if (dr_h5r_table_read(t, sel, nc, start, cnt, buf, err, errlen) != 0) {
      rc = DR_REPORT_BAD_INPUT;
      goto done;
    }
    for (size_t i = 0; i < cnt; i++) {
      const double *row = buf + i * rowd;
      double ix = row[cols[index_col].off];
      if (!(ix >= 0) || ix > 2147483647.0) continue; /* fill row */
      int was = bit_test_set(&seen, &seen_n, (long)ix);
      if (was < 0) goto oom;
      if (was) continue; /* repeated index: first row kept */
      int first = 1;
      for (int k = 0; k < nc; k++)
        for (int e = 0; e < cols[k].count; e++) {
          double v = row[cols[k].off + (size_t)e];
          if (cols[k].enum_names && isfinite(v) && dr_h5r_table_enum_name(t, cols[k].mi, (int)v, num, sizeof num) == 0) {
            /* the code's name */
          } else if (cols[k].is_int && isfinite(v)) snprintf(num, sizeof num, "%.0f", v);
          else fmt_double(num, sizeof num, v);
          fprintf(out, "%s%s", first ? "" : ",", num);
          first = 0;
          if (cols[k].tip_outcome) fprintf(out, ",%s", dr_tip_state_label(dr_tip_state_of(v)));
        }
      fputc('\n', out);
      (*nlines)++;
    }
  }
  if (ferror(out)) {
    snprintf(err, errlen, "%s: write failed", csv_path);
    goto done;
  }
  rc = DR_REPORT_OK;
  goto done;
oom:
  rc = DR_REPORT_FAIL;
  snprintf(err, errlen, "%s: out of memory writing the CSV", csv_path);
done:
  if (out && (out == to ? fflush(out) : fclose(out)) != 0 && rc == DR_REPORT_OK) {
    rc = DR_REPORT_FAIL;
    snprintf(err, errlen, "%s: write failed", csv_path);
  }
  free(seen);
  free(buf);
  dr_h5r_strings_free(units, nm);
  free(cols);
  free(sel);
  dr_h5r_table_close(t);
  dr_h5r_close(f);
  return rc;
}

int dr_report_write_csv(const char *h5path, const char *csv_path, size_t *nlines, char *err,
                        size_t errlen) {
  csv_opts co = {0, 0, 0};
  return write_csv(h5path, csv_path, NULL, &co, nlines, err, errlen);
}

int dr_export_csv(const char *h5path, const char *csv_path, size_t *nlines, char *err, size_t errlen) {
  csv_opts co = {1, 1, 1};
  return write_csv(h5path, csv_path, NULL, &co, nlines, err, errlen);
}

int dr_export_csv_stream(const char *h5path, FILE *out, size_t *nlines, char *err, size_t errlen) {
  csv_opts co = {1, 1, 1};
  return write_csv(h5path, "standard output", out, &co, nlines, err, errlen);
}
