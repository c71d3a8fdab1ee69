/* schema.h: the run-time description of one packed /trials row (columns with names, types,
 * element counts, units and docs; offsets and row size), the accessors of a packed row
 * buffer, and sorting rows by trial index. No HDF5 here: campaign, summary, sweep and the
 * report build and read rows through it; h5log.h maps it onto HDF5 compound types. */
#ifndef DR_SCHEMA_H
#define DR_SCHEMA_H
#include <stddef.h>

#include "dr_rc.h"

#define DR_SCHEMA_MAX_COLS 256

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

/* the same; *changed = 1 when the kept rows differ from the input (order or count). 0, or
 * -1 when out of memory (rows untouched) */
int dr_rows_sort_dedupe_changed(const dr_schema *s, void *rows, size_t *nrows, int *changed);

/* 1 when column 0 is `index` (I32 scalar) */
int dr_schema_has_index(const dr_schema *s);
/* bytes of column c's data in a packed row */
size_t dr_col_width(const dr_col *c);
/* zeroes the padding bytes of n packed rows (stored reads leave conversion junk there), so
 * rows compare with memcmp */
void dr_schema_zero_padding(const dr_schema *s, void *rows, size_t n);

#endif
