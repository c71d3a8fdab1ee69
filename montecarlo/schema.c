/* schema.c: the run-time description of a packed /trials row (schema.h): columns, offsets,
 * the split scalar columns of arrays, row access and sorting rows by trial index. No HDF5. */
#include "schema.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_assert.h"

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

size_t dr_col_width(const dr_col *c) {
  return (size_t)c->count * (c->type == DR_COL_F64 ? sizeof(double) : sizeof(int));
}

static size_t align8(size_t x) { return (x + 7u) & ~(size_t)7u; }

void dr_schema_finish(dr_schema *s) {
  DR_ASSERT(s);
  size_t pos = 0;
  for (int i = 0; i < s->ncols; i++) {
    s->cols[i].offset = align8(pos);
    pos = s->cols[i].offset + dr_col_width(&s->cols[i]);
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

int dr_schema_has_index(const dr_schema *s) {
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
int dr_rows_sort_dedupe_changed(const dr_schema *s, void *rows, size_t *nrows, int *changed) {
  DR_ASSERT(s && nrows && dr_schema_has_index(s) && s->row_size > 0);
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
  return dr_rows_sort_dedupe_changed(s, rows, nrows, &changed) == 0 ? DR_OK : DR_FAIL;
}

/* stored reads leave conversion junk in padding; zero it so rows compare with memcmp */
void dr_schema_zero_padding(const dr_schema *s, void *rows, size_t n) {
  for (size_t r = 0; r < n; r++) {
    char *row = (char *)rows + r * s->row_size;
    size_t pos = 0;
    for (int i = 0; i < s->ncols; i++) {
      memset(row + pos, 0, s->cols[i].offset - pos);
      pos = s->cols[i].offset + dr_col_width(&s->cols[i]);
    }
    memset(row + pos, 0, s->row_size - pos);
  }
}
