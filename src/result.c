/* result.c: the generated table of result fields and the nested JSON writer. */
#include "result.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "json.h"

const char *const dr_status_names[4] = {"ok", "nan", "no_contact", "error"};
const char *const dr_orient_names[4] = {"none", "upright", "side", "inverted"};
#define DR_CLASS_NAME_(pass, ID, nm, drag, r, g, b, label) #nm,
const char *const dr_contact_part_names[DR_NCLASS + 1] = {DR_PART_CLASSES(DR_CLASS_NAME_, 0) "none"};
#undef DR_CLASS_NAME_

#define F_D(n, p, u, doc) {p, DR_RES_D, 1, offsetof(dr_result, n), NULL, 0, u, doc},
#define F_I(n, p, u, doc) {p, DR_RES_I, 1, offsetof(dr_result, n), NULL, 0, u, doc},
#define F_N(n, p, nm, cnt, doc) {p, DR_RES_N, 1, offsetof(dr_result, n), nm, cnt, "-", doc},
#define F_A(n, p, cnt, u, doc) {p, DR_RES_A, cnt, offsetof(dr_result, n), NULL, 0, u, doc},
static const dr_result_field fields[] = {DR_RESULT_FIELDS(F_D, F_I, F_N, F_A)};
#define NFIELDS ((int)(sizeof fields / sizeof fields[0]))

const dr_result_field *dr_result_fields(int *n) {
  *n = NFIELDS;
  return fields;
}

void dr_result_init(dr_result *r) {
  memset(r, 0, sizeof *r);
  for (int i = 0; i < NFIELDS; i++)
    if (fields[i].kind == DR_RES_D || fields[i].kind == DR_RES_A)
      for (int c = 0; c < fields[i].count; c++) dr_result_set(r, &fields[i], c, NAN);
}

double dr_result_get(const dr_result *r, const dr_result_field *f, int c) {
  const char *b = (const char *)r + f->offset;
  if (f->kind == DR_RES_D || f->kind == DR_RES_A) return ((const double *)b)[c];
  return *(const int *)b;
}

void dr_result_set(dr_result *r, const dr_result_field *f, int c, double v) {
  char *b = (char *)r + f->offset;
  if (f->kind == DR_RES_D || f->kind == DR_RES_A) ((double *)b)[c] = v;
  else *(int *)b = (int)v;
}

static void put_value(const dr_result *r, const dr_result_field *fd, dr_json *j) {
  if (fd->kind == DR_RES_N) {
    int v = (int)dr_result_get(r, fd, 0);
    dr_json_string(j, (v >= 0 && v < fd->nnames) ? fd->names[v] : "?");
  } else if (fd->kind == DR_RES_I) {
    dr_json_int(j, (int)dr_result_get(r, fd, 0));
  } else if (fd->kind == DR_RES_D) {
    dr_json_number(j, dr_result_get(r, fd, 0));
  } else if (fd->count == 9) { /* 3x3 as rows */
    dr_json_array(j);
    for (int rr = 0; rr < 3; rr++) {
      dr_json_array(j);
      for (int c = 0; c < 3; c++) dr_json_number(j, dr_result_get(r, fd, rr * 3 + c));
      dr_json_end_array(j);
    }
    dr_json_end_array(j);
  } else {
    dr_json_array(j);
    for (int c = 0; c < fd->count; c++) dr_json_number(j, dr_result_get(r, fd, c));
    dr_json_end_array(j);
  }
}

/* the members of the object whose paths start with prefix[0..plen) (plen 0: the root), in
 * the order of their first field in the table. A nested object is written once, with every
 * field of its prefix wherever the field sits in DR_RESULT_FIELDS (the table's order is the
 * HDF5 column order, so fields of one object need not be adjacent). Writes at most one member
 * per field: the table is ~100 rows, so the quadratic scan is cheap. */
static void write_object(const dr_result *r, dr_json *j, const char *prefix, size_t plen) {
  for (int i = 0; i < NFIELDS; i++) {
    const char *p = fields[i].path;
    if (strncmp(p, prefix, plen) != 0) continue;
    const char *rest = p + plen;
    size_t len = strcspn(rest, ".");
    if (rest[len]) { /* inside an object: written at the first field of its prefix */
      int seen = 0;
      for (int k = 0; k < i && !seen; k++)
        seen = strncmp(fields[k].path, p, plen + len + 1) == 0;
      if (seen) continue;
    }
    dr_json_key_n(j, rest, len);
    if (rest[len]) {
      dr_json_object(j);
      write_object(r, j, p, plen + len + 1);
      dr_json_end_object(j);
    } else {
      put_value(r, &fields[i], j);
    }
  }
}

void dr_result_write_json_members(const dr_result *r, dr_json *j) { write_object(r, j, "", 0); }

void dr_result_write_json(const dr_result *r, FILE *f, const char *extra_json) {
  dr_json j;
  dr_json_init(&j, f);
  dr_json_object(&j);
  write_object(r, &j, "", 0);
  dr_json_members(&j, extra_json);
  dr_json_end_object(&j);
  fputc('\n', f);
}
