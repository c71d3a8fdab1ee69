/* h5log.c: the campaign HDF5 file (see the layout in h5log.h): the writer, resume, and the
 * HDF5 helpers it shares with the reading layer h5read.c (h5log_impl.h). Plain HDF5 C API
 * only, from one thread: the serial library and the high-level H5TB/H5LT are not
 * thread-safe. */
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

#include "h5log_impl.h"
#include "result.h"
#include "spec.h"

#define DR_TRIALS_TMP "/trials.finish_tmp" /* sorted copy while finishing, then renamed */
#define DR_SUMMARY_GROUP "/summary"
#define DR_COLUMNS "/columns" /* name, unit, doc of each /trials member */
#define DR_TABLE_CHUNK_ROWS 256
#define DR_TABLE_CHUNK_BYTES ((size_t)1 << 20) /* default raw-data chunk cache size */

_Static_assert(sizeof(int) == 4, "I32 columns are stored as C int / H5T_NATIVE_INT");

struct dr_h5 {
  hid_t file;
  hid_t trials;   /* the /trials dataset */
  hid_t mtype;    /* memory compound type of `schema` */
  hsize_t nrows;  /* current extent of /trials */
  int in_order;   /* /trials was empty at create and every row since came with a strictly
                     increasing index: already sorted and unique, dr_h5_finish reads nothing */
  int last_index; /* index of the last row appended (in_order) */
  int n_trials;   /* planned trial count (root attribute) */
  char *path;
  dr_schema schema; /* the caller's row layout */
};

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

/* ------------------------------------------------------------------ schema */

void dr_schema_init(dr_schema *s) {
  DR_ASSERT(s);
  memset(s, 0, sizeof *s);
}

int dr_schema_find(const dr_schema *s, const char *name) {
  DR_ASSERT(s && name);
  for (int i = 0; i < s->ncols; i++)
    if (strcmp(s->cols[i].name, name) == 0) return i;
  return -1;
}

int dr_schema_add(dr_schema *s, const char *name, int type, int count, const char *unit,
                  const char *doc) {
  DR_ASSERT(s);
  if (!name || !name[0] || strlen(name) >= sizeof s->cols[0].name) return -1;
  if (unit && strlen(unit) >= sizeof s->cols[0].unit) return -1;
  if (type != DR_COL_F64 && type != DR_COL_I32) return -1;
  if (count < 1 || s->ncols >= DR_SCHEMA_MAX_COLS) return -1;
  if (dr_schema_find(s, name) >= 0) return -1;
  dr_col *c = &s->cols[s->ncols];
  memset(c, 0, sizeof *c);
  snprintf(c->name, sizeof c->name, "%s", name);
  c->type = type;
  c->count = count;
  snprintf(c->unit, sizeof c->unit, "%s", unit ? unit : "");
  snprintf(c->doc, sizeof c->doc, "%s", doc ? doc : ""); /* docs are free text: truncate */
  s->row_size = 0;
  return s->ncols++;
}

static size_t col_width(const dr_col *c) {
  return (size_t)c->count * (c->type == DR_COL_F64 ? sizeof(double) : sizeof(int));
}

static size_t align8(size_t x) { return (x + 7u) & ~(size_t)7u; }

void dr_schema_finish(dr_schema *s) {
  DR_ASSERT(s);
  size_t pos = 0;
  for (int i = 0; i < s->ncols; i++) {
    s->cols[i].offset = align8(pos);
    pos = s->cols[i].offset + col_width(&s->cols[i]);
  }
  s->row_size = align8(pos);
}

/* name of element k of array column c as its own scalar column: 3 -> _x _y _z,
 * 9 (row-major 3x3) -> _xx _xy ... _zz, else _0, _1, ... */
static void split_name(const dr_col *c, int k, char *buf, size_t len) {
  static const char *const xyz[3] = {"x", "y", "z"};
  if (c->count == 3) snprintf(buf, len, "%s_%s", c->name, xyz[k]);
  else if (c->count == 9) snprintf(buf, len, "%s_%s%s", c->name, xyz[k / 3], xyz[k % 3]);
  else snprintf(buf, len, "%s_%d", c->name, k);
}

dr_rc dr_schema_add_split(dr_schema *s) {
  DR_ASSERT(s);
  int n = s->ncols;
  for (int i = 0; i < n; i++) {
    const dr_col c = s->cols[i]; /* a copy: adding may not move it, but keep it simple */
    if (c.count < 2) continue;
    for (int k = 0; k < c.count; k++) {
      char name[96], doc[200];
      split_name(&c, k, name, sizeof name);
      if (strlen(name) >= sizeof s->cols[0].name) return DR_FAIL;
      if (dr_schema_find(s, name) >= 0) continue; /* already there (a stored schema) */
      snprintf(doc, sizeof doc, "element %d of %s: %s", k, c.name, c.doc);
      if (dr_schema_add(s, name, c.type, 1, c.unit, doc) < 0) return DR_FAIL;
    }
  }
  return DR_OK;
}

void dr_schema_fill_split(const dr_schema *s, void *rows, size_t n) {
  DR_ASSERT(s && s->row_size > 0);
  for (int i = 0; i < s->ncols; i++) {
    const dr_col *c = &s->cols[i];
    if (c->count < 2) continue;
    for (int k = 0; k < c->count; k++) {
      char name[96];
      split_name(c, k, name, sizeof name);
      int j = dr_schema_find(s, name);
      if (j < 0 || s->cols[j].type != c->type || s->cols[j].count != 1) continue;
      size_t w = c->type == DR_COL_F64 ? sizeof(double) : sizeof(int);
      for (size_t r = 0; r < n; r++) {
        char *row = (char *)rows + r * s->row_size;
        memcpy(row + s->cols[j].offset, row + c->offset + (size_t)k * w, w);
      }
    }
  }
}

int dr_schema_equal(const dr_schema *a, const dr_schema *b) {
  DR_ASSERT(a && b);
  if (a->ncols != b->ncols) return 0;
  for (int i = 0; i < a->ncols; i++) {
    const dr_col *x = &a->cols[i], *y = &b->cols[i];
    if (strcmp(x->name, y->name) != 0 || x->type != y->type || x->count != y->count) return 0;
  }
  return 1;
}

double *dr_row_f64(const dr_schema *s, void *rows, size_t i, int col) {
  DR_ASSERT(s && rows && s->row_size > 0 && col >= 0 && col < s->ncols);
  DR_ASSERT(s->cols[col].type == DR_COL_F64);
  return (double *)(void *)((char *)rows + i * s->row_size + s->cols[col].offset);
}

int *dr_row_i32(const dr_schema *s, void *rows, size_t i, int col) {
  DR_ASSERT(s && rows && s->row_size > 0 && col >= 0 && col < s->ncols);
  DR_ASSERT(s->cols[col].type == DR_COL_I32);
  return (int *)(void *)((char *)rows + i * s->row_size + s->cols[col].offset);
}

static int schema_has_index(const dr_schema *s) {
  return s->ncols >= 1 && strcmp(s->cols[0].name, "index") == 0 &&
         s->cols[0].type == DR_COL_I32 && s->cols[0].count == 1;
}

typedef struct {
  int idx;
  size_t pos;
} dr_sort_key;

static int cmp_sort_key(const void *pa, const void *pb) {
  const dr_sort_key *a = pa, *b = pb;
  if (a->idx != b->idx) return (a->idx > b->idx) - (a->idx < b->idx);
  return (a->pos > b->pos) - (a->pos < b->pos); /* first appended wins */
}

/* *changed = 1 when the kept rows differ from the input (order or count) */
static int sort_dedupe(const dr_schema *s, void *rows, size_t *nrows, int *changed) {
  DR_ASSERT(s && nrows && schema_has_index(s) && s->row_size > 0);
  size_t n = *nrows, rs = s->row_size;
  *changed = 0;
  if (n == 0) return 0;
  dr_sort_key *keys = malloc(n * sizeof *keys);
  char *tmp = malloc(n * rs);
  if (!keys || !tmp) {
    free(keys);
    free(tmp);
    return -1;
  }
  for (size_t i = 0; i < n; i++) {
    keys[i].idx = *dr_row_i32(s, rows, i, 0);
    keys[i].pos = i;
  }
  qsort(keys, n, sizeof *keys, cmp_sort_key);
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    if (keys[i].idx < 0) continue;                         /* never-written fill row */
    if (m > 0 && keys[i].idx == keys[i - 1].idx) continue; /* sorted: dups are adjacent */
    if (keys[i].pos != m) *changed = 1;
    memcpy(tmp + m * rs, (char *)rows + keys[i].pos * rs, rs);
    m++;
  }
  if (m != n) *changed = 1;
  memcpy(rows, tmp, m * rs);
  *nrows = m;
  free(keys);
  free(tmp);
  return 0;
}

dr_rc dr_rows_sort_dedupe(const dr_schema *s, void *rows, size_t *nrows) {
  int changed;
  return dr_h5i_rc(sort_dedupe(s, rows, nrows, &changed));
}

/* stored reads leave conversion junk in padding; zero it so rows compare with memcmp */
void dr_h5i_zero_padding(const dr_schema *s, void *rows, size_t n) {
  for (size_t r = 0; r < n; r++) {
    char *row = (char *)rows + r * s->row_size;
    size_t pos = 0;
    for (int i = 0; i < s->ncols; i++) {
      memset(row + pos, 0, s->cols[i].offset - pos);
      pos = s->cols[i].offset + col_width(&s->cols[i]);
    }
    memset(row + pos, 0, s->row_size - pos);
  }
}

static const char *col_type_name(int type) { return type == DR_COL_F64 ? "F64" : "I32"; }

/* ------------------------------------------------------------------ HDF5 helpers */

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
hid_t dr_h5i_schema_mtype_for(const dr_schema *s, hid_t ftype) {
  DR_ASSERT(s->row_size > 0);
  hid_t t = H5Tcreate(H5T_COMPOUND, s->row_size);
  if (t < 0) return H5I_INVALID_HID;
  for (int i = 0; i < s->ncols; i++) {
    const dr_col *c = &s->cols[i];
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

static hid_t schema_mtype(const dr_schema *s) { return dr_h5i_schema_mtype_for(s, H5I_INVALID_HID); }

static hid_t vlen_str_type(H5T_cset_t cset) {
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
static int write_attr_raw(hid_t obj, const char *name, hid_t ftype, hid_t mtype, hsize_t count,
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

static int write_attr_string(hid_t obj, const char *name, const char *value) {
  hid_t t = vlen_str_type(H5T_CSET_UTF8);
  if (t < 0) return -1;
  const char *p = value ? value : "";
  int rc = write_attr_raw(obj, name, t, t, 0, &p);
  dr_h5i_close_id(&t, H5Tclose);
  return rc;
}

static int write_attr_strings(hid_t obj, const char *name, const char *const *v, size_t n) {
  DR_ASSERT(n > 0);
  hid_t t = vlen_str_type(H5T_CSET_UTF8);
  if (t < 0) return -1;
  int rc = write_attr_raw(obj, name, t, t, (hsize_t)n, v);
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
    mt = vlen_str_type(H5Tget_cset(ft));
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

static int ensure_group(hid_t file, const char *path) {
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
static hid_t reader_fapl(void) {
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
static hid_t writer_fapl(void) {
  hid_t fapl = reader_fapl();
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

static hsize_t table_chunk_rows(size_t row_size) {
  size_t r = DR_TABLE_CHUNK_BYTES / row_size;
  if (r > DR_TABLE_CHUNK_ROWS) r = DR_TABLE_CHUNK_ROWS;
  return r < 1 ? 1 : (hsize_t)r;
}

/* /columns: one row (name, unit, doc; variable-length UTF-8 strings) per member of
 * /trials, in member order, so a reader needs no positional attribute arrays */
static int write_columns_table(hid_t file, const dr_schema *s) {
  typedef struct {
    const char *name, *unit, *doc;
  } crow;
  int ok = 0;
  hid_t st = vlen_str_type(H5T_CSET_UTF8), t = H5I_INVALID_HID, sp = H5I_INVALID_HID, d = H5I_INVALID_HID;
  crow *rows = malloc((size_t)(s->ncols ? s->ncols : 1) * sizeof *rows);
  if (st < 0 || !rows) goto done;
  for (int i = 0; i < s->ncols; i++) rows[i] = (crow){s->cols[i].name, s->cols[i].unit, s->cols[i].doc};
  hsize_t n = (hsize_t)s->ncols;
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

/* creates an empty extendible compound table with units/docs attributes */
static hid_t create_table(hid_t file, const char *path, const dr_schema *s, hid_t mtype) {
  hid_t ftype = H5I_INVALID_HID, space = H5I_INVALID_HID, dcpl = H5I_INVALID_HID;
  hid_t dset = H5I_INVALID_HID;
  const char **units = NULL, **docs = NULL;
  void *fill = NULL;
  int ok = 0;
  hsize_t dims = 0, maxdims = H5S_UNLIMITED, chunk = table_chunk_rows(s->row_size);
  /* packed on disk: no padding bytes in the file, HDF5 converts on read/write */
  if ((ftype = H5Tcopy(mtype)) < 0 || H5Tpack(ftype) < 0) goto done;
  if ((space = H5Screate_simple(1, &dims, &maxdims)) < 0) goto done;
  if ((dcpl = H5Pcreate(H5P_DATASET_CREATE)) < 0 || H5Pset_chunk(dcpl, 1, &chunk) < 0) goto done;
  if (!(fill = calloc(1, s->row_size))) goto done;
  if (schema_has_index(s)) *dr_row_i32(s, fill, 0, 0) = -1; /* unwritten rows: index -1 */
  if (H5Pset_fill_value(dcpl, mtype, fill) < 0) goto done;
  dset = H5Dcreate2(file, path, ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (dset < 0) goto done;
  units = malloc((size_t)s->ncols * sizeof *units);
  docs = malloc((size_t)s->ncols * sizeof *docs);
  if (!units || !docs) goto done;
  for (int i = 0; i < s->ncols; i++) {
    units[i] = s->cols[i].unit;
    docs[i] = s->cols[i].doc;
  }
  if (write_attr_strings(dset, "units", units, (size_t)s->ncols) < 0) goto done;
  if (write_attr_strings(dset, "docs", docs, (size_t)s->ncols) < 0) goto done;
  if (!strcmp(path, DR_TRIALS) && write_columns_table(file, s) < 0) goto done;
  ok = 1;
done:
  free(units);
  free(docs);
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
  hid_t fapl = flags == H5F_ACC_RDWR ? writer_fapl() : reader_fapl();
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
  dr_h5i_close_id(&h->trials, H5Dclose);
  dr_h5i_close_id(&h->mtype, H5Tclose);
  dr_h5i_close_id(&h->file, H5Fclose);
  free(h->path);
  free(h);
}

static dr_h5 *h5_alloc(const char *path, const dr_schema *schema) {
  dr_h5 *h = calloc(1, sizeof *h);
  if (!h) return NULL;
  h->file = h->trials = h->mtype = H5I_INVALID_HID;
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
  if (!schema_has_index(s))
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
  hid_t fapl = writer_fapl();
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
  if (write_attr_string(h->file, "droprig_version", meta->version) < 0 ||
      write_attr_string(h->file, "config_yaml", meta->config_yaml) < 0 ||
      write_attr_raw(h->file, "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, 0, &meta->seed) < 0 ||
      write_attr_raw(h->file, "n_trials", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &nt) < 0 ||
      write_attr_string(h->file, "created", created) < 0 ||
      write_attr_string(h->file, "shard", meta->shard ? meta->shard : "0/1") < 0 ||
      write_attr_raw(h->file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &fv) < 0)
    goto bad;
  what = "/trials";
  if ((h->mtype = schema_mtype(&h->schema)) < 0) goto bad;
  if ((h->trials = create_table(h->file, DR_TRIALS, &h->schema, h->mtype)) < 0) goto bad;
  h->in_order = 1;
  h->last_index = -1;
  what = "groups /timeseries and /summary";
  if (ensure_group(h->file, DR_TS_GROUP) < 0 || ensure_group(h->file, DR_SUMMARY_GROUP) < 0)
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
  hid_t itype = H5I_INVALID_HID;
  rc = -1;
  int r = dr_h5i_read_attr_num(h->file, "format_version", H5T_NATIVE_INT, &fv);
  if (r != 0 || fv != DR_H5_FORMAT_VERSION) {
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
  /* a kill inside finish before its close can leave the sorted copy: drop it */
  int tmp = dr_h5i_path_exists(h->file, DR_TRIALS_TMP);
  if (tmp > 0 && H5Ldelete(h->file, DR_TRIALS_TMP, H5P_DEFAULT) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot remove leftover %s", path, DR_TRIALS_TMP);
    goto done;
  }
  if ((h->trials = H5Dopen2(h->file, DR_TRIALS, H5P_DEFAULT)) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot open /trials", path);
    goto done;
  }
  if (!(stored = malloc(sizeof *stored))) {
    dr_h5i_fail(err, errlen, "%s: out of memory", path);
    goto done;
  }
  if (dr_h5i_schema_from_dataset(h->trials, stored, path, DR_TRIALS, err, errlen) < 0) goto done;
  if (!dr_schema_equal(stored, schema)) {
    describe_mismatch(stored, schema, path, err, errlen);
    goto done;
  }
  if ((h->mtype = schema_mtype(&h->schema)) < 0 || dr_h5i_table_nrows(h->trials, &h->nrows) < 0) {
    dr_h5i_h5fail(err, errlen, "%s: cannot read the shape of /trials", path);
    goto done;
  }
  if (ensure_group(h->file, DR_TS_GROUP) < 0 || ensure_group(h->file, DR_SUMMARY_GROUP) < 0) {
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
  if (table_write(h->trials, h->mtype, h->nrows, (hsize_t)nrows, rows) < 0)
    rc = dr_h5i_h5fail(err, errlen, "%s: cannot append %zu rows to /trials at row %llu", h->path,
                nrows, (unsigned long long)h->nrows);
  else {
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
  if (write_attr_strings(dset, "columns", names, (size_t)nchan) < 0 ||
      write_attr_strings(dset, "units", u, (size_t)nchan) < 0 ||
      write_attr_raw(dset, "index", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &index) < 0)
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
  int r = dr_h5i_table_read(h->trials, h->mtype, &h->schema, rows, nrows);
  if (r == -2) return dr_h5i_fail(err, errlen, "%s: out of memory reading /trials", h->path);
  if (r < 0) return dr_h5i_h5fail(err, errlen, "%s: cannot read /trials", h->path);
  if (sort_dedupe(&h->schema, *rows, nrows, changed) < 0) {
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
  if (mt >= 0 && (d = create_table(h->file, dpath, s, mt)) >= 0 &&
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
    rc = write_attr_string(o, attr, s);
  else if (kind == ATTR_F64)
    rc = write_attr_raw(o, attr, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, &f);
  else
    rc = write_attr_raw(o, attr, H5T_STD_I64LE, H5T_NATIVE_INT64, 0, &i);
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
    /* write the sorted table beside the old one and swap links: a kill before the
     * final close leaves the old table (metadata is not written before close) */
    hid_t d = create_table(h->file, DR_TRIALS_TMP, &h->schema, h->mtype);
    if (d < 0 || table_write(d, h->mtype, 0, (hsize_t)n, rows) < 0) {
      rc = dr_h5i_h5fail(err, errlen, "%s: cannot write the sorted trial table", h->path);
      dr_h5i_close_id(&d, H5Dclose);
      H5Ldelete(h->file, DR_TRIALS_TMP, H5P_DEFAULT);
    } else {
      dr_h5i_close_id(&h->trials, H5Dclose);
      if (H5Ldelete(h->file, DR_TRIALS, H5P_DEFAULT) < 0 ||
          H5Lmove(h->file, DR_TRIALS_TMP, h->file, DR_TRIALS, H5P_DEFAULT, H5P_DEFAULT) < 0)
        rc = dr_h5i_h5fail(err, errlen, "%s: cannot replace /trials by the sorted table", h->path);
      dr_h5i_close_id(&d, H5Dclose);
    }
  }
  free(rows);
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
  /* the rename itself becomes durable with the folder */
  char dir[4096];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash == dir) dir[1] = '\0';
  else if (slash) *slash = '\0';
  else snprintf(dir, sizeof dir, ".");
  int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    fsync(dfd);
    close(dfd);
  }
  return DR_OK;
}
