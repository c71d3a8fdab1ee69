/* h5util.h: HDF5 helpers shared by the campaign-file writer (h5log.c) and the reading
 * layer (h5read.c). Private to montecarlo/: the only header that includes hdf5.h (HDF5 is a
 * PRIVATE dependency of droprig_mc). Defined in h5util.c unless noted. */
#ifndef DR_H5UTIL_H
#define DR_H5UTIL_H
#include <stddef.h>

#include <hdf5.h>

#include "dr_rc.h"
#include "h5log.h"

#define DR_TRIALS "/trials"
#define DR_TRIALS_ARRAYS "/trials_arrays" /* format 2: index and the array members of /trials */
#define DR_TS_GROUP "/timeseries"

/* Inside montecarlo/ the HDF5 helpers return 0 ok, -1 failure (DR_FAIL), -2 out of memory
 * (dr_h5i_table_read only) or DR_H5I_BAD: the input file is bad (missing, a directory, not
 * HDF5, not a campaign file), DR_BAD_INPUT once it leaves through a public function. Tests
 * of those codes are `< 0`; dr_h5i_rc turns one into the dr_rc a public function returns
 * (a dr_rc passed through stays as it is). */
#define DR_H5I_BAD (-3)
static inline dr_rc dr_h5i_rc(int rc) {
  return rc == 0 ? DR_OK : rc == DR_H5I_BAD ? DR_BAD_INPUT : rc > 0 ? (dr_rc)rc : DR_FAIL;
}

/* err = the formatted message; returns -1 */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
int dr_h5i_fail(char *err, size_t errlen, const char *fmt, ...);
/* the same for a bad input file; returns DR_H5I_BAD */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
int dr_h5i_bad(char *err, size_t errlen, const char *fmt, ...);
/* like dr_h5i_fail, appending the innermost message of HDF5's error stack; call right after
 * the failing HDF5 call (the next API call clears the stack) */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
int dr_h5i_h5fail(char *err, size_t errlen, const char *fmt, ...);

/* HDF5 prints its error stack to stderr by default: every public call turns failures into
 * messages instead, restoring the caller's setting afterwards */
typedef struct {
  H5E_auto2_t func;
  void *data;
} dr_h5i_quiet;
void dr_h5i_quiet_begin(dr_h5i_quiet *q);
void dr_h5i_quiet_end(const dr_h5i_quiet *q);

/* closes *id (if valid) keeping a pending error stack, and invalidates it */
void dr_h5i_close_id(hid_t *id, herr_t (*closer)(hid_t));
char *dr_h5i_dup_str(const char *s); /* NULL when out of memory */
void dr_h5i_free_strings(char **v, size_t n);

/* attribute name of obj as strings: expect 0 = one scalar string, else exactly expect of
 * them; *out malloc'd (free with dr_h5i_free_strings). 0 ok, 1 absent or another count, -1
 * HDF5 error (also: not a string) */
int dr_h5i_read_attr_strings(hid_t obj, const char *name, size_t expect, char ***out);
/* scalar string attribute; absent gives "" */
int dr_h5i_read_attr_string(hid_t obj, const char *name, char **out);
/* scalar numeric attribute converted to mtype; 1 when absent */
int dr_h5i_read_attr_num(hid_t obj, const char *name, hid_t mtype, void *value);

/* string attributes written (replacing one of that name): a variable-length string type of
 * cset; `name` of `count` elements (count 0: scalar) in ftype from mtype; one scalar UTF-8
 * string (NULL: ""); n UTF-8 strings. 0 ok, -1 HDF5 error */
hid_t dr_h5i_vlen_str_type(H5T_cset_t cset);
int dr_h5i_write_attr_raw(hid_t obj, const char *name, hid_t ftype, hid_t mtype, hsize_t count, const void *value);
int dr_h5i_write_attr_string(hid_t obj, const char *name, const char *value);
int dr_h5i_write_attr_strings(hid_t obj, const char *name, const char *const *v, size_t n);

/* creates the group at path unless it exists; 0 ok, -1 HDF5 error */
int dr_h5i_ensure_group(hid_t file, const char *path);
/* file access: file locking on (not fatal where flock is missing); the writer's also keeps
 * metadata in the cache until a flush or close (no evictions) */
hid_t dr_h5i_reader_fapl(void);
hid_t dr_h5i_writer_fapl(void);

/* 1 when every component of the absolute path exists, 0 if not, -1 on error */
int dr_h5i_path_exists(hid_t file, const char *path);
/* 1 when path names a dataset, 0 if absent or another kind of object, -1 on error */
int dr_h5i_is_dataset(hid_t file, const char *path);
/* opens path (H5F_ACC_RDONLY or H5F_ACC_RDWR) and checks it is a droprig campaign file (has
 * a /trials dataset), with messages naming the file: missing (errno text), a directory, not
 * HDF5, no /trials */
int dr_h5i_open_campaign(const char *path, unsigned flags, hid_t *file, char *err, size_t errlen);

/* /trials (dset of file, nrows rows) is a campaign table as droprig writes it: a compound whose
 * members 0 and 1 are index and status, whose integer columns of the contract (index, status,
 * draw, device, cfg_controller_mode, design, result fields of kinds I and N) are 32-bit
 * integers or enums, with no more rows than the file's bytes can hold (and, finished, than
 * n_trials). 0, or DR_H5I_BAD with err naming the file and what is wrong. Checked before any
 * row is read, by every reader of /trials. */
int dr_h5i_check_trials(hid_t file, hid_t dset, const char *path, hsize_t nrows, char *err, size_t errlen);

/* a finished schema from the stored compound type of dset (plus its units/docs) */
int dr_h5i_schema_from_dataset(hid_t dset, dr_schema *s, const char *path, const char *dpath, char *err,
                               size_t errlen);
/* the memory compound type of s; ftype < 0 (writing): code columns as enums; else
 * (reading) a member is an enum exactly when it is one in the stored type ftype */
hid_t dr_h5i_schema_mtype_for(const dr_schema *s, hid_t ftype);

/* The trial row of a campaign file. Format 1 stores it as one table, /trials, with array
 * members; format 2 (h5log.h) splits it so that /trials holds only scalar members (one
 * numpy/pandas column each) and /trials_arrays the index and the array members, row for
 * row, its attribute `positions` giving each of its members' column in the row. Readers
 * join the two back into the row of format 1 (same columns, same order). */
enum { DR_H5I_PART_ALL = 0, DR_H5I_PART_SCALARS = 1, DR_H5I_PART_ARRAYS = 2 };
/* 1 when column col of s belongs to part: ALL every column, SCALARS count 1, ARRAYS the
 * index (column 0) and count > 1 */
int dr_h5i_col_in_part(const dr_schema *s, int col, int part);
/* 1 when s has an array column (count > 1) */
int dr_h5i_schema_has_arrays(const dr_schema *s);
/* the memory compound type (size row_size, members at the schema's offsets) of the columns
 * of s in part; ftype >= 0: only those that are members of the stored type ftype, enums
 * where ftype has enums (reading); ftype < 0: code columns as enums (writing) */
hid_t dr_h5i_schema_mtype_part(const dr_schema *s, hid_t ftype, int part);

/* the open trial tables of a campaign file */
typedef struct dr_h5i_rows {
  hid_t trials, arrays; /* /trials; /trials_arrays, H5I_INVALID_HID when absent (format 1) */
  hid_t mt, amt;        /* memory types of their members in a packed row of the schema */
  hsize_t nrows;        /* rows of each */
} dr_h5i_rows;
void dr_h5i_rows_init(dr_h5i_rows *r);
/* opens /trials (checked: dr_h5i_check_trials) and /trials_arrays when there, and rebuilds the
 * joined, finished schema s (units and docs included). The file's layout is checked: the
 * same row count and the same index row by row in both, member 0 of /trials_arrays is
 * `index`, valid positions, no name twice. 0, DR_H5I_BAD naming the file and the fault, -1
 * HDF5 error (err filled). On error r holds what was opened (dr_h5i_rows_close it). */
int dr_h5i_rows_open(hid_t file, const char *path, dr_schema *s, dr_h5i_rows *r, char *err, size_t errlen);
/* rows [start, start + n) packed per s (n * row_size bytes; padding zeroed); 0 or -1 */
int dr_h5i_rows_read(const dr_h5i_rows *r, const dr_schema *s, hsize_t start, hsize_t n, void *rows);
void dr_h5i_rows_close(dr_h5i_rows *r);
/* the joined member order: na members of /trials, nb of /trials_arrays (its member 0, index,
 * not repeated) with pos (nb entries, or NULL: after /trials' members) from its attribute
 * positions. Fills src[p] (0 /trials, 1 /trials_arrays) and idx[p] (member there) for
 * p < na + nb - 1. 0, or -1 with *bad the /trials_arrays member whose position is invalid
 * (outside 1..na + nb - 2 or taken twice). */
int dr_h5i_join_order(int na, int nb, const int *pos, int *src, int *idx, int *bad);
/* the int32 array attribute name of obj with exactly n elements into out: 0, 1 absent or
 * another length or not integers, -1 HDF5 error */
int dr_h5i_read_attr_ints(hid_t obj, const char *name, size_t n, int *out);
/* rows of a 1-D dataset; 0 ok, -1 not 1-D or HDF5 error */
int dr_h5i_table_nrows(hid_t dset, hsize_t *n);
/* the whole table packed per s (*rows malloc'd, NULL when empty); 0 ok, -1 HDF5, -2 memory.
 * Defined in h5read.c (the writer's resume reads its rows through it too). */
int dr_h5i_table_read(hid_t dset, hid_t mtype, const dr_schema *s, void **rows, size_t *nrows);

#endif
