/* h5read.c: the reading layer of campaign files: by column (h5read.h), and h5log.h's
 * readers (meta, whole tables, time series, attributes) used by replay, merge, resume
 * checks, compare and the report. */
#define _POSIX_C_SOURCE 200809L
#include "h5read.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_assert.h"
#include "h5util.h"
#include "result.h" /* dr_contact_part_names: first_contact_part matched by name */

struct dr_h5r {
  hid_t file;
  char *path;
};

struct dr_h5r_table {
  dr_h5r *r;
  hid_t dset[2], ftype[2], fspace[2]; /* [1]: /trials_arrays joined to /trials (format 2), else invalid */
  char *dset_path;
  size_t nrows;
  int nm;
  dr_h5r_member *m;
  int *src, *smi; /* member mi is member smi[mi] of dataset src[mi] */
};

/* ------------------------------------------------------------ files */

/* opens path read-only: any HDF5 file, or (campaign) a campaign file with its checks */
static int h5r_open(const char *path, int campaign, dr_h5r **out, char *err, size_t errlen) {
  DR_ASSERT(path && out);
  *out = NULL;
  dr_h5r *r = calloc(1, sizeof *r);
  char *p = dr_h5i_dup_str(path);
  if (!r || !p) {
    free(r);
    free(p);
    return dr_h5i_fail(err, errlen, "%s: out of memory", path);
  }
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = 0;
  if (campaign) {
    rc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, &r->file, err, errlen);
  } else {
    r->file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (r->file < 0) rc = dr_h5i_bad(err, errlen, "%s: cannot open as HDF5", path);
  }
  dr_h5i_quiet_end(&q);
  if (rc != 0) {
    free(r);
    free(p);
    return rc;
  }
  r->path = p;
  *out = r;
  return 0;
}

dr_rc dr_h5r_open(const char *path, dr_h5r **out, char *err, size_t errlen) {
  return dr_h5i_rc(h5r_open(path, 0, out, err, errlen));
}

dr_rc dr_h5r_open_campaign(const char *path, dr_h5r **out, char *err, size_t errlen) {
  return dr_h5i_rc(h5r_open(path, 1, out, err, errlen));
}

void dr_h5r_close(dr_h5r *r) {
  if (!r) return;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  dr_h5i_close_id(&r->file, H5Fclose);
  dr_h5i_quiet_end(&q);
  free(r->path);
  free(r);
}

const char *dr_h5r_path(const dr_h5r *r) { return r->path; }

int dr_h5r_exists(dr_h5r *r, const char *obj) {
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int e = dr_h5i_path_exists(r->file, obj) > 0;
  dr_h5i_quiet_end(&q);
  return e;
}

/* ------------------------------------------------------------ attributes */

void dr_h5r_strings_free(char **v, int n) {
  if (!v) return;
  for (int i = 0; i < n; i++) free(v[i]);
  free(v);
}

static int attr_any(dr_h5r *r, const char *obj, const char *attr, char **sval, double *fval, char *err,
                    size_t errlen) {
  if (dr_h5i_path_exists(r->file, obj) <= 0) return dr_h5i_fail(err, errlen, "%s: object %s does not exist", r->path, obj);
  hid_t o = H5Oopen(r->file, obj, H5P_DEFAULT);
  if (o < 0) return dr_h5i_fail(err, errlen, "%s: cannot open %s", r->path, obj);
  int rc = -1;
  if (H5Aexists(o, attr) <= 0) {
    dr_h5i_fail(err, errlen, "%s: %s has no attribute %s", r->path, obj, attr);
  } else if (sval) {
    char **v = NULL;
    if (dr_h5i_read_attr_strings(o, attr, 0, &v) == 0) {
      *sval = v[0];
      free(v);
      rc = 0;
    }
  } else {
    hid_t a = H5Aopen(o, attr, H5P_DEFAULT), sp = a >= 0 ? H5Aget_space(a) : H5I_INVALID_HID;
    hid_t ft = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
    H5T_class_t cls = ft >= 0 ? H5Tget_class(ft) : H5T_NO_CLASS;
    if (sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1 && (cls == H5T_INTEGER || cls == H5T_FLOAT) &&
        H5Aread(a, H5T_NATIVE_DOUBLE, fval) >= 0)
      rc = 0;
    dr_h5i_close_id(&ft, H5Tclose);
    dr_h5i_close_id(&sp, H5Sclose);
    dr_h5i_close_id(&a, H5Aclose);
  }
  if (rc != 0 && H5Aexists(o, attr) > 0)
    dr_h5i_fail(err, errlen, "%s: attribute %s of %s is not a scalar %s", r->path, attr, obj, sval ? "string" : "number");
  dr_h5i_close_id(&o, H5Oclose);
  return rc;
}

dr_rc dr_h5r_attr_str(dr_h5r *r, const char *obj, const char *attr, char **value, char *err, size_t errlen) {
  DR_ASSERT(r && obj && attr && value);
  *value = NULL;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = attr_any(r, obj, attr, value, NULL, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5r_attr_f64(dr_h5r *r, const char *obj, const char *attr, double *value, char *err, size_t errlen) {
  DR_ASSERT(r && obj && attr && value);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = attr_any(r, obj, attr, NULL, value, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

/* ------------------------------------------------------------ tables */

/* kind and count of member mi of the compound ftype (see dr_h5r_member) */
static void describe(hid_t ftype, unsigned mi, dr_h5r_member *m) {
  memset(m, 0, sizeof *m);
  char *name = H5Tget_member_name(ftype, mi);
  if (name && strlen(name) < sizeof m->name) snprintf(m->name, sizeof m->name, "%s", name);
  if (name) H5free_memory(name);
  hid_t mt = H5Tget_member_type(ftype, mi), base = H5I_INVALID_HID;
  int count = 0;
  if (mt >= 0 && H5Tget_class(mt) == H5T_ARRAY) {
    hsize_t dims[1];
    if (H5Tget_array_ndims(mt) == 1 && H5Tget_array_dims2(mt, dims) >= 0 && dims[0] >= 1 &&
        dims[0] <= DR_H5R_MAX_ARRAY) {
      count = (int)dims[0];
      base = H5Tget_super(mt);
    }
  } else if (mt >= 0) {
    count = 1;
    base = H5Tcopy(mt);
  }
  H5T_class_t cls = base >= 0 ? H5Tget_class(base) : H5T_NO_CLASS;
  m->kind = cls == H5T_FLOAT ? DR_H5R_FLOAT : cls == H5T_INTEGER ? DR_H5R_INT : cls == H5T_ENUM ? DR_H5R_ENUM : DR_H5R_OTHER;
  if (m->kind == DR_H5R_ENUM && count > 1) m->kind = DR_H5R_OTHER; /* arrays of codes: none stored */
  m->count = m->kind != DR_H5R_OTHER && m->name[0] ? count : 0;
  dr_h5i_close_id(&base, H5Tclose);
  dr_h5i_close_id(&mt, H5Tclose);
}

/* /trials_arrays of a format 2 file joined to the open /trials: the file's layout checked
 * (dr_h5i_rows_open), the members of both listed in the row's order */
static int open_arrays(dr_h5r_table *t, char *err, size_t errlen) {
  dr_h5r *r = t->r;
  dr_schema *s = malloc(sizeof *s);
  dr_h5i_rows rows;
  int rc = s ? dr_h5i_rows_open(r->file, r->path, s, &rows, err, errlen) : dr_h5i_fail(err, errlen, "%s: out of memory", r->path);
  if (s) dr_h5i_rows_close(&rows);
  free(s);
  if (rc < 0) return rc;
  int na = t->nm, nb = 0, bad = 0;
  if ((t->dset[1] = H5Dopen2(r->file, DR_TRIALS_ARRAYS, H5P_DEFAULT)) < 0 || (t->ftype[1] = H5Dget_type(t->dset[1])) < 0 ||
      (t->fspace[1] = H5Dget_space(t->dset[1])) < 0 || (nb = H5Tget_nmembers(t->ftype[1])) < 1)
    return dr_h5i_h5fail(err, errlen, "%s: cannot open " DR_TRIALS_ARRAYS, r->path);
  int *pos = malloc((size_t)nb * sizeof *pos), pr = pos ? dr_h5i_read_attr_ints(t->dset[1], "positions", (size_t)nb, pos) : -1;
  t->nm = na + nb - 1;
  free(t->m);
  t->m = calloc((size_t)t->nm + 1, sizeof *t->m);
  t->src = calloc((size_t)t->nm + 1, sizeof *t->src);
  t->smi = calloc((size_t)t->nm + 1, sizeof *t->smi);
  if (!pos || !t->m || !t->src || !t->smi || pr < 0) rc = dr_h5i_fail(err, errlen, "%s: cannot list the members of %s", r->path, DR_TRIALS_ARRAYS);
  else if (dr_h5i_join_order(na, nb, pr == 0 ? pos : NULL, t->src, t->smi, &bad) < 0)
    rc = dr_h5i_bad(err, errlen, "%s: " DR_TRIALS_ARRAYS " attribute positions is invalid", r->path);
  free(pos);
  if (rc < 0) return rc;
  for (int i = 0; i < t->nm; i++) describe(t->ftype[t->src[i]], (unsigned)t->smi[i], &t->m[i]);
  return 0;
}

dr_rc dr_h5r_table_open(dr_h5r *r, const char *dset, dr_h5r_table **out, char *err, size_t errlen) {
  DR_ASSERT(r && dset && out);
  *out = NULL;
  dr_h5r_table *t = calloc(1, sizeof *t);
  if (!t || !(t->dset_path = dr_h5i_dup_str(dset))) {
    free(t);
    return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: out of memory opening %s", r->path, dset));
  }
  t->r = r;
  for (int k = 0; k < 2; k++) t->dset[k] = t->ftype[k] = t->fspace[k] = H5I_INVALID_HID;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = -1, trials = !strcmp(dset, DR_TRIALS);
  hsize_t n = 0;
  if (dr_h5i_path_exists(r->file, dset) <= 0 || (t->dset[0] = H5Dopen2(r->file, dset, H5P_DEFAULT)) < 0) {
    dr_h5i_fail(err, errlen, "%s: no %s dataset", r->path, dset);
  } else if ((t->ftype[0] = H5Dget_type(t->dset[0])) < 0 || H5Tget_class(t->ftype[0]) != H5T_COMPOUND) {
    dr_h5i_fail(err, errlen, "%s: %s is not a compound (table) dataset", r->path, dset);
  } else if ((t->fspace[0] = H5Dget_space(t->dset[0])) < 0 || H5Sget_simple_extent_ndims(t->fspace[0]) != 1 ||
             H5Sget_simple_extent_dims(t->fspace[0], &n, NULL) < 0) {
    dr_h5i_fail(err, errlen, "%s: %s is not a 1-D table", r->path, dset);
  } else if ((t->nm = H5Tget_nmembers(t->ftype[0])) < 0 || !(t->m = calloc((size_t)t->nm + 1, sizeof *t->m))) {
    dr_h5i_fail(err, errlen, "%s: cannot list the members of %s", r->path, dset);
  } else if (trials && dr_h5i_check_trials(r->file, t->dset[0], r->path, n, err, errlen) < 0) {
    rc = DR_H5I_BAD; /* the campaign table: its contract checked before a row is read */
  } else {
    for (int i = 0; i < t->nm; i++) describe(t->ftype[0], (unsigned)i, &t->m[i]);
    t->nrows = (size_t)n;
    int two = trials ? dr_h5i_is_dataset(r->file, DR_TRIALS_ARRAYS) : 0;
    rc = two < 0 ? dr_h5i_fail(err, errlen, "%s: cannot look up " DR_TRIALS_ARRAYS, r->path)
                 : two ? open_arrays(t, err, errlen) : 0;
  }
  dr_h5i_quiet_end(&q);
  if (rc != 0) {
    dr_h5r_table_close(t);
    return rc == DR_H5I_BAD || trials ? DR_BAD_INPUT : DR_FAIL;
  }
  *out = t;
  return DR_OK;
}

void dr_h5r_table_close(dr_h5r_table *t) {
  if (!t) return;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  for (int k = 0; k < 2; k++) {
    dr_h5i_close_id(&t->fspace[k], H5Sclose);
    dr_h5i_close_id(&t->ftype[k], H5Tclose);
    dr_h5i_close_id(&t->dset[k], H5Dclose);
  }
  dr_h5i_quiet_end(&q);
  free(t->m);
  free(t->src);
  free(t->smi);
  free(t->dset_path);
  free(t);
}

/* dataset, stored type and member number of member mi */
static int msrc(const dr_h5r_table *t, int mi) { return t->src ? t->src[mi] : 0; }
static unsigned mnum(const dr_h5r_table *t, int mi) { return t->smi ? (unsigned)t->smi[mi] : (unsigned)mi; }

size_t dr_h5r_table_nrows(const dr_h5r_table *t) { return t->nrows; }
int dr_h5r_table_nmembers(const dr_h5r_table *t) { return t->nm; }

const dr_h5r_member *dr_h5r_table_member(const dr_h5r_table *t, int mi) {
  DR_ASSERT(mi >= 0 && mi < t->nm);
  return &t->m[mi];
}

int dr_h5r_table_find(const dr_h5r_table *t, const char *name) {
  for (int i = 0; i < t->nm; i++)
    if (t->m[i].name[0] && !strcmp(t->m[i].name, name)) return i;
  return -1;
}

int dr_h5r_table_member_strings(dr_h5r_table *t, const char *attr, char ***v) {
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  *v = NULL;
  int rc = 1;
  if (!t->src) {
    rc = t->nm > 0 ? dr_h5i_read_attr_strings(t->dset[0], attr, (size_t)t->nm, v) : 1;
  } else { /* joined: the attribute of each dataset, in the row's order */
    int n[2] = {H5Tget_nmembers(t->ftype[0]), H5Tget_nmembers(t->ftype[1])};
    char **part[2] = {NULL, NULL};
    if (n[0] > 0 && n[1] > 0 && dr_h5i_read_attr_strings(t->dset[0], attr, (size_t)n[0], &part[0]) == 0 &&
        dr_h5i_read_attr_strings(t->dset[1], attr, (size_t)n[1], &part[1]) == 0 &&
        (*v = calloc((size_t)t->nm + 1, sizeof **v))) {
      rc = 0;
      for (int i = 0; i < t->nm; i++) { /* moved out of the parts: each string freed once */
        (*v)[i] = part[t->src[i]][t->smi[i]];
        part[t->src[i]][t->smi[i]] = NULL;
      }
    }
    for (int k = 0; k < 2; k++) {
      if (!part[k]) continue;
      for (int i = 0; i < n[k]; i++) free(part[k][i]);
      free(part[k]);
    }
  }
  dr_h5i_quiet_end(&q);
  if (rc != 0) *v = NULL;
  return rc == 0;
}

int dr_h5r_table_enum_name(const dr_h5r_table *t, int mi, int code, char *buf, size_t len) {
  if (mi < 0 || mi >= t->nm || t->m[mi].kind != DR_H5R_ENUM) return -1;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  hid_t et = H5Tget_member_type(t->ftype[msrc(t, mi)], mnum(t, mi));
  int rc = et >= 0 && H5Tenum_nameof(et, &code, buf, len) >= 0 ? 0 : -1;
  dr_h5i_close_id(&et, H5Tclose);
  dr_h5i_quiet_end(&q);
  return rc;
}

/* the memory type of member mi as doubles (count elements), or for an enum the native
 * enum int (HDF5 converts no enum to a number); the part class by name into today's
 * numbers, so files written before the class prop (none = 5) read right */
static hid_t member_mtype(const dr_h5r_table *t, int mi) {
  const dr_h5r_member *m = &t->m[mi];
  if (m->kind == DR_H5R_ENUM) {
    hid_t fm = H5Tget_member_type(t->ftype[msrc(t, mi)], mnum(t, mi)), mt = H5I_INVALID_HID;
    if (fm < 0) return fm;
    if (!strcmp(m->name, "first_contact_part")) {
      mt = H5Tenum_create(H5T_NATIVE_INT);
      for (int v = 0; mt >= 0 && v <= DR_NCLASS; v++)
        if (H5Tenum_insert(mt, dr_contact_part_names[v], &v) < 0) dr_h5i_close_id(&mt, H5Tclose);
    }
    if (mt < 0) mt = H5Tget_native_type(fm, H5T_DIR_ASCEND);
    dr_h5i_close_id(&fm, H5Tclose);
    return mt;
  }
  if (m->count == 1) return H5Tcopy(H5T_NATIVE_DOUBLE);
  hsize_t dims[1] = {(hsize_t)m->count};
  return H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, dims);
}

static int table_read(dr_h5r_table *t, const int *sel, int nsel, size_t start, size_t nrows, double *out,
                      char *err, size_t errlen) {
  const char *path = t->r->path, *ds = t->dset_path;
  size_t rowd = 0;
  for (int k = 0; k < nsel; k++) {
    if (sel[k] < 0 || sel[k] >= t->nm) return dr_h5i_fail(err, errlen, "%s: %s has no member %d", path, ds, sel[k]);
    if (t->m[sel[k]].count < 1)
      return dr_h5i_fail(err, errlen, "%s: %s member '%s' is not a number or 1-D number array", path, ds,
                  t->m[sel[k]].name);
    rowd += (size_t)t->m[sel[k]].count;
  }
  if (start > t->nrows || nrows > t->nrows - start)
    return dr_h5i_fail(err, errlen, "%s: %s has %zu rows, rows %zu..%zu asked", path, ds, t->nrows, start, start + nrows);
  if (nrows == 0 || nsel == 0) return 0;
  /* one read per dataset holding selected members; the second fills the members the first
     left alone (HDF5 keeps what a compound memory type does not name) */
  hid_t mt = H5I_INVALID_HID, ms = H5I_INVALID_HID;
  int rc = -1;
  hsize_t hs = (hsize_t)start, hn = (hsize_t)nrows;
  if ((ms = H5Screate_simple(1, &hn, NULL)) < 0) goto h5bad;
  for (int src = 0; src < 2; src++) {
    if (t->dset[src] < 0) continue;
    if ((mt = H5Tcreate(H5T_COMPOUND, rowd * sizeof(double))) < 0) goto h5bad;
    size_t off = 0;
    int any = 0;
    for (int k = 0; k < nsel; k++) {
      if (msrc(t, sel[k]) == src) {
        hid_t et = member_mtype(t, sel[k]);
        herr_t e = et >= 0 ? H5Tinsert(mt, t->m[sel[k]].name, off * sizeof(double), et) : -1;
        dr_h5i_close_id(&et, H5Tclose);
        if (e < 0) goto h5bad;
        any = 1;
      }
      off += (size_t)t->m[sel[k]].count;
    }
    if (any && (H5Sselect_hyperslab(t->fspace[src], H5S_SELECT_SET, &hs, NULL, &hn, NULL) < 0 ||
                H5Dread(t->dset[src], mt, ms, t->fspace[src], H5P_DEFAULT, out) < 0)) {
      dr_h5i_fail(err, errlen, "%s: cannot read %s rows %zu..%zu", path, src ? DR_TRIALS_ARRAYS : ds, start,
                  start + nrows - 1);
      goto done;
    }
    dr_h5i_close_id(&mt, H5Tclose);
  }
  /* enums were read as native ints into their double slot: widen them in place */
  size_t off = 0;
  for (int k = 0; k < nsel; k++) {
    if (t->m[sel[k]].kind == DR_H5R_ENUM)
      for (size_t i = 0; i < nrows; i++) {
        int v;
        memcpy(&v, &out[i * rowd + off], sizeof v);
        out[i * rowd + off] = (double)v;
      }
    off += (size_t)t->m[sel[k]].count;
  }
  rc = 0;
  goto done;
h5bad:
  dr_h5i_fail(err, errlen, "%s: cannot build the memory type of the %s columns", path, ds);
done:
  dr_h5i_close_id(&ms, H5Sclose);
  dr_h5i_close_id(&mt, H5Tclose);
  return rc;
}

dr_rc dr_h5r_table_read(dr_h5r_table *t, const int *sel, int nsel, size_t start, size_t nrows, double *out,
                        char *err, size_t errlen) {
  DR_ASSERT(t && (nsel == 0 || sel) && (nrows == 0 || nsel == 0 || out));
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = table_read(t, sel, nsel, start, nrows, out, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5r_column_f64(dr_h5r_table *t, const char *name, double *out, char *err, size_t errlen) {
  int mi = dr_h5r_table_find(t, name);
  if (mi < 0) return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: %s has no member '%s'", t->r->path, t->dset_path, name));
  if (t->m[mi].count != 1)
    return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: %s member '%s' is not a scalar number", t->r->path,
                                 t->dset_path, name));
  return dr_h5i_rc(dr_h5r_table_read(t, &mi, 1, 0, t->nrows, out, err, errlen));
}

dr_rc dr_h5r_column_int(dr_h5r_table *t, const char *name, int *out, char *err, size_t errlen) {
  double *v = malloc((t->nrows ? t->nrows : 1) * sizeof *v);
  if (!v) return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: out of memory reading %s/%s", t->r->path, t->dset_path, name));
  int rc = dr_h5r_column_f64(t, name, v, err, errlen);
  for (size_t i = 0; rc == 0 && i < t->nrows; i++) {
    if (!(v[i] >= -2147483648.0 && v[i] <= 2147483647.0) || v[i] != floor(v[i]))
      rc = dr_h5i_fail(err, errlen, "%s: %s member '%s' row %zu holds %g, not an int", t->r->path, t->dset_path, name,
                i, v[i]);
    else out[i] = (int)v[i];
  }
  free(v);
  return dr_h5i_rc(rc);
}

/* ------------------------------------------------------------ by rows (packed per a schema) */

/* reads the whole table into a malloc'd buffer packed per s (NULL when empty) */
int dr_h5i_table_read(hid_t dset, hid_t mtype, const dr_schema *s, void **rows, size_t *nrows) {
  hsize_t n = 0;
  *rows = NULL;
  *nrows = 0;
  if (dr_h5i_table_nrows(dset, &n) < 0) return -1;
  if (n == 0) return 0;
  void *buf = calloc((size_t)n, s->row_size);
  if (!buf) return -2;
  if (H5Dread(dset, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
    free(buf);
    return -1;
  }
  dr_schema_zero_padding(s, buf, (size_t)n);
  *rows = buf;
  *nrows = (size_t)n;
  return 0;
}


static int read_meta_impl(const char *path, dr_h5_meta_read *m, char *err, size_t errlen) {
  memset(m, 0, sizeof *m);
  hid_t f;
  int orc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, &f, err, errlen);
  if (orc < 0) return orc;
  int rc = -1;
  if (dr_h5i_read_attr_string(f, "droprig_version", &m->version) < 0 ||
      dr_h5i_read_attr_string(f, "config_yaml", &m->config_yaml) < 0 ||
      dr_h5i_read_attr_string(f, "created", &m->created) < 0 ||
      dr_h5i_read_attr_string(f, "shard", &m->shard) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot read the root string attributes", path);
    goto done;
  }
  if (dr_h5i_read_attr_num(f, "seed", H5T_NATIVE_UINT64, &m->seed) < 0 ||
      dr_h5i_read_attr_num(f, "n_trials", H5T_NATIVE_INT, &m->n_trials) < 0 ||
      dr_h5i_read_attr_num(f, "format_version", H5T_NATIVE_INT, &m->format_version) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot read root attributes seed/n_trials/format_version", path);
    goto done;
  }
  rc = 0;
done:
  dr_h5i_close_id(&f, H5Fclose);
  if (rc < 0) dr_h5_meta_read_free(m);
  return rc;
}

dr_rc dr_h5_read_meta(const char *path, dr_h5_meta_read *out, char *err, size_t errlen) {
  DR_ASSERT(path && out);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = read_meta_impl(path, out, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

void dr_h5_meta_read_free(dr_h5_meta_read *m) {
  if (!m) return;
  free(m->version);
  free(m->config_yaml);
  free(m->created);
  free(m->shard);
  m->version = m->config_yaml = m->created = m->shard = NULL;
}

/* the one way a table other than /trials (dr_h5i_rows_open) is opened for packed rows: the
 * campaign file checked, dataset dset, its schema rebuilt from the stored type, the memory
 * type, the row count. On error the ids opened so far are left in *f, *d, *mt for the
 * caller to close. */
static int open_rows(const char *path, const char *dset, dr_schema *s, hid_t *f, hid_t *d, hid_t *mt, hsize_t *n,
                     char *err, size_t errlen) {
  *f = *d = *mt = H5I_INVALID_HID;
  *n = 0;
  int orc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, f, err, errlen);
  if (orc < 0) return orc;
  if (dr_h5i_is_dataset(*f, dset) <= 0) return dr_h5i_fail(err, errlen, "%s: no dataset %s", path, dset);
  if ((*d = H5Dopen2(*f, dset, H5P_DEFAULT)) < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot open %s", path, dset);
  if (dr_h5i_schema_from_dataset(*d, s, path, dset, err, errlen) < 0) return -1;
  hid_t ft = H5Dget_type(*d);
  *mt = ft >= 0 ? dr_h5i_schema_mtype_for(s, ft) : H5I_INVALID_HID;
  dr_h5i_close_id(&ft, H5Tclose);
  if (*mt < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot build the memory type of %s", path, dset);
  if (dr_h5i_table_nrows(*d, n) < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot read %s", path, dset);
  return 0;
}

/* the trial rows of a file (/trials joined with /trials_arrays), whole */
static int read_trials_impl(const char *path, dr_schema *s, void **rows, size_t *nrows, char *err, size_t errlen) {
  hid_t f;
  int rc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, &f, err, errlen);
  if (rc < 0) return rc;
  dr_h5i_rows r;
  rc = dr_h5i_rows_open(f, path, s, &r, err, errlen);
  if (rc == 0 && r.nrows > 0) {
    void *buf = r.nrows <= SIZE_MAX / s->row_size ? malloc((size_t)r.nrows * s->row_size) : NULL;
    if (!buf) rc = dr_h5i_fail(err, errlen, "%s: out of memory reading %s", path, DR_TRIALS);
    else if (dr_h5i_rows_read(&r, s, 0, r.nrows, buf) < 0) {
      rc = dr_h5i_h5fail(err, errlen, "%s: cannot read %s", path, DR_TRIALS);
      free(buf);
    } else {
      *rows = buf;
      *nrows = (size_t)r.nrows;
    }
  }
  dr_h5i_rows_close(&r);
  dr_h5i_close_id(&f, H5Fclose);
  return rc;
}

static int read_table_impl(const char *path, const char *dset, dr_schema *s, void **rows,
                           size_t *nrows, char *err, size_t errlen) {
  *rows = NULL;
  *nrows = 0;
  if (!strcmp(dset, DR_TRIALS)) return read_trials_impl(path, s, rows, nrows, err, errlen);
  hid_t f, d, mt;
  hsize_t n;
  int rc = open_rows(path, dset, s, &f, &d, &mt, &n, err, errlen);
  if (rc == 0) {
    int r = dr_h5i_table_read(d, mt, s, rows, nrows);
    if (r == -2) rc = dr_h5i_fail(err, errlen, "%s: out of memory reading %s", path, dset);
    else if (r < 0) rc = dr_h5i_h5fail(err, errlen, "%s: cannot read %s", path, dset);
  }
  dr_h5i_close_id(&mt, H5Tclose);
  dr_h5i_close_id(&d, H5Dclose);
  dr_h5i_close_id(&f, H5Fclose);
  return rc;
}

dr_rc dr_h5_read_table(const char *path, const char *dset, dr_schema *schema_out, void **rows,
                       size_t *nrows, char *err, size_t errlen) {
  DR_ASSERT(path && dset && schema_out && rows && nrows);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = read_table_impl(path, dset, schema_out, rows, nrows, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5_read_trials(const char *path, dr_schema *schema_out, void **rows, size_t *nrows,
                        char *err, size_t errlen) {
  return dr_h5i_rc(dr_h5_read_table(path, DR_TRIALS, schema_out, rows, nrows, err, errlen));
}

struct dr_h5_trials_reader {
  hid_t file;
  dr_h5i_rows rows; /* /trials and /trials_arrays */
  dr_schema schema;
  char *path;
};

void dr_h5_trials_close(dr_h5_trials_reader *r) {
  if (!r) return;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  dr_h5i_rows_close(&r->rows);
  dr_h5i_close_id(&r->file, H5Fclose);
  dr_h5i_quiet_end(&q);
  free(r->path);
  free(r);
}

static int trials_open_impl(const char *path, dr_schema *s, dr_h5_trials_reader *r, char *err, size_t errlen) {
  int rc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, &r->file, err, errlen);
  if (rc == 0) rc = dr_h5i_rows_open(r->file, path, s, &r->rows, err, errlen);
  if (rc == 0) r->schema = *s;
  return rc;
}

dr_rc dr_h5_trials_open(const char *path, dr_schema *schema_out, dr_h5_trials_reader **out, size_t *nrows,
                        char *err, size_t errlen) {
  DR_ASSERT(path && schema_out && out && nrows);
  *out = NULL;
  *nrows = 0;
  dr_h5_trials_reader *r = calloc(1, sizeof *r);
  if (!r || !(r->path = dr_h5i_dup_str(path))) {
    free(r);
    return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: out of memory", path));
  }
  r->file = H5I_INVALID_HID;
  dr_h5i_rows_init(&r->rows);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = trials_open_impl(path, schema_out, r, err, errlen);
  dr_h5i_quiet_end(&q);
  if (rc < 0) {
    dr_h5_trials_close(r);
    return dr_h5i_rc(rc);
  }
  *out = r;
  *nrows = (size_t)r->rows.nrows;
  return DR_OK;
}

dr_rc dr_h5_trials_read(dr_h5_trials_reader *r, size_t start, size_t n, void *rows, char *err, size_t errlen) {
  DR_ASSERT(r && (n == 0 || rows));
  if (n == 0) return DR_OK;
  if (start > (size_t)r->rows.nrows || n > (size_t)r->rows.nrows - start)
    return dr_h5i_rc(dr_h5i_fail(err, errlen, "%s: rows [%zu, %zu) of %s are past its %llu rows", r->path, start,
                                 start + n, DR_TRIALS, (unsigned long long)r->rows.nrows));
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = dr_h5i_rows_read(&r->rows, &r->schema, (hsize_t)start, (hsize_t)n, rows);
  if (rc < 0) dr_h5i_h5fail(err, errlen, "%s: cannot read rows [%zu, %zu) of %s", r->path, start, start + n, DR_TRIALS);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

static int read_ts_impl(const char *path, int index, dr_h5_timeseries *ts, char *err,
                        size_t errlen) {
  memset(ts, 0, sizeof *ts);
  ts->index = index;
  hid_t f, d = H5I_INVALID_HID, space = H5I_INVALID_HID;
  int orc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, &f, err, errlen);
  if (orc < 0) return orc;
  char dpath[64];
  snprintf(dpath, sizeof dpath, DR_TS_GROUP "/%d", index);
  int rc = -1;
  if (dr_h5i_is_dataset(f, dpath) <= 0) {
    dr_h5i_fail(err, errlen, "%s: no timeseries for trial %d (%s absent)", path, index, dpath);
    goto done;
  }
  hsize_t dims[2];
  if ((d = H5Dopen2(f, dpath, H5P_DEFAULT)) < 0 || (space = H5Dget_space(d)) < 0 ||
      H5Sget_simple_extent_ndims(space) != 2 || H5Sget_simple_extent_dims(space, dims, NULL) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: %s is not a 2-D dataset", path, dpath);
    goto done;
  }
  if (dims[0] > INT_MAX || dims[1] > INT_MAX || dims[0] * dims[1] > SIZE_MAX / sizeof(double)) {
    dr_h5i_fail(err, errlen, "%s: %s is too large (%llu x %llu)", path, dpath,
         (unsigned long long)dims[0], (unsigned long long)dims[1]);
    goto done;
  }
  ts->nsamples = (int)dims[0];
  ts->nchan = (int)dims[1];
  size_t total = (size_t)(dims[0] * dims[1]);
  ts->data = malloc(total > 0 ? total * sizeof(double) : 1);
  if (!ts->data) {
    dr_h5i_fail(err, errlen, "%s: out of memory reading %s", path, dpath);
    goto done;
  }
  if (total > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ts->data) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot read %s", path, dpath);
    goto done;
  }
  size_t nc = (size_t)ts->nchan;
  const char *attrs[2] = {"columns", "units"};
  char ***dst[2] = {&ts->names, &ts->units};
  for (int k = 0; k < 2; k++) {
    int r = nc > 0 ? dr_h5i_read_attr_strings(d, attrs[k], nc, dst[k]) : 1;
    if (r < 0) {
      dr_h5i_h5fail(err, errlen, "%s: cannot read attribute %s of %s", path, attrs[k], dpath);
      goto done;
    }
    if (r == 1) { /* absent or wrong length: blank names rather than failing */
      *dst[k] = calloc(nc + 1, sizeof(char *));
      if (!*dst[k]) goto oom;
      for (size_t c = 0; c < nc; c++)
        if (!((*dst[k])[c] = dr_h5i_dup_str(""))) goto oom;
    }
  }
  rc = 0;
  goto done;
oom:
  dr_h5i_fail(err, errlen, "%s: out of memory reading %s", path, dpath);
done:
  dr_h5i_close_id(&space, H5Sclose);
  dr_h5i_close_id(&d, H5Dclose);
  dr_h5i_close_id(&f, H5Fclose);
  if (rc < 0) dr_h5_timeseries_free(ts);
  return rc;
}

dr_rc dr_h5_read_timeseries(const char *path, int index, dr_h5_timeseries *out, char *err,
                            size_t errlen) {
  DR_ASSERT(path && out);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = read_ts_impl(path, index, out, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

void dr_h5_timeseries_free(dr_h5_timeseries *ts) {
  if (!ts) return;
  size_t nc = ts->nchan > 0 ? (size_t)ts->nchan : 0;
  /* name arrays are NULL-terminated (calloc'd nc + 1), free what was filled */
  if (ts->names)
    for (size_t c = 0; c < nc && ts->names[c]; c++) free(ts->names[c]);
  if (ts->units)
    for (size_t c = 0; c < nc && ts->units[c]; c++) free(ts->units[c]);
  free(ts->names);
  free(ts->units);
  free(ts->data);
  memset(ts, 0, sizeof *ts);
}

static int cmp_int(const void *pa, const void *pb) {
  int a = *(const int *)pa, b = *(const int *)pb;
  return (a > b) - (a < b);
}

static int list_ts_impl(const char *path, int **indices, int *n, char *err, size_t errlen) {
  *indices = NULL;
  *n = 0;
  hid_t f, g = H5I_INVALID_HID;
  int orc = dr_h5i_open_campaign(path, H5F_ACC_RDONLY, &f, err, errlen);
  if (orc < 0) return orc;
  int rc = -1;
  int *v = NULL;
  int ex = dr_h5i_path_exists(f, DR_TS_GROUP);
  if (ex <= 0) {
    rc = ex < 0 ? dr_h5i_h5fail(err, errlen, "%s: cannot look up /timeseries", path) : 0;
    goto done;
  }
  H5G_info_t info;
  if ((g = H5Gopen2(f, DR_TS_GROUP, H5P_DEFAULT)) < 0 || H5Gget_info(g, &info) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot open /timeseries", path);
    goto done;
  }
  if (info.nlinks > INT_MAX) {
    dr_h5i_fail(err, errlen, "%s: /timeseries has too many entries", path);
    goto done;
  }
  v = malloc((info.nlinks > 0 ? (size_t)info.nlinks : 1u) * sizeof *v);
  if (!v) {
    dr_h5i_fail(err, errlen, "%s: out of memory listing /timeseries", path);
    goto done;
  }
  int m = 0;
  for (hsize_t i = 0; i < info.nlinks; i++) {
    char name[64];
    ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name,
                                     H5P_DEFAULT);
    if (len < 0) {
      dr_h5i_h5fail(err, errlen, "%s: cannot list /timeseries entry %llu", path, (unsigned long long)i);
      goto done;
    }
    if (len == 0 || (size_t)len >= sizeof name) continue;
    char *end = NULL;
    errno = 0;
    long x = strtol(name, &end, 10);
    if (errno || *end != '\0' || x < 0 || x > INT_MAX) continue; /* not ours */
    v[m++] = (int)x;
  }
  qsort(v, (size_t)m, sizeof *v, cmp_int);
  if (m > 0) {
    *indices = v;
    v = NULL;
  }
  *n = m;
  rc = 0;
done:
  free(v);
  dr_h5i_close_id(&g, H5Gclose);
  dr_h5i_close_id(&f, H5Fclose);
  return rc;
}

dr_rc dr_h5_list_timeseries(const char *path, int **indices, int *n, char *err, size_t errlen) {
  DR_ASSERT(path && indices && n);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = list_ts_impl(path, indices, n, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

/* the path-based attribute readers are the by-column reader's, on a file opened for the call */
static int read_attr_any(const char *path, const char *obj_path, const char *attr, char **sval, double *fval,
                         char *err, size_t errlen) {
  dr_h5r *r;
  int rc = h5r_open(path, 1, &r, err, errlen);
  if (rc != 0) return rc;
  rc = attr_any(r, obj_path, attr, sval, fval, err, errlen);
  dr_h5r_close(r);
  return rc;
}

dr_rc dr_h5_read_attr_str(const char *path, const char *obj_path, const char *attr, char **value,
                          char *err, size_t errlen) {
  DR_ASSERT(path && obj_path && attr && value);
  *value = NULL;
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = read_attr_any(path, obj_path, attr, value, NULL, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}

dr_rc dr_h5_read_attr_f64(const char *path, const char *obj_path, const char *attr, double *value,
                          char *err, size_t errlen) {
  DR_ASSERT(path && obj_path && attr && value);
  dr_h5i_quiet q;
  dr_h5i_quiet_begin(&q);
  int rc = read_attr_any(path, obj_path, attr, NULL, value, err, errlen);
  dr_h5i_quiet_end(&q);
  return dr_h5i_rc(rc);
}
