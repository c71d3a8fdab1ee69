/* h5read.h: reading campaign HDF5 files, the one reading layer (h5read.c; no file outside
 * montecarlo/ includes hdf5.h). Two views of the same files, both opened through the same
 * campaign-file checks (dr_h5i_open_campaign):
 *  - by rows packed per a dr_schema rebuilt from the stored type (replay, merge, resume,
 *    sweep, compare): dr_h5_read_meta, dr_h5_read_table / dr_h5_read_trials, the block
 *    reader dr_h5_trials_*, time series and root attributes; each call opens and closes
 *    the file itself;
 *  - by column as doubles (the report, its CSV and `droprig export`): dr_h5r_* below.
 * In both, "/trials" means the trial row of h5log.h in either layout: format 2's /trials
 * (scalar members) joined with /trials_arrays (the array members, put back at their
 * columns), or format 1's /trials alone. The schema, the members, their order and the rows
 * are the same from either; a damaged pair (different row counts or index, bad positions,
 * a member in both) is DR_BAD_INPUT naming the file.
 *
 * A file is opened once (dr_h5r_open), a 1-D compound table in it (/trials,
 * /summary/<name>) is opened by path (dr_h5r_table_open), its members are listed with their
 * kind and element count, and any subset of members is read as doubles, whole or in row
 * blocks (the other columns never reach memory). Every error message names the file, the
 * dataset (and member or rows) and the problem; every call silences and restores HDF5's
 * automatic error printing. One thread only (HDF5 serial build), like h5log.h. */
#ifndef DR_H5READ_H
#define DR_H5READ_H
#include <stddef.h>
#include <stdint.h>

#include "dr_rc.h"
#include "schema.h"

/* ---- by rows: each opens and closes path itself and fails unless path is a campaign file
 * (has /trials) ---- */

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

/* ---- by column ---- */

#define DR_H5R_MAX_ARRAY 64 /* longest 1-D array member read (elements) */

typedef struct dr_h5r dr_h5r;             /* an open file (read only) */
typedef struct dr_h5r_table dr_h5r_table; /* an open 1-D compound dataset of it */

/* Functions with an err buffer return DR_OK, or with err naming the file: DR_BAD_INPUT when
 * the file is missing, not HDF5 or not a campaign file, DR_FAIL for anything else (absent
 * dataset, member or attribute, HDF5 read error, out of memory). */

/* opens path read-only: "PATH: cannot open as HDF5" when it is missing or not HDF5 */
dr_rc dr_h5r_open(const char *path, dr_h5r **out, char *err, size_t errlen);
/* the same for a droprig campaign file: fails naming the file when it is missing (errno
 * text), a directory, not HDF5, or has no /trials dataset */
dr_rc dr_h5r_open_campaign(const char *path, dr_h5r **out, char *err, size_t errlen);
void dr_h5r_close(dr_h5r *r); /* NULL-safe; close its tables first */
const char *dr_h5r_path(const dr_h5r *r);
/* 1 when the object at obj ("/summary/loads") exists (each link of the path checked), else 0 */
int dr_h5r_exists(dr_h5r *r, const char *obj);

/* string and number attributes of the object at obj ("/", "/summary"): DR_FAIL with a message
 * naming file, object and attribute when absent or of another type; *value malloc'd */
dr_rc dr_h5r_attr_str(dr_h5r *r, const char *obj, const char *attr, char **value, char *err, size_t errlen);
dr_rc dr_h5r_attr_f64(dr_h5r *r, const char *obj, const char *attr, double *value, char *err, size_t errlen);

/* ---- tables ---- */

typedef enum { DR_H5R_OTHER = 0, DR_H5R_FLOAT, DR_H5R_INT, DR_H5R_ENUM } dr_h5r_kind;

typedef struct dr_h5r_member {
  char name[64];  /* member name ("" when longer than 63 bytes: then not readable) */
  int kind;       /* dr_h5r_kind of the element; OTHER: strings, nested compounds, ... */
  int count;      /* 1 scalar, n for a 1-D array of n <= DR_H5R_MAX_ARRAY numbers (not
                     enums), 0 when not readable as numbers */
} dr_h5r_member;

/* opens the 1-D compound dataset dset ("/trials": joined with /trials_arrays, see above). Errors: "PATH: no DSET dataset", "PATH: DSET is not a
 * compound (table) dataset", "PATH: DSET is not a 1-D table". */
dr_rc dr_h5r_table_open(dr_h5r *r, const char *dset, dr_h5r_table **out, char *err, size_t errlen);
void dr_h5r_table_close(dr_h5r_table *t); /* NULL-safe */
size_t dr_h5r_table_nrows(const dr_h5r_table *t);
int dr_h5r_table_nmembers(const dr_h5r_table *t);
const dr_h5r_member *dr_h5r_table_member(const dr_h5r_table *t, int mi);
int dr_h5r_table_find(const dr_h5r_table *t, const char *name); /* member index, -1 */

/* the string array attribute attr of the table with one string per member ("units",
 * "docs"): returns 1 and *v, a malloc'd array of nmembers malloc'd strings (free with
 * dr_h5r_strings_free); 0 and *v = NULL when absent, of another length or unreadable. */
int dr_h5r_table_member_strings(dr_h5r_table *t, const char *attr, char ***v);
void dr_h5r_strings_free(char **v, int n);

/* the name of code `code` of enum member mi in the stored type; 0 ok, -1 not an enum
 * member or no such code */
int dr_h5r_table_enum_name(const dr_h5r_table *t, int mi, int code, char *buf, size_t len);

/* reads rows [start, start + nrows) of the members sel[0..nsel) into out, row-major: row i
 * holds the count elements of sel[0], then of sel[1], ... as doubles. Integers are converted;
 * enum members give their integer code (first_contact_part matched by name onto today's
 * part-class numbers, so files from before a class was added read right). Errors name the
 * file, the dataset and the member or rows: a member that is not readable as numbers
 * (count 0), rows past the end, an HDF5 read failure. */
dr_rc dr_h5r_table_read(dr_h5r_table *t, const int *sel, int nsel, size_t start, size_t nrows, double *out,
                        char *err, size_t errlen);

/* one scalar member `name` over every row into out[nrows] as double / int (NaN does not
 * fit an int: error). "PATH: DSET has no member 'NAME'" when absent, "... is not a scalar
 * number" when an array or not numeric. */
dr_rc dr_h5r_column_f64(dr_h5r_table *t, const char *name, double *out, char *err, size_t errlen);
dr_rc dr_h5r_column_int(dr_h5r_table *t, const char *name, int *out, char *err, size_t errlen);

#endif
