/* h5util.c: the HDF5 helpers shared by the campaign-file writer (h5log.c) and the reading
 * layer (h5read.c): error messages from HDF5's error stack, silencing its printing, string
 * attributes, path checks, file access properties, the compound types of a schema (code
 * columns as enums) and the schema of a stored table (h5util.h). Plain HDF5 C API, one thread. */
#define _POSIX_C_SOURCE 200809L
#include "h5util.h"

#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dr_assert.h"
#include "result.h"
#include "spec.h"

/* ------------------------------------------------------------------ errors */

int dr_h5i_fail(char *err, size_t errlen, const char *fmt, ...) {
  if (err && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return -1;
}

int dr_h5i_bad(char *err, size_t errlen, const char *fmt, ...) {
  if (err && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return DR_H5I_BAD;
}

typedef struct {
  char desc[256];
} h5_detail;

/* upward walk: entry 0 is the innermost, most specific HDF5 error */
static herr_t h5_walk_cb(unsigned n, const H5E_error2_t *e, void *ctx) {
  h5_detail *d = ctx;
  if (n == 0 && e && e->desc) {
    /* the sec2 driver's message is a multi-line dump; its errno text is what matters */
    const char *m = strstr(e->desc, "error message = '");
    if (m) {
      m += strlen("error message = '");
      snprintf(d->desc, sizeof d->desc, "%.*s", (int)strcspn(m, "'"), m);
    } else {
      snprintf(d->desc, sizeof d->desc, "%.*s", (int)strcspn(e->desc, "\n"), e->desc);
    }
  }
  return 0;
}

/* like dr_h5i_fail(), appending the innermost message of HDF5's error stack; must be called
 * right after the failing HDF5 call (the next API call clears the stack) */
int dr_h5i_h5fail(char *err, size_t errlen, const char *fmt, ...) {
  h5_detail d;
  d.desc[0] = '\0';
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk_cb, &d);
  if (err && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    if (d.desc[0]) {
      size_t used = strlen(err);
      if (used < errlen) snprintf(err + used, errlen - used, " (HDF5: %s)", d.desc);
    }
  }
  return -1;
}

/* HDF5 prints its error stack to stderr by default; we turn every failure into a message
 * instead, restoring the caller's setting afterwards */
void dr_h5i_quiet_begin(dr_h5i_quiet *q) {
  q->func = NULL;
  q->data = NULL;
  H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void dr_h5i_quiet_end(const dr_h5i_quiet *q) { H5Eset_auto2(H5E_DEFAULT, q->func, q->data); }

/* closes an id without clearing a pending error stack (every HDF5 API call clears it on
 * entry), so cleanup between a failure and dr_h5i_h5fail() keeps the interesting message */
void dr_h5i_close_id(hid_t *id, herr_t (*closer)(hid_t)) {
  if (*id >= 0) {
    hid_t stack = H5Eget_num(H5E_DEFAULT) > 0 ? H5Eget_current_stack() : H5I_INVALID_HID;
    closer(*id);
    if (stack >= 0) H5Eset_current_stack(stack);
  }
  *id = H5I_INVALID_HID;
}

char *dr_h5i_dup_str(const char *s) {
  size_t n = strlen(s) + 1;
  char *p = malloc(n);
  if (p) memcpy(p, s, n);
  return p;
}

/* ------------------------------------------------------------------ HDF5 types */

/* the value names of an integer code column (0, 1, ... in order), stored as an H5T_ENUM
 * so that h5dump and h5py show the names: the result fields of kind N (status,
 * first_contact_part, orientation_at_impact), device and cfg_controller_mode. Returns
 * the count (0: not a code column); names[] points into static tables. */
#define DR_ENUM_MAX 16
static int enum_names_of(const char *col, const char *names[DR_ENUM_MAX]) {
  static const char *const device[2] = {"off", "on"};
  if (!strcmp(col, "device")) {
    names[0] = device[0];
    names[1] = device[1];
    return 2;
  }
  if (!strcmp(col, "cfg_controller_mode")) {
    static char mode[DR_ENUM_MAX][32];
    static int nmode = -1; /* from the key table: one list of mode names */
    if (nmode < 0) {
      const dr_spec_key *k = dr_spec_find("controller.mode");
      nmode = 0;
      while (k && nmode < DR_ENUM_MAX) {
        dr_spec_choice_name(k, nmode, mode[nmode], sizeof mode[nmode]);
        if (!strcmp(mode[nmode], "?")) break;
        nmode++;
      }
    }
    for (int i = 0; i < nmode; i++) names[i] = mode[i];
    return nmode;
  }
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  for (int i = 0; i < nf; i++) {
    if (f[i].kind != DR_RES_N || f[i].nnames > DR_ENUM_MAX) continue;
    char name[64];
    snprintf(name, sizeof name, "%s", f[i].path);
    for (char *p = name; *p; p++)
      if (*p == '.') *p = '_';
    if (strcmp(name, col)) continue;
    for (int k = 0; k < f[i].nnames; k++) names[k] = f[i].names[k];
    return f[i].nnames;
  }
  return 0;
}

/* an enum over native int with the given names = 0, 1, ... */
static hid_t enum_type(const char *const *names, int n) {
  hid_t t = H5Tenum_create(H5T_NATIVE_INT);
  for (int v = 0; t >= 0 && v < n; v++)
    if (H5Tenum_insert(t, names[v], &v) < 0) dr_h5i_close_id(&t, H5Tclose);
  return t;
}

/* memory compound type of s. ftype < 0 (writing): code columns as enums (enum_names_of);
 * else (reading) a member is an enum exactly when it is one in the stored type ftype, so
 * files written before the enums read as before */
hid_t dr_h5i_schema_mtype_for(const dr_schema *s, hid_t ftype) { return dr_h5i_schema_mtype_part(s, ftype, DR_H5I_PART_ALL); }

int dr_h5i_col_in_part(const dr_schema *s, int col, int part) {
  if (part == DR_H5I_PART_SCALARS) return s->cols[col].count == 1;
  if (part == DR_H5I_PART_ARRAYS) return col == 0 || s->cols[col].count > 1;
  return 1;
}

int dr_h5i_schema_has_arrays(const dr_schema *s) {
  for (int i = 0; i < s->ncols; i++)
    if (s->cols[i].count > 1) return 1;
  return 0;
}

hid_t dr_h5i_schema_mtype_part(const dr_schema *s, hid_t ftype, int part) {
  DR_ASSERT(s->row_size > 0);
  hid_t t = H5Tcreate(H5T_COMPOUND, s->row_size);
  if (t < 0) return H5I_INVALID_HID;
  for (int i = 0; i < s->ncols; i++) {
    const dr_col *c = &s->cols[i];
    if (!dr_h5i_col_in_part(s, i, part) || (ftype >= 0 && H5Tget_member_index(ftype, c->name) < 0)) continue;
    hid_t base = c->type == DR_COL_F64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT, own = H5I_INVALID_HID;
    if (c->type == DR_COL_I32 && c->count == 1) {
      if (ftype < 0) {
        const char *names[DR_ENUM_MAX];
        int n = enum_names_of(c->name, names);
        if (n > 0 && (own = enum_type(names, n)) < 0) goto bad;
      } else {
        int mi = H5Tget_member_index(ftype, c->name);
        hid_t fm = mi >= 0 ? H5Tget_member_type(ftype, (unsigned)mi) : H5I_INVALID_HID;
        if (fm >= 0 && H5Tget_class(fm) == H5T_ENUM) own = H5Tget_native_type(fm, H5T_DIR_ASCEND);
        dr_h5i_close_id(&fm, H5Tclose);
      }
    }
    if (own >= 0) base = own;
    hid_t mt = base;
    if (c->count > 1) {
      hsize_t d = (hsize_t)c->count;
      mt = H5Tarray_create2(base, 1, &d);
      if (mt < 0) {
        dr_h5i_close_id(&own, H5Tclose);
        goto bad;
      }
    }
    herr_t rc = H5Tinsert(t, c->name, c->offset, mt);
    if (c->count > 1) dr_h5i_close_id(&mt, H5Tclose);
    dr_h5i_close_id(&own, H5Tclose);
    if (rc < 0) goto bad;
  }
  return t;
bad:
  dr_h5i_close_id(&t, H5Tclose);
  return H5I_INVALID_HID;
}

hid_t dr_h5i_vlen_str_type(H5T_cset_t cset) {
  hid_t t = H5Tcopy(H5T_C_S1);
  if (t < 0) return t;
  if (H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, cset) < 0) {
    dr_h5i_close_id(&t, H5Tclose);
    return H5I_INVALID_HID;
  }
  return t;
}

static int delete_attr_if_exists(hid_t obj, const char *name) {
  htri_t ex = H5Aexists(obj, name);
  if (ex < 0) return -1;
  if (ex > 0 && H5Adelete(obj, name) < 0) return -1;
  return 0;
}

/* writes attribute `name` of `count` elements (count 0: scalar) */
int dr_h5i_write_attr_raw(hid_t obj, const char *name, hid_t ftype, hid_t mtype, hsize_t count,
                          const void *value) {
  if (delete_attr_if_exists(obj, name) < 0) return -1;
  hid_t space = count == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, NULL);
  if (space < 0) return -1;
  hid_t a = H5Acreate2(obj, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT);
  int rc = -1;
  if (a >= 0) {
    rc = H5Awrite(a, mtype, value) < 0 ? -1 : 0;
    dr_h5i_close_id(&a, H5Aclose);
  }
  dr_h5i_close_id(&space, H5Sclose);
  return rc;
}

int dr_h5i_write_attr_string(hid_t obj, const char *name, const char *value) {
  hid_t t = dr_h5i_vlen_str_type(H5T_CSET_UTF8);
  if (t < 0) return -1;
  const char *p = value ? value : "";
  int rc = dr_h5i_write_attr_raw(obj, name, t, t, 0, &p);
  dr_h5i_close_id(&t, H5Tclose);
  return rc;
}

int dr_h5i_write_attr_strings(hid_t obj, const char *name, const char *const *v, size_t n) {
  DR_ASSERT(n > 0);
  hid_t t = dr_h5i_vlen_str_type(H5T_CSET_UTF8);
  if (t < 0) return -1;
  int rc = dr_h5i_write_attr_raw(obj, name, t, t, (hsize_t)n, v);
  dr_h5i_close_id(&t, H5Tclose);
  return rc;
}

void dr_h5i_free_strings(char **v, size_t n) {
  if (!v) return;
  for (size_t i = 0; i < n; i++) free(v[i]);
  free(v);
}

/* reads a string attribute holding `expect` elements (0: scalar or 1-element) into
 * malloc'd strings. Returns 0, 1 when the attribute is absent or has another element
 * count, -1 on error. */
int dr_h5i_read_attr_strings(hid_t obj, const char *name, size_t expect, char ***out) {
  *out = NULL;
  htri_t ex = H5Aexists(obj, name);
  if (ex < 0) return -1;
  if (ex == 0) return 1;
  int rc = -1;
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  hid_t ft = H5I_INVALID_HID, space = H5I_INVALID_HID, mt = H5I_INVALID_HID;
  char **res = NULL;
  size_t n = 0;
  if (a < 0) goto done;
  ft = H5Aget_type(a);
  space = H5Aget_space(a);
  if (ft < 0 || space < 0) goto done;
  if (H5Tget_class(ft) != H5T_STRING) goto done;
  hssize_t np = H5Sget_simple_extent_npoints(space);
  if (np < 0) goto done;
  n = (size_t)np;
  if ((expect == 0 && n != 1) || (expect > 0 && n != expect)) {
    rc = 1;
    goto done;
  }
  res = calloc(n + 1, sizeof *res);
  if (!res) goto done;
  htri_t var = H5Tis_variable_str(ft);
  if (var < 0) goto done;
  if (var) {
    mt = dr_h5i_vlen_str_type(H5Tget_cset(ft));
    char **raw = calloc(n, sizeof *raw);
    if (mt < 0 || !raw || H5Aread(a, mt, raw) < 0) {
      free(raw);
      goto done;
    }
    int ok = 1;
    for (size_t i = 0; i < n; i++)
      if (!(res[i] = dr_h5i_dup_str(raw[i] ? raw[i] : ""))) ok = 0;
    H5Dvlen_reclaim(mt, space, H5P_DEFAULT, raw);
    free(raw);
    if (!ok) goto done;
  } else {
    size_t sz = H5Tget_size(ft);
    mt = H5Tcopy(H5T_C_S1);
    char *buf = calloc(n, sz + 1);
    if (mt < 0 || !buf || H5Tset_size(mt, sz + 1) < 0 || H5Tset_strpad(mt, H5T_STR_NULLTERM) < 0 ||
        H5Tset_cset(mt, H5Tget_cset(ft)) < 0 || H5Aread(a, mt, buf) < 0) {
      free(buf);
      goto done;
    }
    int ok = 1;
    for (size_t i = 0; i < n; i++)
      if (!(res[i] = dr_h5i_dup_str(buf + i * (sz + 1)))) ok = 0;
    free(buf);
    if (!ok) goto done;
  }
  *out = res;
  res = NULL;
  rc = 0;
done:
  if (res) dr_h5i_free_strings(res, n);
  dr_h5i_close_id(&mt, H5Tclose);
  dr_h5i_close_id(&space, H5Sclose);
  dr_h5i_close_id(&ft, H5Tclose);
  dr_h5i_close_id(&a, H5Aclose);
  return rc;
}

/* scalar string attribute; absent gives "" */
int dr_h5i_read_attr_string(hid_t obj, const char *name, char **out) {
  char **v = NULL;
  int rc = dr_h5i_read_attr_strings(obj, name, 0, &v);
  if (rc < 0) return -1;
  if (rc == 1) {
    *out = dr_h5i_dup_str("");
    return *out ? 0 : -1;
  }
  *out = v[0];
  free(v);
  return 0;
}

/* scalar numeric attribute converted to mtype; 1 when absent */
int dr_h5i_read_attr_num(hid_t obj, const char *name, hid_t mtype, void *value) {
  htri_t ex = H5Aexists(obj, name);
  if (ex < 0) return -1;
  if (ex == 0) return 1;
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  if (a < 0) return -1;
  hid_t space = H5Aget_space(a);
  int rc = -1;
  if (space >= 0 && H5Sget_simple_extent_npoints(space) == 1)
    rc = H5Aread(a, mtype, value) < 0 ? -1 : 0;
  dr_h5i_close_id(&space, H5Sclose);
  dr_h5i_close_id(&a, H5Aclose);
  return rc;
}

/* 1 when every component of the absolute path exists, 0 if not, -1 on error */
int dr_h5i_path_exists(hid_t file, const char *path) {
  char buf[1024];
  size_t len = strlen(path);
  if (len == 0 || len >= sizeof buf) return 0;
  memcpy(buf, path, len + 1);
  if (strcmp(buf, "/") == 0) return 1;
  for (size_t i = 1; i <= len; i++) {
    if (buf[i] == '/' || buf[i] == '\0') {
      char saved = buf[i];
      buf[i] = '\0';
      htri_t ex = H5Lexists(file, buf, H5P_DEFAULT);
      buf[i] = saved;
      if (ex < 0) return -1;
      if (ex == 0) return 0;
    }
  }
  return 1;
}

/* 1 when path names a dataset, 0 if absent or another kind of object, -1 on error */
int dr_h5i_is_dataset(hid_t file, const char *path) {
  int ex = dr_h5i_path_exists(file, path);
  if (ex <= 0) return ex;
  hid_t o = H5Oopen(file, path, H5P_DEFAULT);
  if (o < 0) return -1;
  int r = H5Iget_type(o) == H5I_DATASET;
  dr_h5i_close_id(&o, H5Oclose);
  return r;
}

int dr_h5i_ensure_group(hid_t file, const char *path) {
  int ex = dr_h5i_path_exists(file, path);
  if (ex < 0) return -1;
  if (ex) return 0;
  hid_t g = H5Gcreate2(file, path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) return -1;
  dr_h5i_close_id(&g, H5Gclose);
  return 0;
}

/* file locking on, but not fatal on file systems without flock (some NFS/Lustre mounts);
 * readers and writer must agree, HDF5 refuses to share an open file otherwise */
hid_t dr_h5i_reader_fapl(void) {
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (fapl < 0) return fapl;
  if (H5Pset_file_locking(fapl, 1, 1) < 0) {
    dr_h5i_close_id(&fapl, H5Pclose);
    return H5I_INVALID_HID;
  }
  return fapl;
}

/* writer file access: no metadata-cache evictions, so dirty metadata reaches the disk only
 * in H5Fflush/H5Fclose and the on-disk file stays the last flushed, consistent state */
hid_t dr_h5i_writer_fapl(void) {
  hid_t fapl = dr_h5i_reader_fapl();
  if (fapl < 0) return fapl;
  H5AC_cache_config_t cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  if (H5Pget_mdc_config(fapl, &cfg) < 0) goto bad;
  cfg.evictions_enabled = 0;
  cfg.incr_mode = H5C_incr__off; /* required when evictions are disabled */
  cfg.flash_incr_mode = H5C_flash_incr__off;
  cfg.decr_mode = H5C_decr__off;
  if (H5Pset_mdc_config(fapl, &cfg) < 0) goto bad;
  return fapl;
bad:
  dr_h5i_close_id(&fapl, H5Pclose);
  return H5I_INVALID_HID;
}

int dr_h5i_table_nrows(hid_t dset, hsize_t *n) {
  hid_t space = H5Dget_space(dset);
  if (space < 0) return -1;
  int rc = -1;
  if (H5Sget_simple_extent_ndims(space) == 1) rc = H5Sget_simple_extent_dims(space, n, NULL) < 0 ? -1 : 0;
  dr_h5i_close_id(&space, H5Sclose);
  return rc;
}

/* rebuilds a finished schema from a stored compound type (plus units/docs of dset) */
int dr_h5i_schema_from_dataset(hid_t dset, dr_schema *s, const char *path, const char *dpath,
                               char *err, size_t errlen) {
  dr_schema_init(s);
  hid_t ft = H5Dget_type(dset);
  if (ft < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot read the type of %s", path, dpath);
  int rc = -1;
  if (H5Tget_class(ft) != H5T_COMPOUND) {
    dr_h5i_fail(err, errlen, "%s: %s is not a compound (table) dataset", path, dpath);
    goto done;
  }
  int nm = H5Tget_nmembers(ft);
  if (nm < 1 || nm > DR_SCHEMA_MAX_COLS) {
    dr_h5i_fail(err, errlen, "%s: %s has %d members (1..%d supported)", path, dpath, nm,
         DR_SCHEMA_MAX_COLS);
    goto done;
  }
  for (int i = 0; i < nm; i++) {
    char *name = H5Tget_member_name(ft, (unsigned)i);
    hid_t mt = H5Tget_member_type(ft, (unsigned)i);
    hid_t base = H5I_INVALID_HID;
    int count = 1, type = -1;
    if (name && mt >= 0) {
      if (H5Tget_class(mt) == H5T_ARRAY) {
        int nd = H5Tget_array_ndims(mt);
        hsize_t dims[H5S_MAX_RANK];
        /* only 1-D: HDF5 cannot convert a stored [3][3] to a memory [9] */
        if (nd == 1 && H5Tget_array_dims2(mt, dims) >= 0) {
          count = dims[0] <= INT_MAX ? (int)dims[0] : -1;
          base = H5Tget_super(mt);
        }
      } else {
        base = H5Tcopy(mt);
      }
      if (base >= 0) {
        H5T_class_t cls = H5Tget_class(base);
        size_t sz = H5Tget_size(base);
        if (cls == H5T_FLOAT && sz == 8) type = DR_COL_F64;
        if (cls == H5T_INTEGER && sz == 4 && H5Tget_sign(base) == H5T_SGN_2) type = DR_COL_I32;
        if (cls == H5T_ENUM && sz == 4) { /* a code column: its integer base */
          hid_t eb = H5Tget_super(base);
          if (eb >= 0 && H5Tget_class(eb) == H5T_INTEGER && H5Tget_sign(eb) == H5T_SGN_2) type = DR_COL_I32;
          dr_h5i_close_id(&eb, H5Tclose);
        }
      }
    }
    int added = -1;
    if (type >= 0 && count >= 1) added = dr_schema_add(s, name, type, count, NULL, NULL);
    if (added < 0)
      dr_h5i_fail(err, errlen, "%s: %s member %d '%s' has an unsupported type or name (need "
           "64-bit float or 32-bit signed int, scalar or 1-D array)", path, dpath, i,
           name ? name : "?");
    dr_h5i_close_id(&base, H5Tclose);
    dr_h5i_close_id(&mt, H5Tclose);
    if (name) H5free_memory(name);
    if (added < 0) goto done;
  }
  char **units = NULL, **docs = NULL;
  if (dr_h5i_read_attr_strings(dset, "units", (size_t)nm, &units) == 0) {
    for (int i = 0; i < nm; i++) snprintf(s->cols[i].unit, sizeof s->cols[i].unit, "%s", units[i]);
    dr_h5i_free_strings(units, (size_t)nm);
  }
  if (dr_h5i_read_attr_strings(dset, "docs", (size_t)nm, &docs) == 0) {
    for (int i = 0; i < nm; i++) snprintf(s->cols[i].doc, sizeof s->cols[i].doc, "%s", docs[i]);
    dr_h5i_free_strings(docs, (size_t)nm);
  }
  dr_schema_finish(s);
  rc = 0;
done:
  dr_h5i_close_id(&ft, H5Tclose);
  return rc;
}

/* opens path read-only and checks it is a droprig campaign file (has a /trials dataset) */
int dr_h5i_open_campaign(const char *path, unsigned flags, hid_t *file, char *err,
                         size_t errlen) {
  struct stat st;
  *file = H5I_INVALID_HID;
  if (stat(path, &st) != 0)
    return dr_h5i_bad(err, errlen, "%s: cannot open campaign file: %s", path, strerror(errno));
  if (S_ISDIR(st.st_mode)) return dr_h5i_bad(err, errlen, "%s: is a directory, not a campaign file", path);
  htri_t is = H5Fis_hdf5(path);
  if (is < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot read the file", path);
  if (is == 0)
    return dr_h5i_bad(err, errlen, "%s: not a droprig campaign file (not an HDF5 file, no /trials "
                "dataset)", path);
  hid_t fapl = flags == H5F_ACC_RDWR ? dr_h5i_writer_fapl() : dr_h5i_reader_fapl();
  if (fapl < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot set up HDF5 file access", path);
  hid_t f = H5Fopen(path, flags, fapl);
  dr_h5i_close_id(&fapl, H5Pclose);
  if (f < 0)
    return dr_h5i_h5fail(err, errlen, "%s: cannot open HDF5 file%s", path,
                  flags == H5F_ACC_RDWR ? " for appending" : "");
  int ds = dr_h5i_is_dataset(f, DR_TRIALS);
  if (ds <= 0) {
    dr_h5i_close_id(&f, H5Fclose);
    return dr_h5i_bad(err, errlen, "%s: not a droprig campaign file (no /trials dataset)", path);
  }
  *file = f;
  return 0;
}


/* a /trials member the contract stores as a 32-bit integer: the campaign's own integer columns
 * and the result fields of kinds I and N (campaign.h) */
static int contract_int_column(const char *name) {
  static const char *const fixed[] = {"index", "status", "draw", "device", "cfg_controller_mode", "design"};
  for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
    if (!strcmp(name, fixed[i])) return 1;
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  for (int i = 0; i < nf; i++) {
    if (f[i].kind != DR_RES_I && f[i].kind != DR_RES_N) continue;
    char col[64];
    snprintf(col, sizeof col, "%s", f[i].path);
    for (char *p = col; *p; p++)
      if (*p == '.') *p = '_';
    if (!strcmp(col, name)) return 1;
  }
  return 0;
}

int dr_h5i_check_trials(hid_t file, hid_t dset, const char *path, hsize_t nrows, char *err, size_t errlen) {
  hid_t ft = H5Dget_type(dset);
  if (ft < 0) return dr_h5i_bad(err, errlen, "%s: cannot read the type of /trials", path);
  int rc = 0, nm = H5Tget_class(ft) == H5T_COMPOUND ? H5Tget_nmembers(ft) : -1;
  if (nm < 2) rc = dr_h5i_bad(err, errlen, "%s: /trials is not a table of trials (a compound dataset)", path);
  for (int i = 0; i < nm && rc == 0; i++) {
    char *name = H5Tget_member_name(ft, (unsigned)i);
    if (!name) continue;
    if ((i == 0 && strcmp(name, "index")) || (i == 1 && strcmp(name, "status")))
      rc = dr_h5i_bad(err, errlen, "%s: /trials member %d is '%s', a campaign file's is '%s'", path, i, name,
                      i ? "status" : "index");
    else if (contract_int_column(name)) {
      hid_t mt = H5Tget_member_type(ft, (unsigned)i);
      H5T_class_t cls = mt >= 0 ? H5Tget_class(mt) : H5T_NO_CLASS;
      if (!((cls == H5T_INTEGER || cls == H5T_ENUM) && H5Tget_size(mt) == 4))
        rc = dr_h5i_bad(err, errlen, "%s: /trials column '%s' is stored as %s, a campaign file stores it as a "
                        "32-bit integer (a foreign file?)", path, name,
                        cls == H5T_FLOAT ? "a float" : cls == H5T_ARRAY ? "an array" : "another type");
      dr_h5i_close_id(&mt, H5Tclose);
    }
    H5free_memory(name);
  }
  /* every stored row takes its bytes in the file (droprig never compresses /trials): a row
     count beyond the file size is forged (an extent over fill values) and would be read for
     ever; a finished file holds each trial at most once */
  size_t rb = H5Tget_size(ft);
  hsize_t fsize = 0;
  int nt = -1;
  double complete = 0;
  if (dr_h5i_read_attr_num(file, "n_trials", H5T_NATIVE_INT, &nt) != 0) nt = -1;
  if (dr_h5i_read_attr_num(file, "complete", H5T_NATIVE_DOUBLE, &complete) != 0) complete = 0;
  if (rc == 0 && rb > 0 && H5Fget_filesize(file, &fsize) >= 0 && nrows > fsize / rb)
    rc = dr_h5i_bad(err, errlen, "%s: /trials declares %llu rows of %zu bytes, more than the file's %llu bytes can "
                    "hold (n_trials %d): a forged or damaged file", path, (unsigned long long)nrows, rb,
                    (unsigned long long)fsize, nt);
  else if (rc == 0 && complete == 1 && nt >= 0 && nrows > (hsize_t)nt)
    rc = dr_h5i_bad(err, errlen, "%s: /trials has %llu rows, more than the %d trials of the finished campaign "
                    "(n_trials): a forged or damaged file", path, (unsigned long long)nrows, nt);
  dr_h5i_close_id(&ft, H5Tclose);
  return rc;
}

/* ------------------------------------------------------------------ the trial row */

int dr_h5i_read_attr_ints(hid_t obj, const char *name, size_t n, int *out) {
  htri_t ex = H5Aexists(obj, name);
  if (ex < 0) return -1;
  if (ex == 0) return 1;
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  if (a < 0) return -1;
  hid_t sp = H5Aget_space(a), ft = H5Aget_type(a);
  int rc = 1;
  if (sp < 0 || ft < 0) rc = -1;
  else if (H5Tget_class(ft) == H5T_INTEGER && H5Sget_simple_extent_npoints(sp) == (hssize_t)n)
    rc = n == 0 || H5Aread(a, H5T_NATIVE_INT, out) >= 0 ? 0 : -1;
  dr_h5i_close_id(&ft, H5Tclose);
  dr_h5i_close_id(&sp, H5Sclose);
  dr_h5i_close_id(&a, H5Aclose);
  return rc;
}

void dr_h5i_rows_init(dr_h5i_rows *r) {
  r->trials = r->arrays = r->mt = r->amt = H5I_INVALID_HID;
  r->nrows = 0;
}

void dr_h5i_rows_close(dr_h5i_rows *r) {
  dr_h5i_close_id(&r->amt, H5Tclose);
  dr_h5i_close_id(&r->mt, H5Tclose);
  dr_h5i_close_id(&r->arrays, H5Dclose);
  dr_h5i_close_id(&r->trials, H5Dclose);
  r->nrows = 0;
}

int dr_h5i_join_order(int na, int nb, const int *pos, int *src, int *idx, int *bad) {
  int total = na + nb - 1;
  for (int p = 0; p < total; p++) src[p] = -1;
  for (int k = 1; k < nb; k++) {
    int p = pos ? pos[k] : na + k - 1;
    if (p < 1 || p >= total || src[p] >= 0) {
      *bad = k;
      return -1;
    }
    src[p] = 1;
    idx[p] = k;
  }
  int ai = 0;
  for (int p = 0; p < total; p++)
    if (src[p] < 0) {
      src[p] = 0;
      idx[p] = ai++;
    }
  return 0;
}

/* the row of format 1 from /trials' schema a and /trials_arrays' schema b (dr_h5i_join_order).
 * 0, or DR_H5I_BAD */
static int join_schema(const dr_schema *a, const dr_schema *b, const int *pos, dr_schema *s, const char *path,
                       char *err, size_t errlen) {
  int total = a->ncols + b->ncols - 1, bad = 0;
  if (total > DR_SCHEMA_MAX_COLS)
    return dr_h5i_bad(err, errlen, "%s: /trials and " DR_TRIALS_ARRAYS " have %d members together (at most %d)",
                      path, total, DR_SCHEMA_MAX_COLS);
  int src[DR_SCHEMA_MAX_COLS], idx[DR_SCHEMA_MAX_COLS];
  if (dr_h5i_join_order(a->ncols, b->ncols, pos, src, idx, &bad) < 0) {
    int p = pos ? pos[bad] : -1;
    return dr_h5i_bad(err, errlen, "%s: " DR_TRIALS_ARRAYS " attribute positions gives member '%s' column %d, %s "
                      "(the row has columns 1..%d besides index: a damaged file)", path, b->cols[bad].name, p,
                      p < 1 || p >= total ? "outside the row" : "given to another member too", total - 1);
  }
  dr_schema_init(s);
  for (int p = 0; p < total; p++) {
    const dr_col *c = src[p] ? &b->cols[idx[p]] : &a->cols[idx[p]];
    if (dr_schema_add(s, c->name, c->type, c->count, c->unit, c->doc) < 0)
      return dr_h5i_bad(err, errlen, "%s: member '%s' is in both /trials and " DR_TRIALS_ARRAYS " (a damaged file)",
                        path, c->name);
  }
  dr_schema_finish(s);
  return 0;
}

/* the index members of /trials and /trials_arrays agree row by row (read a block at a time) */
static int check_same_index(const dr_h5i_rows *r, const char *path, char *err, size_t errlen) {
  enum { BLOCK = 65536 };
  int *x = malloc(2 * BLOCK * sizeof *x), rc = 0;
  hid_t it = H5Tcreate(H5T_COMPOUND, sizeof(int)), fs[2] = {H5Dget_space(r->trials), H5Dget_space(r->arrays)};
  hid_t ms = H5I_INVALID_HID;
  if (!x || it < 0 || fs[0] < 0 || fs[1] < 0 || H5Tinsert(it, "index", 0, H5T_NATIVE_INT) < 0)
    rc = dr_h5i_fail(err, errlen, "%s: out of memory checking the index of " DR_TRIALS_ARRAYS, path);
  for (hsize_t start = 0; rc == 0 && start < r->nrows; start += BLOCK) {
    hsize_t n = r->nrows - start < BLOCK ? r->nrows - start : BLOCK;
    dr_h5i_close_id(&ms, H5Sclose);
    if ((ms = H5Screate_simple(1, &n, NULL)) < 0) rc = -1;
    hid_t d[2] = {r->trials, r->arrays};
    for (int k = 0; k < 2 && rc == 0; k++)
      if (H5Sselect_hyperslab(fs[k], H5S_SELECT_SET, &start, NULL, &n, NULL) < 0 ||
          H5Dread(d[k], it, ms, fs[k], H5P_DEFAULT, x + k * BLOCK) < 0)
        rc = dr_h5i_h5fail(err, errlen, "%s: cannot read the index of %s", path, k ? DR_TRIALS_ARRAYS : DR_TRIALS);
    for (hsize_t i = 0; rc == 0 && i < n; i++)
      if (x[i] != x[BLOCK + i])
        rc = dr_h5i_bad(err, errlen, "%s: row %llu has index %d in /trials but %d in " DR_TRIALS_ARRAYS
                        " (the two tables are one row each: a damaged file)", path,
                        (unsigned long long)(start + i), x[i], x[BLOCK + i]);
  }
  dr_h5i_close_id(&ms, H5Sclose);
  dr_h5i_close_id(&fs[1], H5Sclose);
  dr_h5i_close_id(&fs[0], H5Sclose);
  dr_h5i_close_id(&it, H5Tclose);
  free(x);
  return rc;
}

int dr_h5i_rows_open(hid_t file, const char *path, dr_schema *s, dr_h5i_rows *r, char *err, size_t errlen) {
  dr_h5i_rows_init(r);
  dr_schema *a = malloc(sizeof *a), *b = malloc(sizeof *b);
  hid_t ft = H5I_INVALID_HID;
  int rc = -1;
  if (!a || !b) {
    rc = dr_h5i_fail(err, errlen, "%s: out of memory", path);
    goto done;
  }
  if ((r->trials = H5Dopen2(file, DR_TRIALS, H5P_DEFAULT)) < 0) {
    rc = dr_h5i_h5fail(err, errlen, "%s: cannot open /trials", path);
    goto done;
  }
  if (dr_h5i_table_nrows(r->trials, &r->nrows) < 0) {
    rc = dr_h5i_bad(err, errlen, "%s: /trials is not a 1-D table", path);
    goto done;
  }
  if ((rc = dr_h5i_check_trials(file, r->trials, path, r->nrows, err, errlen)) < 0) goto done;
  rc = DR_H5I_BAD;
  if (dr_h5i_schema_from_dataset(r->trials, a, path, DR_TRIALS, err, errlen) < 0) goto done;
  int is = dr_h5i_is_dataset(file, DR_TRIALS_ARRAYS);
  if (is < 0) {
    rc = dr_h5i_h5fail(err, errlen, "%s: cannot look up " DR_TRIALS_ARRAYS, path);
    goto done;
  }
  if (is == 0) {
    *s = *a;
  } else {
    hsize_t an = 0;
    if ((r->arrays = H5Dopen2(file, DR_TRIALS_ARRAYS, H5P_DEFAULT)) < 0) {
      rc = dr_h5i_h5fail(err, errlen, "%s: cannot open " DR_TRIALS_ARRAYS, path);
      goto done;
    }
    if (dr_h5i_schema_from_dataset(r->arrays, b, path, DR_TRIALS_ARRAYS, err, errlen) < 0) goto done;
    if (!dr_schema_has_index(b)) {
      dr_h5i_bad(err, errlen, "%s: " DR_TRIALS_ARRAYS " member 0 is '%s' (%s[%d]), a campaign file's is 'index' "
                 "(a 32-bit integer)", path, b->cols[0].name, b->cols[0].type == DR_COL_F64 ? "float64" : "int32",
                 b->cols[0].count);
      goto done;
    }
    if (dr_h5i_table_nrows(r->arrays, &an) < 0 || an != r->nrows) {
      dr_h5i_bad(err, errlen, "%s: " DR_TRIALS_ARRAYS " has %llu rows but /trials %llu (one row each: a damaged file)",
                 path, (unsigned long long)an, (unsigned long long)r->nrows);
      goto done;
    }
    int pos[DR_SCHEMA_MAX_COLS];
    int pr = dr_h5i_read_attr_ints(r->arrays, "positions", (size_t)b->ncols, pos);
    if (pr < 0) {
      rc = dr_h5i_h5fail(err, errlen, "%s: cannot read attribute positions of " DR_TRIALS_ARRAYS, path);
      goto done;
    }
    if (join_schema(a, b, pr == 0 ? pos : NULL, s, path, err, errlen) < 0) goto done;
    if ((rc = check_same_index(r, path, err, errlen)) < 0) goto done;
  }
  rc = -1;
  if ((ft = H5Dget_type(r->trials)) < 0 || (r->mt = dr_h5i_schema_mtype_part(s, ft, DR_H5I_PART_ALL)) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot build the memory type of /trials", path);
    goto done;
  }
  dr_h5i_close_id(&ft, H5Tclose);
  if (r->arrays >= 0 &&
      ((ft = H5Dget_type(r->arrays)) < 0 || (r->amt = dr_h5i_schema_mtype_part(s, ft, DR_H5I_PART_ALL)) < 0)) {
    dr_h5i_h5fail(err, errlen, "%s: cannot build the memory type of " DR_TRIALS_ARRAYS, path);
    goto done;
  }
  rc = 0;
done:
  dr_h5i_close_id(&ft, H5Tclose);
  free(a);
  free(b);
  return rc;
}

int dr_h5i_rows_read(const dr_h5i_rows *r, const dr_schema *s, hsize_t start, hsize_t n, void *rows) {
  if (n == 0) return 0;
  memset(rows, 0, (size_t)n * s->row_size);
  hid_t ms = H5Screate_simple(1, &n, NULL), fs = H5I_INVALID_HID;
  int rc = ms < 0 ? -1 : 0;
  /* the second read fills the array members of the rows the first one filled: HDF5 keeps
     the members of a compound buffer that the memory type does not name */
  hid_t d[2] = {r->trials, r->arrays}, mt[2] = {r->mt, r->amt};
  for (int k = 0; k < 2 && rc == 0; k++) {
    if (d[k] < 0) continue;
    if ((fs = H5Dget_space(d[k])) < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &n, NULL) < 0 ||
        H5Dread(d[k], mt[k], ms, fs, H5P_DEFAULT, rows) < 0)
      rc = -1;
    dr_h5i_close_id(&fs, H5Sclose);
  }
  dr_h5i_close_id(&ms, H5Sclose);
  if (rc == 0) dr_schema_zero_padding(s, rows, (size_t)n);
  return rc;
}
