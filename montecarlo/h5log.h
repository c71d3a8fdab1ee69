/* h5log.h: the campaign HDF5 file and its writer (h5log.c): layout, create, resume, append,
 * finish, commit. The row schema is schema.h; reading is h5read.h (h5read.c); the HDF5
 * helpers both share are h5util.c.
 *
 * File layout, format_version 2 (HDF5 default file format: no SWMR, no LIBVER_LATEST,
 * readable by h5dump, h5py and HDF5 >= 1.8):
 *
 *   /                         root attributes:
 *     droprig_version         string   droprig version that wrote the file
 *     config_yaml             string   full text of the campaign configuration
 *     seed                    uint64   campaign seed
 *     n_trials                int32    planned trial count (indices are 0..n_trials-1)
 *     created                 string   ISO-8601 UTC creation time, "2024-05-01T12:34:56Z"
 *     shard                   string   "K/N" for shard K of N, "0/1" when not sharded
 *     format_version          int32    2 (1: arrays inside /trials, see below)
 *   /trials                   1-D compound dataset, one row per trial, chunked, extendible
 *                             (maxdims unlimited), uncompressed. Members: the scalar
 *                             columns of the schema in order (F64 -> IEEE double, I32 ->
 *                             32-bit int), so that numpy/pandas read it as a plain table.
 *                             Member 0 is `index` (trial index), member 1 `status`. Fill
 *                             value: index = -1 (a row that was never written). After dr_h5_finish the rows are sorted by
 *                             index with no duplicate index; before it (run killed, not
 *                             finished) they are in completion order and may repeat.
 *                             Integer code columns (status, first_contact_part,
 *                             orientation_at_impact, device, cfg_controller_mode) are
 *                             H5T_ENUM over int32, so h5dump and h5py show their names;
 *                             the array columns also appear as scalar columns (com_x, ...,
 *                             inertia_xx, ..., loads_arm_root_moment_max_0, ...).
 *     units, docs             attributes: string arrays aligned with the members
 *   /trials_arrays            (only when the schema has array columns) the same kind of
 *                             table, row for row with /trials (same count, same index in
 *                             the same row, sorted and rewritten with it): member 0
 *                             `index`, then the array columns (count > 1 -> 1-D array
 *                             member of that length) in schema order.
 *     units, docs             attributes as for /trials
 *     positions               int32 array: each member's column number in the schema (the
 *                             row readers rebuild, index = 0)
 *                             Format 1 files have no /trials_arrays: their /trials holds
 *                             every column in schema order, arrays included. Every reader
 *                             (h5read.h) reads both layouts as the same row of the schema.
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

#include "schema.h"

#define DR_H5_FORMAT_VERSION 2 /* 1: arrays in /trials (read, resumed in place in its layout) */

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

/* writes (or replaces) the dataset /<name> at the root (not trials, columns, summary or
 * timeseries) from n >= 1 packed rows of a finished schema: a fixed-size contiguous compound
 * of native members at the schema's offsets, without the units/docs attributes (sweep's
 * /designs) */
dr_rc dr_h5_write_table(dr_h5 *h, const char *name, const dr_schema *schema, const void *rows, size_t n, char *err,
                        size_t errlen);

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

/* ---- readers: h5read.h (by rows packed per a schema, and by column) ---- */
#include "h5read.h"

#endif
