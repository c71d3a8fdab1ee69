/* h5log.h: the campaign HDF5 file (writer, resume, readers; the readers live in h5read.c).
 *
 * File layout, format_version 1 (HDF5 default file format: no SWMR, no LIBVER_LATEST,
 * readable by h5dump, h5py and HDF5 >= 1.8):
 *
 *   /                         root attributes:
 *     droprig_version         string   droprig version that wrote the file
 *     config_yaml             string   full text of the campaign configuration
 *     seed                    uint64   campaign seed
 *     n_trials                int32    planned trial count (indices are 0..n_trials-1)
 *     created                 string   ISO-8601 UTC creation time, "2024-05-01T12:34:56Z"
 *     shard                   string   "K/N" for shard K of N, "0/1" when not sharded
 *     format_version          int32    1
 *   /trials                   1-D compound dataset, one row per trial, chunked, extendible
 *                             (maxdims unlimited), uncompressed. Members follow the schema
 *                             in order: F64 -> IEEE double, I32 -> 32-bit int, count > 1 ->
 *                             1-D array member of that length. Member 0 is `index` (trial
 *                             index), member 1 `status`. Fill value: index = -1 (a row that
 *                             was never written). After dr_h5_finish the rows are sorted by
 *                             index with no duplicate index; before it (run killed, not
 *                             finished) they are in completion order and may repeat.
 *                             Integer code columns (status, first_contact_part,
 *                             orientation_at_impact, device, cfg_controller_mode) are
 *                             H5T_ENUM over int32, so h5dump and h5py show their names;
 *                             array members also appear as scalar columns (com_x, ...,
 *                             inertia_xx, ..., loads_arm_root_moment_max_0, ...).
 *     units, docs             attributes: string arrays aligned with the members
 *   /columns                  1-D compound (name, unit, doc: UTF-8 strings), one row per
 *                             /trials member in order
 *   /timeseries/<index>       2-D double dataset [n_samples x n_channels] for selected
 *                             trials (<index> in decimal, no padding), chunked + deflate;
 *     columns, units          attributes: string arrays, one per channel
 *   /summary/<name>           compound datasets written at the end by the campaign
 *                             (same mechanism and attributes as /trials, no index rule);
 *                             /summary may also carry scalar attributes.
 *
 * All strings are variable-length UTF-8 (h5py returns str for attributes).
 *
 * Crash safety: this writer updates its file in place, and HDF5's metadata writes are
 * not atomic (a kill inside a flush or the final close can leave a file that does not
 * open). Campaigns and merge therefore never write their output path with it: they write
 * PATH.tmp and move it into place with dr_h5_commit (fsync + rename), and a campaign keeps
 * its finished rows in an fsync'ed journal meanwhile (journal.h, campaign_run.c). The writer
 * still disables metadata-cache evictions, so a file killed between flushes usually
 * reopens with the flushed rows, but nothing relies on that.
 *
 * Threads: HDF5 (serial build) and this module must be used from ONE thread only; a
 * campaign's worker threads hand finished rows to that thread. Every function saves,
 * silences and restores HDF5's automatic error printing, and reports failures in
 * err/errlen naming the file, object and value at fault. */
#ifndef DR_H5LOG_H
#define DR_H5LOG_H
#include "dr_rc.h"
#include <stddef.h>
#include <stdint.h>

#define DR_H5_FORMAT_VERSION 1
#define DR_SCHEMA_MAX_COLS 256

/* ---- schema: run-time description of one packed row ---- */

typedef enum { DR_COL_F64 = 0, DR_COL_I32 = 1 } dr_col_type;

typedef struct dr_col {
  char name[64];  /* member name, unique in the schema */
  int type;       /* dr_col_type */
  int count;      /* 1 scalar, > 1 fixed array (e.g. 9 for a row-major 3x3) */
  char unit[16];  /* e.g. "m/s", "" for none */
  char doc[96];   /* one-line description (truncated to fit) */
  size_t offset;  /* byte offset in a packed row, filled by dr_schema_finish */
} dr_col;

typedef struct dr_schema {
  int ncols;
  dr_col cols[DR_SCHEMA_MAX_COLS];
  size_t row_size; /* bytes per packed row, a multiple of 8; 0 until dr_schema_finish */
} dr_schema;

void dr_schema_init(dr_schema *s);
/* appends a column and returns its index, or -1 if the schema is full, name is empty,
 * longer than 63 bytes or already used, unit is longer than 15 bytes, type is unknown or
 * count < 1. unit and doc may be NULL. Invalidates a previous dr_schema_finish. */
int dr_schema_add(dr_schema *s, const char *name, int type, int count, const char *unit,
                  const char *doc);
/* computes offsets (each column aligned to 8 bytes) and row_size */
void dr_schema_finish(dr_schema *s);
/* index of the column called name, or -1 */
int dr_schema_find(const dr_schema *s, const char *name);
/* for every array column (count > 1) adds its elements as scalar columns of the same
 * type, unit and doc, so that pandas and other readers of plain tables need no
 * flattening: count 3 -> NAME_x, NAME_y, NAME_z; 9 (row-major 3x3) -> NAME_xx, NAME_xy,
 * ..., NAME_zz; else NAME_0, NAME_1, ... Columns that exist already are kept. DR_OK,
 * DR_FAIL when the schema is full or a name too long. Call before dr_schema_finish. */
dr_rc dr_schema_add_split(dr_schema *s);
/* copies each array element of n packed rows into its split column (when present) */
void dr_schema_fill_split(const dr_schema *s, void *rows, size_t n);
/* 1 when both have the same column names, types and counts in the same order
 * (units, docs and offsets are not compared) */
int dr_schema_equal(const dr_schema *a, const dr_schema *b);

/* pointers to column col of row i in a packed row buffer (finished schema; the column
 * type must match, asserted); arrays: element k is ptr[k] */
double *dr_row_f64(const dr_schema *s, void *rows, size_t i, int col);
int *dr_row_i32(const dr_schema *s, void *rows, size_t i, int col);

/* sorts packed rows by their `index` column (column 0) keeping, for a repeated index, the
 * row that came first, and drops rows with index < 0 (unwritten fill rows). In place;
 * *nrows becomes the kept count. Returns DR_OK, or DR_FAIL when out of memory (rows untouched). */
dr_rc dr_rows_sort_dedupe(const dr_schema *s, void *rows, size_t *nrows);

/* ---- writer ---- */

/* Every function below with an err buffer returns DR_OK, or with err naming the file:
 * DR_BAD_INPUT when the file is bad (missing, a directory, not HDF5, no /trials; create:
 * it exists and !force), DR_FAIL for run-time failures (HDF5, I/O, out of memory). */

typedef struct dr_h5 dr_h5; /* opaque; one open campaign file */

typedef struct dr_h5_meta {
  const char *version;     /* droprig version string */
  const char *config_yaml; /* full campaign config text ("" if none) */
  uint64_t seed;
  int n_trials;            /* planned trial count, >= 0 */
  const char *shard;       /* "K/N"; NULL means "0/1" */
  const char *created;     /* ISO-8601 UTC time to record; NULL means now */
} dr_h5_meta;

/* creates path with the layout above. Refuses ("PATH exists; use --force") when path
 * exists and !force, leaving it untouched; force truncates it. The schema must be
 * finished and start with `index` (I32, 1) and `status` (I32, 1). On error *out is NULL
 * and no partial file is left behind. */
dr_rc dr_h5_create(const char *path, int force, const dr_h5_meta *meta, const dr_schema *schema,
                   dr_h5 **out, char *err, size_t errlen);

/* opens an existing, possibly killed-mid-run, campaign file for appending in place (not
 * crash-safe; a campaign's --resume reads its journal or the file instead). Fails clearly
 * when path is not HDF5, has no /trials, or /trials' member names/types/counts/order
 * differ from schema. If done is not NULL, *done becomes a malloc'd array of n_trials
 * bytes (at least 1 byte allocated), done[i] = 1 when a row with index i is present. */
dr_rc dr_h5_open_resume(const char *path, const dr_schema *schema, dr_h5 **out,
                        unsigned char **done, char *err, size_t errlen);

/* planned trial count and path of an open file */
int dr_h5_n_trials(const dr_h5 *h);
const char *dr_h5_path(const dr_h5 *h);

/* appends nrows packed rows (layout of the schema given to create/open_resume). Every
 * row's index must be in [0, n_trials). On error the table keeps its previous rows. */
dr_rc dr_h5_append(dr_h5 *h, const void *rows, size_t nrows, char *err, size_t errlen);

/* H5Fflush: after it returns 0, a kill -9 leaves a file that opens with everything
 * appended so far. Call after each batch of rows. */
dr_rc dr_h5_flush(dr_h5 *h, char *err, size_t errlen);

/* writes /timeseries/<index> = data[nsamples][nchan] (row-major: sample s, channel c at
 * data[s * nchan + c]), replacing an existing one (a resumed trial that reruns). names
 * has nchan entries; units may be NULL (all ""), else nchan entries. nsamples, nchan >= 1.
 * Write it before appending the trial's row, so a flushed row implies its timeseries. */
dr_rc dr_h5_write_timeseries(dr_h5 *h, int index, int nsamples, int nchan, const double *data,
                             const char *const *names, const char *const *units, char *err,
                             size_t errlen);

/* all rows currently in /trials, sorted and deduplicated as dr_h5_finish would write them
 * (packed per the handle's schema; *rows malloc'd, NULL when *nrows == 0). For computing
 * the summary of a resumed campaign before finishing. */
dr_rc dr_h5_read_all(dr_h5 *h, void **rows, size_t *nrows, char *err, size_t errlen);

/* writes (or replaces) the compound dataset /summary/<name> from n packed rows of a
 * finished schema (any columns; units/docs attributes as for /trials). */
dr_rc dr_h5_write_summary_table(dr_h5 *h, const char *name, const dr_schema *schema,
                                const void *rows, size_t n, char *err, size_t errlen);

/* writes (or replaces) attribute attr on the object at obj_path ("/", "/summary",
 * "/summary/retention", ...; the object must exist) */
dr_rc dr_h5_write_attr_str(dr_h5 *h, const char *obj_path, const char *attr, const char *value,
                           char *err, size_t errlen);
dr_rc dr_h5_write_attr_f64(dr_h5 *h, const char *obj_path, const char *attr, double value,
                           char *err, size_t errlen);
dr_rc dr_h5_write_attr_int(dr_h5 *h, const char *obj_path, const char *attr, int64_t value,
                           char *err, size_t errlen);

/* rewrites /trials sorted by index without duplicate indices (first row of a repeated
 * index kept), then closes and frees h, also on error. Sorted/deduplicated output is what
 * makes resume and shard merge give the identical table. A handle from dr_h5_create whose
 * rows all came with strictly increasing indices is left as it is (nothing read back:
 * finishing a streamed table takes no memory per row). */
dr_rc dr_h5_finish(dr_h5 *h, char *err, size_t errlen);

/* closes without finishing (error, Ctrl-C after a flush); rows since the last flush are
 * written too. NULL is a no-op. */
void dr_h5_close(dr_h5 *h);

/* call first thing in a process that writes campaign files: HDF5 then does not run its
 * atexit shutdown, which flushes files whose close failed (a full disk) once more and
 * crashes doing it (HDF5 1.10, measured: segfault in H5F__close_cb at exit). The files
 * this module writes are closed explicitly; a failed one is a temporary that is removed. */
void dr_h5_no_atexit(void);

/* makes the closed file tmp durable and atomically the file at path: fsync(tmp),
 * rename(tmp, path), fsync of the folder. On error tmp is removed and path is untouched
 * (the message names both). */
dr_rc dr_h5_commit(const char *tmp, const char *path, char *err, size_t errlen);

/* ---- readers (replay, merge, report), defined in h5read.c, the reading layer (which also
 * reads by column: h5read.h); each opens and closes path itself and fails unless path is a
 * campaign file (has /trials) ---- */

typedef struct dr_h5_meta_read {
  char *version;     /* malloc'd strings, "" when the attribute is absent */
  char *config_yaml;
  char *created;
  char *shard;
  uint64_t seed;
  int n_trials;
  int format_version;
} dr_h5_meta_read;

dr_rc dr_h5_read_meta(const char *path, dr_h5_meta_read *out, char *err, size_t errlen);
void dr_h5_meta_read_free(dr_h5_meta_read *m); /* frees the strings; NULL-safe */

/* reads the compound dataset dset ("/trials", "/summary/retention", ...) in file order:
 * *schema_out is rebuilt from the stored type (with units/docs) and finished, *rows is
 * malloc'd packed per it with padding bytes zeroed (NULL when *nrows == 0). */
dr_rc dr_h5_read_table(const char *path, const char *dset, dr_schema *schema_out, void **rows,
                       size_t *nrows, char *err, size_t errlen);
/* dr_h5_read_table(path, "/trials", ...); additionally fails with "PATH: not a droprig
 * campaign file (no /trials dataset)" */
dr_rc dr_h5_read_trials(const char *path, dr_schema *schema_out, void **rows, size_t *nrows,
                        char *err, size_t errlen);

/* /trials of a file read a block of rows at a time, in file order, packed per the stored
 * type as dr_h5_read_trials (the whole table never in memory): open rebuilds *schema_out
 * and gives the row count; read fills rows [start, start + n) into rows (n * row_size
 * bytes, padding zeroed). DR_OK, or the errors of dr_h5_read_trials / rows past the end. */
typedef struct dr_h5_trials_reader dr_h5_trials_reader;
dr_rc dr_h5_trials_open(const char *path, dr_schema *schema_out, dr_h5_trials_reader **out, size_t *nrows,
                        char *err, size_t errlen);
dr_rc dr_h5_trials_read(dr_h5_trials_reader *r, size_t start, size_t n, void *rows, char *err, size_t errlen);
void dr_h5_trials_close(dr_h5_trials_reader *r); /* NULL-safe */

typedef struct dr_h5_timeseries {
  int index;      /* trial index */
  int nsamples;
  int nchan;
  double *data;   /* [nsamples * nchan], row-major */
  char **names;   /* nchan strings */
  char **units;   /* nchan strings ("" when unknown) */
} dr_h5_timeseries;

dr_rc dr_h5_read_timeseries(const char *path, int index, dr_h5_timeseries *out, char *err,
                            size_t errlen);
void dr_h5_timeseries_free(dr_h5_timeseries *ts); /* NULL-safe */

/* *indices: malloc'd ascending trial indices under /timeseries (NULL when *n == 0) */
dr_rc dr_h5_list_timeseries(const char *path, int **indices, int *n, char *err, size_t errlen);

/* attribute readers for the report: *value malloc'd for strings */
dr_rc dr_h5_read_attr_str(const char *path, const char *obj_path, const char *attr, char **value,
                          char *err, size_t errlen);
dr_rc dr_h5_read_attr_f64(const char *path, const char *obj_path, const char *attr, double *value,
                          char *err, size_t errlen);

#endif
