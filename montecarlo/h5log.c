/* h5log.c: the campaign HDF5 file writer (see the layout in h5log.h): create, resume,
 * append, time series, summary tables, attributes, finish and commit. Its HDF5 helpers are
 * h5util.c's (shared with the reading layer h5read.c). Plain HDF5 C API only, from one
 * thread: the serial library and the high-level H5TB/H5LT are not thread-safe. */
#define _POSIX_C_SOURCE 200809L
#include "h5log.h"

#include "dr_assert.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#include "fsutil.h"
#include "h5util.h"
#include "result.h"
#include "spec.h"

#define DR_TRIALS_TMP "/trials.finish_tmp" /* sorted copy while finishing, then renamed */
#define DR_ARRAYS_TMP "/trials_arrays.finish_tmp"
#define DR_SUMMARY_GROUP "/summary"
#define DR_COLUMNS "/columns" /* name, unit, doc of each /trials member */
#define DR_TABLE_CHUNK_ROWS 256
#define DR_TABLE_CHUNK_BYTES ((size_t)1 << 20) /* default raw-data chunk cache size */

_Static_assert(sizeof(int) == 4, "I32 columns are stored as C int / H5T_NATIVE_INT");

struct dr_h5 {
  hid_t file;
  hid_t trials;   /* the /trials dataset */
  hid_t mtype;    /* memory compound type of its members in a row of `schema` */
  hid_t arrays;   /* /trials_arrays (index and the array columns), or invalid: no array
                     columns, or a format 1 file resumed (arrays in /trials) */
  hid_t amtype;   /* memory compound type of its members */
  int part;       /* the columns /trials holds: DR_H5I_PART_SCALARS with arrays, else ALL */
  hsize_t nrows;  /* current extent of /trials (and /trials_arrays) */
  int in_order;   /* /trials was empty at create and every row since came with a strictly
                     increasing index: already sorted and unique, dr_h5_finish reads nothing */
  int last_index; /* index of the last row appended (in_order) */
  int n_trials;   /* planned trial count (root attribute) */
  char *path;
  dr_schema schema; /* the caller's row layout */
};

static const char *col_type_name(int type) { return type == DR_COL_F64 ? "F64" : "I32"; }

static hid_t schema_mtype(const dr_schema *s) { return dr_h5i_schema_mtype_for(s, H5I_INVALID_HID); }

static hsize_t table_chunk_rows(size_t row_size) {
  size_t r = DR_TABLE_CHUNK_BYTES / row_size;
  if (r > DR_TABLE_CHUNK_ROWS) r = DR_TABLE_CHUNK_ROWS;
  return r < 1 ? 1 : (hsize_t)r;
}

/* /columns: one row (name, unit, doc; variable-length UTF-8 strings) per member of
 * /trials (the columns of s in part), in member order, so a reader needs no positional
 * attribute arrays */
static int write_columns_table(hid_t file, const dr_schema *s, int part) {
  typedef struct {
    const char *name, *unit, *doc;
  } crow;
  int ok = 0;
  hid_t st = dr_h5i_vlen_str_type(H5T_CSET_UTF8), t = H5I_INVALID_HID, sp = H5I_INVALID_HID, d = H5I_INVALID_HID;
  crow *rows = malloc((size_t)(s->ncols ? s->ncols : 1) * sizeof *rows);
  if (st < 0 || !rows) goto done;
  hsize_t n = 0;
  for (int i = 0; i < s->ncols; i++)
    if (dr_h5i_col_in_part(s, i, part)) rows[n++] = (crow){s->cols[i].name, s->cols[i].unit, s->cols[i].doc};
  if ((t = H5Tcreate(H5T_COMPOUND, sizeof(crow))) < 0 || H5Tinsert(t, "name", offsetof(crow, name), st) < 0 ||
      H5Tinsert(t, "unit", offsetof(crow, unit), st) < 0 || H5Tinsert(t, "doc", offsetof(crow, doc), st) < 0)
    goto done;
  if (H5Lexists(file, DR_COLUMNS, H5P_DEFAULT) > 0 && H5Ldelete(file, DR_COLUMNS, H5P_DEFAULT) < 0) goto done;
  if ((sp = H5Screate_simple(1, &n, NULL)) < 0) goto done;
  if ((d = H5Dcreate2(file, DR_COLUMNS, t, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0) goto done;
  ok = H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows) >= 0;
done:
  free(rows);
  dr_h5i_close_id(&d, H5Dclose);
  dr_h5i_close_id(&sp, H5Sclose);
  dr_h5i_close_id(&t, H5Tclose);
  dr_h5i_close_id(&st, H5Tclose);
  return ok ? 0 : -1;
}

/* creates an empty extendible compound table of the columns of s in part (mtype: their
 * memory type) with units/docs attributes; /trials also gets /columns, the arrays part
 * (/trials_arrays) the attribute positions: each member's column in the row of s */
static hid_t create_table(hid_t file, const char *path, const dr_schema *s, hid_t mtype, int part) {
  hid_t ftype = H5I_INVALID_HID, space = H5I_INVALID_HID, dcpl = H5I_INVALID_HID;
  hid_t dset = H5I_INVALID_HID;
  const char **units = NULL, **docs = NULL;
  int *pos = NULL;
  void *fill = NULL;
  int ok = 0;
  hsize_t dims = 0, maxdims = H5S_UNLIMITED, chunk;
  /* packed on disk: no padding bytes in the file, HDF5 converts on read/write */
  if ((ftype = H5Tcopy(mtype)) < 0 || H5Tpack(ftype) < 0) goto done;
  chunk = table_chunk_rows(H5Tget_size(ftype) > 0 ? H5Tget_size(ftype) : s->row_size);
  if ((space = H5Screate_simple(1, &dims, &maxdims)) < 0) goto done;
  if ((dcpl = H5Pcreate(H5P_DATASET_CREATE)) < 0 || H5Pset_chunk(dcpl, 1, &chunk) < 0) goto done;
  if (!(fill = calloc(1, s->row_size))) goto done;
  if (dr_schema_has_index(s)) *dr_row_i32(s, fill, 0, 0) = -1; /* unwritten rows: index -1 */
  if (H5Pset_fill_value(dcpl, mtype, fill) < 0) goto done;
  dset = H5Dcreate2(file, path, ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (dset < 0) goto done;
  units = malloc((size_t)s->ncols * sizeof *units);
  docs = malloc((size_t)s->ncols * sizeof *docs);
  pos = malloc((size_t)s->ncols * sizeof *pos);
  if (!units || !docs || !pos) goto done;
  size_t n = 0;
  for (int i = 0; i < s->ncols; i++) {
    if (!dr_h5i_col_in_part(s, i, part)) continue;
    units[n] = s->cols[i].unit;
    docs[n] = s->cols[i].doc;
    pos[n++] = i;
  }
  if (dr_h5i_write_attr_strings(dset, "units", units, n) < 0) goto done;
  if (dr_h5i_write_attr_strings(dset, "docs", docs, n) < 0) goto done;
  if (part == DR_H5I_PART_ARRAYS && dr_h5i_write_attr_raw(dset, "positions", H5T_STD_I32LE, H5T_NATIVE_INT, n, pos) < 0)
    goto done;
  if (!strcmp(path, DR_TRIALS) && write_columns_table(file, s, part) < 0) goto done;
  ok = 1;
done:
  free(units);
  free(docs);
  free(pos);
  free(fill);
  dr_h5i_close_id(&dcpl, H5Pclose);
  dr_h5i_close_id(&space, H5Sclose);
  dr_h5i_close_id(&ftype, H5Tclose);
  if (!ok) dr_h5i_close_id(&dset, H5Dclose);
  return dset;
}

/* writes n rows at row `start`, growing the extent; on failure the extent is restored */
static int table_write(hid_t dset, hid_t mtype, hsize_t start, hsize_t n, const void *rows) {
  if (n == 0) return 0;
  hsize_t newsize = start + n;
  if (H5Dset_extent(dset, &newsize) < 0) return -1;
  int rc = -1;
  hid_t fspace = H5Dget_space(dset), mspace = H5Screate_simple(1, &n, NULL);
  if (fspace >= 0 && mspace >= 0 &&
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, NULL, &n, NULL) >= 0 &&
      H5Dwrite(dset, mtype, mspace, fspace, H5P_DEFAULT, rows) >= 0)
    rc = 0;
  dr_h5i_close_id(&mspace, H5Sclose);
  dr_h5i_close_id(&fspace, H5Sclose);
  if (rc < 0) { /* restore the extent, keeping the write's error stack for the message */
    hid_t stack = H5Eget_current_stack();
    H5Dset_extent(dset, &start);
    if (stack >= 0) H5Eset_current_stack(stack);
  }
  return rc;
}

/* ------------------------------------------------------------------ writer */

int dr_h5_n_trials(const dr_h5 *h) {
  DR_ASSERT(h);
  return h->n_trials;
}

const char *dr_h5_path(const dr_h5 *h) {
  DR_ASSERT(h);
  return h->path;
}

static void h5_free(dr_h5 *h) {
  if (!h) return;
  dr_h5i_close_id(&h->arrays, H5Dclose);
  dr_h5i_close_id(&h->amtype, H5Tclose);
  dr_h5i_close_id(&h->trials, H5Dclose);
  dr_h5i_close_id(&h->mtype, H5Tclose);
  dr_h5i_close_id(&h->file, H5Fclose);
  free(h->path);
  free(h);
}

static dr_h5 *h5_alloc(const char *path, const dr_schema *schema) {
  dr_h5 *h = calloc(1, sizeof *h);
  if (!h) return NULL;
  h->file = h->trials = h->mtype = h->arrays = h->amtype = H5I_INVALID_HID;
  h->part = DR_H5I_PART_ALL;
  h->schema = *schema;
  if (!(h->path = dr_h5i_dup_str(path))) {
    free(h);
    return NULL;
  }
  return h;
}

static int check_trials_schema(const dr_schema *s, const char *path, char *err, size_t errlen) {
  if (s->row_size == 0 || s->ncols < 2)
    return dr_h5i_fail(err, errlen, "%s: trial schema not finished or has fewer than 2 columns", path);
  if (!dr_schema_has_index(s))
    return dr_h5i_fail(err, errlen, "%s: trial schema column 0 is '%s', must be 'index' (I32 scalar)",
                path, s->cols[0].name);
  if (strcmp(s->cols[1].name, "status") != 0 || s->cols[1].type != DR_COL_I32 ||
      s->cols[1].count != 1)
    return dr_h5i_fail(err, errlen, "%s: trial schema column 1 is '%s', must be 'status' (I32 scalar)",
                path, s->cols[1].name);
  return 0;
}

static void iso_utc_now(char *buf, size_t len) {
  time_t t = time(NULL);
  struct tm tm;
  if (gmtime_r(&t, &tm) == NULL || strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
    snprintf(buf, len, "1970-01-01T00:00:00Z");
}

static int create_impl(const char *path, int force, const dr_h5_meta *meta,
                       const dr_schema *schema, dr_h5 **out, char *err, size_t errlen) {
  *out = NULL;
  if (!path || !path[0]) return dr_h5i_fail(err, errlen, "campaign file: empty output path");
  if (!meta || !schema) return dr_h5i_fail(err, errlen, "%s: missing metadata or schema", path);
  if (check_trials_schema(schema, path, err, errlen) < 0) return -1;
  if (meta->n_trials < 0)
    return dr_h5i_fail(err, errlen, "%s: n_trials = %d must be >= 0", path, meta->n_trials);
  struct stat st;
  if (stat(path, &st) == 0) {
    if (!force) return dr_h5i_bad(err, errlen, "%s exists; use --force to overwrite it", path);
    if (S_ISDIR(st.st_mode)) return dr_h5i_fail(err, errlen, "%s is a directory; cannot overwrite", path);
  }
  dr_h5 *h = h5_alloc(path, schema);
  if (!h) return dr_h5i_fail(err, errlen, "%s: out of memory", path);
  h->n_trials = meta->n_trials;
  hid_t fapl = dr_h5i_writer_fapl();
  if (fapl < 0) {
    h5_free(h);
    return dr_h5i_h5fail(err, errlen, "%s: cannot set up HDF5 file access", path);
  }
  /* EXCL without force: never clobber a file that appeared after the stat */
  h->file = H5Fcreate(path, force ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, fapl);
  dr_h5i_close_id(&fapl, H5Pclose);
  if (h->file < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot create HDF5 file", path);
    h5_free(h);
    return -1;
  }
  char created[40];
  if (meta->created)
    snprintf(created, sizeof created, "%s", meta->created);
  else
    iso_utc_now(created, sizeof created);
  int fv = DR_H5_FORMAT_VERSION, nt = meta->n_trials;
  const char *what = "root attributes";
  if (dr_h5i_write_attr_string(h->file, "droprig_version", meta->version) < 0 ||
      dr_h5i_write_attr_string(h->file, "config_yaml", meta->config_yaml) < 0 ||
      dr_h5i_write_attr_raw(h->file, "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, 0, &meta->seed) < 0 ||
      dr_h5i_write_attr_raw(h->file, "n_trials", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &nt) < 0 ||
      dr_h5i_write_attr_string(h->file, "created", created) < 0 ||
      dr_h5i_write_attr_string(h->file, "shard", meta->shard ? meta->shard : "0/1") < 0 ||
      dr_h5i_write_attr_raw(h->file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &fv) < 0)
    goto bad;
  what = "/trials";
  h->part = dr_h5i_schema_has_arrays(&h->schema) ? DR_H5I_PART_SCALARS : DR_H5I_PART_ALL;
  if ((h->mtype = dr_h5i_schema_mtype_part(&h->schema, H5I_INVALID_HID, h->part)) < 0) goto bad;
  if ((h->trials = create_table(h->file, DR_TRIALS, &h->schema, h->mtype, h->part)) < 0) goto bad;
  if (h->part == DR_H5I_PART_SCALARS) {
    what = DR_TRIALS_ARRAYS;
    if ((h->amtype = dr_h5i_schema_mtype_part(&h->schema, H5I_INVALID_HID, DR_H5I_PART_ARRAYS)) < 0) goto bad;
    if ((h->arrays = create_table(h->file, DR_TRIALS_ARRAYS, &h->schema, h->amtype, DR_H5I_PART_ARRAYS)) < 0) goto bad;
  }
  h->in_order = 1;
  h->last_index = -1;
  what = "groups /timeseries and /summary";
  if (dr_h5i_ensure_group(h->file, DR_TS_GROUP) < 0 || dr_h5i_ensure_group(h->file, DR_SUMMARY_GROUP) < 0)
    goto bad;
  what = "the new file (flush)";
  if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) goto bad; /* valid on disk from the start */
  *out = h;
  return 0;
bad:
  dr_h5i_h5fail(err, errlen, "%s: cannot write %s", path, what);
  h5_free(h);
  unlink(path); /* we created (or truncated) it: leave no half-made file */
  return -1;
}

dr_rc dr_h5_create(const char *path, int force, const dr_h5_meta *meta, const dr_schema *schema,
                   dr_h5 **out, char *err, size_t errlen) {
  DR_ASSERT(out);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = create_impl(path, force, meta, schema, out, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

/* first difference between the stored and the expected schema, for the message */
static void describe_mismatch(const dr_schema *got, const dr_schema *want, const char *path,
                              char *err, size_t errlen) {
  int n = got->ncols < want->ncols ? got->ncols : want->ncols;
  for (int i = 0; i < n; i++) {
    const dr_col *a = &got->cols[i], *b = &want->cols[i];
    if (strcmp(a->name, b->name) != 0 || a->type != b->type || a->count != b->count) {
      dr_h5i_fail(err, errlen, "%s: /trials column %d is '%s' (%s[%d]) in the file but '%s' (%s[%d]) "
           "in this campaign's schema; the file was written by a different configuration",
           path, i, a->name, col_type_name(a->type), a->count, b->name, col_type_name(b->type),
           b->count);
      return;
    }
  }
  dr_h5i_fail(err, errlen, "%s: /trials has %d columns in the file but %d in this campaign's schema; "
       "the file was written by a different configuration", path, got->ncols, want->ncols);
}

static int open_resume_impl(const char *path, const dr_schema *schema, dr_h5 **out,
                            unsigned char **done, char *err, size_t errlen) {
  *out = NULL;
  if (done) *done = NULL;
  if (!path || !schema) return dr_h5i_fail(err, errlen, "campaign file: missing path or schema");
  if (check_trials_schema(schema, path, err, errlen) < 0) return -1;
  dr_h5 *h = h5_alloc(path, schema);
  if (!h) return dr_h5i_fail(err, errlen, "%s: out of memory", path);
  int rc = dr_h5i_open_campaign(path, H5F_ACC_RDWR, &h->file, err, errlen);
  if (rc < 0) {
    h5_free(h);
    return rc;
  }
  int fv = 0, nt = 0;
  unsigned char *flags = NULL;
  int *idx = NULL;
  dr_schema *stored = NULL;
  dr_h5i_rows rows;
  dr_h5i_rows_init(&rows);
  hid_t itype = H5I_INVALID_HID;
  rc = -1;
  int r = dr_h5i_read_attr_num(h->file, "format_version", H5T_NATIVE_INT, &fv);
  if (r != 0 || fv < 1 || fv > DR_H5_FORMAT_VERSION) {
    if (r < 0)
      dr_h5i_h5fail(err, errlen, "%s: cannot read root attribute format_version", path);
    else if (r == 1)
      dr_h5i_fail(err, errlen, "%s: not a droprig campaign file (no format_version attribute)", path);
    else
      dr_h5i_fail(err, errlen, "%s: format_version %d is not supported (this droprig writes %d)", path,
           fv, DR_H5_FORMAT_VERSION);
    goto done;
  }
  r = dr_h5i_read_attr_num(h->file, "n_trials", H5T_NATIVE_INT, &nt);
  if (r != 0 || nt < 0) {
    if (r < 0) dr_h5i_h5fail(err, errlen, "%s: cannot read root attribute n_trials", path);
    else dr_h5i_fail(err, errlen, "%s: root attribute n_trials is missing or negative (%d)", path, nt);
    goto done;
  }
  h->n_trials = nt;
  /* a kill inside finish before its close can leave the sorted copies: drop them */
  const char *const tmps[2] = {DR_TRIALS_TMP, DR_ARRAYS_TMP};
  for (int k = 0; k < 2; k++) {
    int tmp = dr_h5i_path_exists(h->file, tmps[k]);
    if (tmp > 0 && H5Ldelete(h->file, tmps[k], H5P_DEFAULT) < 0) {
      dr_h5i_h5fail(err, errlen, "%s: cannot remove leftover %s", path, tmps[k]);
      goto done;
    }
  }
  if (!(stored = malloc(sizeof *stored))) {
    dr_h5i_fail(err, errlen, "%s: out of memory", path);
    goto done;
  }
  /* /trials and /trials_arrays as they are: a format 1 file keeps its arrays in /trials */
  if ((rc = dr_h5i_rows_open(h->file, path, stored, &rows, err, errlen)) < 0) goto done;
  rc = -1;
  if (!dr_schema_equal(stored, schema)) {
    describe_mismatch(stored, schema, path, err, errlen);
    goto done;
  }
  h->trials = rows.trials;
  h->mtype = rows.mt;
  h->arrays = rows.arrays;
  h->amtype = rows.amt;
  h->nrows = rows.nrows;
  h->part = h->arrays >= 0 ? DR_H5I_PART_SCALARS : DR_H5I_PART_ALL;
  dr_h5i_rows_init(&rows); /* the handle owns them now */
  if (dr_h5i_ensure_group(h->file, DR_TS_GROUP) < 0 || dr_h5i_ensure_group(h->file, DR_SUMMARY_GROUP) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot create /timeseries or /summary", path);
    goto done;
  }
  if (done) {
    flags = calloc(nt > 0 ? (size_t)nt : 1u, 1);
    idx = h->nrows > 0 ? malloc((size_t)h->nrows * sizeof *idx) : NULL;
    if (!flags || (h->nrows > 0 && !idx)) {
      dr_h5i_fail(err, errlen, "%s: out of memory reading %llu trial indices", path,
           (unsigned long long)h->nrows);
      goto done;
    }
    if (h->nrows > 0) {
      /* read only the index member: HDF5 matches compound members by name */
      itype = H5Tcreate(H5T_COMPOUND, sizeof(int));
      if (itype < 0 || H5Tinsert(itype, "index", 0, H5T_NATIVE_INT) < 0 ||
          H5Dread(h->trials, itype, H5S_ALL, H5S_ALL, H5P_DEFAULT, idx) < 0) {
        dr_h5i_h5fail(err, errlen, "%s: cannot read /trials index column", path);
        goto done;
      }
    }
    for (hsize_t i = 0; i < h->nrows; i++) {
      if (idx[i] < 0) continue; /* fill row */
      if (idx[i] >= nt) {
        dr_h5i_fail(err, errlen, "%s: /trials row %llu has index %d outside [0, n_trials=%d)", path,
             (unsigned long long)i, idx[i], nt);
        goto done;
      }
      flags[idx[i]] = 1;
    }
    *done = flags;
    flags = NULL;
  }
  *out = h;
  h = NULL;
  rc = 0;
done:
  dr_h5i_rows_close(&rows);
  dr_h5i_close_id(&itype, H5Tclose);
  free(stored);
  free(idx);
  free(flags);
  h5_free(h);
  return rc;
}

dr_rc dr_h5_open_resume(const char *path, const dr_schema *schema, dr_h5 **out,
                        unsigned char **done, char *err, size_t errlen) {
  DR_ASSERT(out);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = open_resume_impl(path, schema, out, done, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5_append(dr_h5 *h, const void *rows, size_t nrows, char *err, size_t errlen) {
  DR_ASSERT(h);
  if (nrows == 0) return DR_OK;
  DR_ASSERT(rows);
  int in_order = h->in_order, last = h->last_index;
  for (size_t i = 0; i < nrows; i++) {
    int ix;
    memcpy(&ix, (const char *)rows + i * h->schema.row_size + h->schema.cols[0].offset, sizeof ix);
    if (ix < 0 || ix >= h->n_trials)
      return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: row %zu of this batch has trial index %d outside "
                  "[0, n_trials=%d)", h->path, i, ix, h->n_trials));
    if (ix <= last) in_order = 0;
    last = ix;
  }
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = 0;
  if (table_write(h->trials, h->mtype, h->nrows, (hsize_t)nrows, rows) < 0) {
    rc = dr_h5i_h5fail(err, errlen, "%s: cannot append %zu rows to /trials at row %llu", h->path,
                nrows, (unsigned long long)h->nrows);
  } else if (h->arrays >= 0 && table_write(h->arrays, h->amtype, h->nrows, (hsize_t)nrows, rows) < 0) {
    rc = dr_h5i_h5fail(err, errlen, "%s: cannot append %zu rows to " DR_TRIALS_ARRAYS " at row %llu", h->path,
                nrows, (unsigned long long)h->nrows);
    hid_t stack = H5Eget_current_stack(); /* both tables keep their rows before the batch */
    H5Dset_extent(h->trials, &h->nrows);
    if (stack >= 0) H5Eclose_stack(stack);
  } else {
    h->nrows += nrows;
    h->in_order = in_order;
    h->last_index = last;
  }
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5_flush(dr_h5 *h, char *err, size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = 0;
  if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) rc = dr_h5i_h5fail(err, errlen, "%s: flush failed", h->path);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

static int write_timeseries_impl(dr_h5 *h, int index, int nsamples, int nchan,
                                 const double *data, const char *const *names,
                                 const char *const *units, char *err, size_t errlen) {
  if (index < 0 || index >= h->n_trials)
    return dr_h5i_fail(err, errlen, "%s: timeseries trial index %d outside [0, n_trials=%d)", h->path,
                index, h->n_trials);
  if (nsamples < 1 || nchan < 1 || !data || !names)
    return dr_h5i_fail(err, errlen, "%s: /timeseries/%d: need >= 1 sample and channel with data and "
                "names (got %d x %d)", h->path, index, nsamples, nchan);
  char dpath[64];
  snprintf(dpath, sizeof dpath, DR_TS_GROUP "/%d", index);
  int ex = dr_h5i_path_exists(h->file, dpath);
  if (ex < 0 || (ex > 0 && H5Ldelete(h->file, dpath, H5P_DEFAULT) < 0))
    return dr_h5i_h5fail(err, errlen, "%s: cannot replace existing %s", h->path, dpath);
  const char **u = malloc((size_t)nchan * sizeof *u);
  if (!u) return dr_h5i_fail(err, errlen, "%s: out of memory", h->path);
  for (int c = 0; c < nchan; c++) u[c] = units && units[c] ? units[c] : "";
  hsize_t dims[2] = {(hsize_t)nsamples, (hsize_t)nchan};
  hsize_t rows = 32768u / (hsize_t)nchan; /* ~256 KiB chunks */
  if (rows < 1) rows = 1;
  if (rows > dims[0]) rows = dims[0];
  hsize_t chunk[2] = {rows, dims[1]};
  hid_t space = H5Screate_simple(2, dims, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE);
  hid_t dset = H5I_INVALID_HID;
  int rc = -1;
  if (space < 0 || dcpl < 0 || H5Pset_chunk(dcpl, 2, chunk) < 0) goto done;
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0 &&
      (H5Pset_shuffle(dcpl) < 0 || H5Pset_deflate(dcpl, 4) < 0))
    goto done;
  dset = H5Dcreate2(h->file, dpath, H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (dset < 0 || H5Dwrite(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    goto done;
  if (dr_h5i_write_attr_strings(dset, "columns", names, (size_t)nchan) < 0 ||
      dr_h5i_write_attr_strings(dset, "units", u, (size_t)nchan) < 0 ||
      dr_h5i_write_attr_raw(dset, "index", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &index) < 0)
    goto done;
  rc = 0;
done:
  if (rc < 0) dr_h5i_h5fail(err, errlen, "%s: cannot write %s (%d x %d)", h->path, dpath, nsamples, nchan);
  dr_h5i_close_id(&dset, H5Dclose);
  dr_h5i_close_id(&dcpl, H5Pclose);
  dr_h5i_close_id(&space, H5Sclose);
  free(u);
  return rc;
}

dr_rc dr_h5_write_timeseries(dr_h5 *h, int index, int nsamples, int nchan, const double *data,
                             const char *const *names, const char *const *units, char *err,
                             size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = write_timeseries_impl(h, index, nsamples, nchan, data, names, units, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

static int read_all_impl(dr_h5 *h, void **rows, size_t *nrows, int *changed, char *err,
                         size_t errlen) {
  *rows = NULL;
  *nrows = 0;
  *changed = 0;
  if (h->nrows == 0) return 0;
  dr_h5i_rows v = {h->trials, h->arrays, h->mtype, h->amtype, h->nrows}; /* a view: not closed */
  if (h->nrows > SIZE_MAX / h->schema.row_size || !(*rows = malloc((size_t)h->nrows * h->schema.row_size)))
    return dr_h5i_fail(err, errlen, "%s: out of memory reading /trials", h->path);
  if (dr_h5i_rows_read(&v, &h->schema, 0, h->nrows, *rows) < 0) {
    free(*rows);
    *rows = NULL;
    return dr_h5i_h5fail(err, errlen, "%s: cannot read /trials", h->path);
  }
  *nrows = (size_t)h->nrows;
  if (dr_rows_sort_dedupe_changed(&h->schema, *rows, nrows, changed) < 0) {
    free(*rows);
    *rows = NULL;
    *nrows = 0;
    return dr_h5i_fail(err, errlen, "%s: out of memory sorting /trials", h->path);
  }
  if (*nrows == 0) {
    free(*rows);
    *rows = NULL;
  }
  return 0;
}

dr_rc dr_h5_read_all(dr_h5 *h, void **rows, size_t *nrows, char *err, size_t errlen) {
  DR_ASSERT(h && rows && nrows);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int changed;
  int rc = read_all_impl(h, rows, nrows, &changed, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

static int valid_table_name(const char *name) {
  if (!name || !name[0] || strlen(name) > 200) return 0;
  if (strchr(name, '/') || strcmp(name, ".") == 0 || strcmp(name, "..") == 0) return 0;
  return 1;
}

static int write_summary_impl(dr_h5 *h, const char *name, const dr_schema *s, const void *rows,
                              size_t n, char *err, size_t errlen) {
  if (!valid_table_name(name))
    return dr_h5i_fail(err, errlen, "%s: invalid summary table name '%s'", h->path, name ? name : "");
  if (!s || s->row_size == 0 || s->ncols < 1)
    return dr_h5i_fail(err, errlen, "%s: /summary/%s: schema not finished or empty", h->path, name);
  if (n > 0 && !rows) return dr_h5i_fail(err, errlen, "%s: /summary/%s: no rows given", h->path, name);
  char dpath[256];
  snprintf(dpath, sizeof dpath, DR_SUMMARY_GROUP "/%s", name);
  int ex = dr_h5i_path_exists(h->file, dpath);
  if (ex < 0 || (ex > 0 && H5Ldelete(h->file, dpath, H5P_DEFAULT) < 0))
    return dr_h5i_h5fail(err, errlen, "%s: cannot replace existing %s", h->path, dpath);
  hid_t mt = schema_mtype(s), d = H5I_INVALID_HID;
  int rc = -1;
  if (mt >= 0 && (d = create_table(h->file, dpath, s, mt, DR_H5I_PART_ALL)) >= 0 &&
      table_write(d, mt, 0, (hsize_t)n, rows) == 0)
    rc = 0;
  if (rc < 0) dr_h5i_h5fail(err, errlen, "%s: cannot write %s (%zu rows)", h->path, dpath, n);
  dr_h5i_close_id(&d, H5Dclose);
  dr_h5i_close_id(&mt, H5Tclose);
  return rc;
}

dr_rc dr_h5_write_summary_table(dr_h5 *h, const char *name, const dr_schema *schema,
                                const void *rows, size_t n, char *err, size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = write_summary_impl(h, name, schema, rows, n, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

/* a fixed table at the root: contiguous, native members at the schema's offsets (no enums,
 * no units/docs), the whole dataset written at once */
static int write_table_impl(dr_h5 *h, const char *name, const dr_schema *s, const void *rows, size_t n, char *err,
                            size_t errlen) {
  if (!valid_table_name(name) || strchr(name, '/') || !strcmp(name, "trials") || !strcmp(name, "columns") ||
      !strcmp(name, "summary") || !strcmp(name, "timeseries"))
    return dr_h5i_fail(err, errlen, "%s: invalid table name '%s'", h->path, name ? name : "");
  if (!s || s->row_size == 0 || s->ncols < 1 || n < 1 || !rows)
    return dr_h5i_fail(err, errlen, "%s: /%s: schema not finished, empty or no rows", h->path, name);
  char dpath[256];
  snprintf(dpath, sizeof dpath, "/%s", name);
  int ex = dr_h5i_path_exists(h->file, dpath);
  if (ex < 0 || (ex > 0 && H5Ldelete(h->file, dpath, H5P_DEFAULT) < 0))
    return dr_h5i_h5fail(err, errlen, "%s: cannot replace existing %s", h->path, dpath);
  hid_t t = H5Tcreate(H5T_COMPOUND, s->row_size), sp = H5I_INVALID_HID, d = H5I_INVALID_HID;
  int rc = t < 0 ? -1 : 0;
  for (int i = 0; i < s->ncols && rc == 0; i++) {
    const dr_col *c = &s->cols[i];
    hid_t mt = c->type == DR_COL_F64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT;
    if (c->count > 1) {
      hsize_t dim = (hsize_t)c->count;
      if ((mt = H5Tarray_create2(mt, 1, &dim)) < 0) rc = -1;
    }
    if (rc == 0 && H5Tinsert(t, c->name, c->offset, mt) < 0) rc = -1;
    if (c->count > 1) dr_h5i_close_id(&mt, H5Tclose);
  }
  hsize_t dim = (hsize_t)n;
  if (rc == 0 && ((sp = H5Screate_simple(1, &dim, NULL)) < 0 ||
                  (d = H5Dcreate2(h->file, dpath, t, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0 ||
                  H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows) < 0))
    rc = -1;
  if (rc < 0) dr_h5i_h5fail(err, errlen, "%s: cannot write the %s table (%zu rows)", h->path, dpath, n);
  dr_h5i_close_id(&d, H5Dclose);
  dr_h5i_close_id(&sp, H5Sclose);
  dr_h5i_close_id(&t, H5Tclose);
  return rc;
}

dr_rc dr_h5_write_table(dr_h5 *h, const char *name, const dr_schema *schema, const void *rows, size_t n, char *err,
                        size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = write_table_impl(h, name, schema, rows, n, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

typedef enum { ATTR_STR, ATTR_F64, ATTR_INT } attr_kind;

static int write_attr_impl(dr_h5 *h, const char *obj_path, const char *attr, attr_kind kind,
                           const char *s, double f, int64_t i, char *err, size_t errlen) {
  if (!obj_path || !attr || !attr[0])
    return dr_h5i_fail(err, errlen, "%s: attribute needs an object path and a name", h->path);
  int ex = dr_h5i_path_exists(h->file, obj_path);
  if (ex <= 0)
    return dr_h5i_fail(err, errlen, "%s: cannot write attribute %s: object %s does not exist", h->path,
                attr, obj_path);
  hid_t o = H5Oopen(h->file, obj_path, H5P_DEFAULT);
  if (o < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot open %s", h->path, obj_path);
  int rc;
  if (kind == ATTR_STR)
    rc = dr_h5i_write_attr_string(o, attr, s);
  else if (kind == ATTR_F64)
    rc = dr_h5i_write_attr_raw(o, attr, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, &f);
  else
    rc = dr_h5i_write_attr_raw(o, attr, H5T_STD_I64LE, H5T_NATIVE_INT64, 0, &i);
  if (rc < 0) dr_h5i_h5fail(err, errlen, "%s: cannot write attribute %s of %s", h->path, attr, obj_path);
  dr_h5i_close_id(&o, H5Oclose);
  return rc;
}

dr_rc dr_h5_write_attr_str(dr_h5 *h, const char *obj_path, const char *attr, const char *value,
                           char *err, size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = write_attr_impl(h, obj_path, attr, ATTR_STR, value, 0.0, 0, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5_write_attr_f64(dr_h5 *h, const char *obj_path, const char *attr, double value,
                           char *err, size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = write_attr_impl(h, obj_path, attr, ATTR_F64, NULL, value, 0, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5_write_attr_int(dr_h5 *h, const char *obj_path, const char *attr, int64_t value,
                           char *err, size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = write_attr_impl(h, obj_path, attr, ATTR_INT, NULL, 0.0, value, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

static int finish_impl(dr_h5 *h, char *err, size_t errlen) {
  void *rows = NULL;
  size_t n = 0;
  int changed = 0;
  /* rows appended in order need no re-sort: reading them all back would make the memory of
     finishing grow with the table (campaign_run.c streams 100,000s of rows) */
  if (!h->in_order && read_all_impl(h, &rows, &n, &changed, err, errlen) < 0) return -1;
  int rc = 0;
  if (changed) {
    /* write the sorted tables beside the old ones and swap links: a kill before the
     * final close leaves the old tables (metadata is not written before close) */
    hid_t d = create_table(h->file, DR_TRIALS_TMP, &h->schema, h->mtype, h->part), a = H5I_INVALID_HID;
    int ok = d >= 0 && table_write(d, h->mtype, 0, (hsize_t)n, rows) == 0;
    if (ok && h->arrays >= 0)
      ok = (a = create_table(h->file, DR_ARRAYS_TMP, &h->schema, h->amtype, DR_H5I_PART_ARRAYS)) >= 0 &&
           table_write(a, h->amtype, 0, (hsize_t)n, rows) == 0;
    if (!ok) {
      rc = dr_h5i_h5fail(err, errlen, "%s: cannot write the sorted trial table", h->path);
      dr_h5i_close_id(&d, H5Dclose);
      dr_h5i_close_id(&a, H5Dclose);
      H5Ldelete(h->file, DR_TRIALS_TMP, H5P_DEFAULT);
      if (h->arrays >= 0) H5Ldelete(h->file, DR_ARRAYS_TMP, H5P_DEFAULT);
    } else {
      dr_h5i_close_id(&h->trials, H5Dclose);
      if (H5Ldelete(h->file, DR_TRIALS, H5P_DEFAULT) < 0 ||
          H5Lmove(h->file, DR_TRIALS_TMP, h->file, DR_TRIALS, H5P_DEFAULT, H5P_DEFAULT) < 0)
        rc = dr_h5i_h5fail(err, errlen, "%s: cannot replace /trials by the sorted table", h->path);
      if (rc == 0 && h->arrays >= 0) {
        dr_h5i_close_id(&h->arrays, H5Dclose);
        if (H5Ldelete(h->file, DR_TRIALS_ARRAYS, H5P_DEFAULT) < 0 ||
            H5Lmove(h->file, DR_ARRAYS_TMP, h->file, DR_TRIALS_ARRAYS, H5P_DEFAULT, H5P_DEFAULT) < 0)
          rc = dr_h5i_h5fail(err, errlen, "%s: cannot replace " DR_TRIALS_ARRAYS " by the sorted table", h->path);
      }
      dr_h5i_close_id(&d, H5Dclose);
      dr_h5i_close_id(&a, H5Dclose);
    }
  }
  free(rows);
  dr_h5i_close_id(&h->arrays, H5Dclose);
  dr_h5i_close_id(&h->amtype, H5Tclose);
  dr_h5i_close_id(&h->trials, H5Dclose);
  dr_h5i_close_id(&h->mtype, H5Tclose);
  if (H5Fclose(h->file) < 0 && rc == 0) rc = dr_h5i_h5fail(err, errlen, "%s: close failed", h->path);
  h->file = H5I_INVALID_HID;
  return rc;
}

dr_rc dr_h5_finish(dr_h5 *h, char *err, size_t errlen) {
  DR_ASSERT(h);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = finish_impl(h, err, errlen);
  h5_free(h);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

void dr_h5_close(dr_h5 *h) {
  if (!h) return;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  h5_free(h);
  dr_h5i_quiet_end(&q);
}

void dr_h5_no_atexit(void) {
  dr_h5i_quiet q;
  if (H5dont_atexit() < 0) { /* the library is already up: too late, harmless */
    dr_h5i_quiet_begin(&q);
    dr_h5i_quiet_end(&q);
  }
}

dr_rc dr_h5_commit(const char *tmp, const char *path, char *err, size_t errlen) {
  int fd = open(tmp, O_RDONLY | O_CLOEXEC);
  if (fd < 0 || fsync(fd) != 0) {
    int e = errno;
    if (fd >= 0) close(fd);
    unlink(tmp);
    return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: cannot sync %s before moving it into place: %s", path, tmp,
                strerror(e)));
  }
  close(fd);
  if (rename(tmp, path) != 0) {
    int e = errno;
    unlink(tmp);
    return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: cannot rename %s into place: %s", path, tmp, strerror(e)));
  }
  dr_fsync_dir_of(path); /* the rename itself becomes durable with the folder */
  return DR_OK;
}
