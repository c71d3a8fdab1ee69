/* test_golden.c: results against a committed golden table (issue 28), the oracle for the
 * physics now that droprig reaches Bullet only through its public API: no second physics path
 * to compare bits with. The nine kinds of trial of trial_kinds.h (every path of the contact
 * phase), each at trial indices 0 and 1 of seed 7, run in new worlds; every field of the result
 * (dr_result_fields: impact, tilt, loads per class, energy, steps, ...) must match
 * tests/golden/trial_kinds.csv:
 *   |value - golden| <= 1e-6 * max(|value|, |golden|) + 1e-9   (NaN matches NaN only)
 * i.e. the same to six significant digits: far below any physical tolerance, yet what a change
 * of rounding in a chaotic impact (a different pair order, another solver order) moves, so a
 * change of the physics, or of how Bullet is driven, fails here and the table is regenerated
 * on purpose, with the reason in the commit:
 *   build/tests/test_golden --write tests/golden/trial_kinds.csv
 * The table is written with %.17g (every double exactly). The test fails, too, when a field of
 * the result list is missing from the table (a new field: regenerate) or a trial is absent. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "trial_kinds.h"
#include "trial_util.h"

#define GOLDEN_RTOL 1e-6
#define GOLDEN_ATOL 1e-9
#define GOLDEN_SEED 7
#define GOLDEN_INDICES 2
#define GOLDEN_ROWS (TK_N * GOLDEN_INDICES)
#define GOLDEN_MAX_COLS 512

typedef struct {
  int ncols;
  char *names[GOLDEN_MAX_COLS];
  double value[GOLDEN_ROWS][GOLDEN_MAX_COLS];
} golden_results;

static char *dup_str(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

/* column names and values of every trial: kind, index, then every component of every field */
static void run_all(golden_results *g) {
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  char name[256];
  g->ncols = 0;
  g->names[g->ncols++] = dup_str("kind");
  g->names[g->ncols++] = dup_str("index");
  for (int i = 0; i < nf; i++)
    for (int c = 0; c < f[i].count; c++) {
      if (f[i].count > 1) snprintf(name, sizeof name, "%s[%d]", f[i].path, c);
      else snprintf(name, sizeof name, "%s", f[i].path);
      ENSURE(g->ncols < GOLDEN_MAX_COLS);
      if (g->ncols < GOLDEN_MAX_COLS) g->names[g->ncols++] = dup_str(name);
    }
  for (int k = 0; k < TK_N; k++) {
    dr_model *m = tu_model(tk_sets[k], tk_nsets(k));
    for (int idx = 0; idx < GOLDEN_INDICES; idx++) {
      dr_result r;
      char err[512];
      ENSURE(dr_trial_run(m, GOLDEN_SEED, (uint64_t)idx, &r, NULL, err, sizeof err) == 0);
      double *row = g->value[k * GOLDEN_INDICES + idx];
      int col = 0;
      row[col++] = k;
      row[col++] = idx;
      for (int i = 0; i < nf; i++)
        for (int c = 0; c < f[i].count && col < GOLDEN_MAX_COLS; c++) row[col++] = dr_result_get(&r, &f[i], c);
    }
    free(m);
  }
}

static void write_table(const golden_results *g, const char *path) {
  FILE *out = fopen(path, "w");
  if (!out) {
    fprintf(stderr, "cannot write %s\n", path);
    exit(2);
  }
  for (int c = 0; c < g->ncols; c++) fprintf(out, "%s%s", c ? "," : "", g->names[c]);
  fputc('\n', out);
  for (int r = 0; r < GOLDEN_ROWS; r++) {
    for (int c = 0; c < g->ncols; c++) fprintf(out, "%s%.17g", c ? "," : "", g->value[r][c]);
    fputc('\n', out);
  }
  fclose(out);
  fprintf(stderr, "wrote %s: %d trials, %d columns\n", path, GOLDEN_ROWS, g->ncols);
}

static int same(double a, double b) {
  if (isnan(a) || isnan(b)) return isnan(a) && isnan(b);
  return fabs(a - b) <= GOLDEN_RTOL * fmax(fabs(a), fabs(b)) + GOLDEN_ATOL;
}

static golden_results now_results, table;

static void results_match_the_golden_table(void) {
  const char *src = getenv("DROPRIG_SOURCE_DIR");
  char path[1024];
  snprintf(path, sizeof path, "%s/tests/golden/trial_kinds.csv", src ? src : "..");
  FILE *in = fopen(path, "r");
  ENSURE(in != NULL);
  if (!in) return;
  static char line[1 << 16];
  /* the header: the table's columns, matched to ours by name */
  ENSURE(fgets(line, sizeof line, in) != NULL);
  line[strcspn(line, "\r\n")] = 0;
  table.ncols = 0;
  for (char *tok = strtok(line, ","); tok && table.ncols < GOLDEN_MAX_COLS; tok = strtok(NULL, ","))
    table.names[table.ncols++] = dup_str(tok);
  int rows = 0;
  while (rows < GOLDEN_ROWS && fgets(line, sizeof line, in)) {
    char *p = line;
    for (int c = 0; c < table.ncols; c++) {
      table.value[rows][c] = strtod(p, &p);
      if (*p == ',') p++;
    }
    rows++;
  }
  fclose(in);
  ENSURE(rows == GOLDEN_ROWS);
  int col_of[GOLDEN_MAX_COLS];
  for (int c = 0; c < now_results.ncols; c++) {
    col_of[c] = -1;
    for (int t = 0; t < table.ncols; t++)
      if (strcmp(now_results.names[c], table.names[t]) == 0) col_of[c] = t;
    if (col_of[c] < 0) fprintf(stderr, "   column %s is not in the table (regenerate it)\n", now_results.names[c]);
    ENSURE(col_of[c] >= 0);
  }
  int bad = 0, compared = 0;
  for (int r = 0; r < rows; r++)
    for (int c = 0; c < now_results.ncols; c++) {
      if (col_of[c] < 0) continue;
      double a = now_results.value[r][c], b = table.value[r][col_of[c]];
      compared++;
      if (!same(a, b)) {
        if (bad < 12)
          fprintf(stderr, "   kind %d index %d: %s = %.9g, golden %.9g\n", r / GOLDEN_INDICES, r % GOLDEN_INDICES,
                  now_results.names[c], a, b);
        bad++;
      }
    }
  fprintf(stderr, "   %d trials, %d values compared, %d outside the golden tolerance\n", rows, compared, bad);
  ENSURE(compared > GOLDEN_ROWS * 50 && bad == 0);
}

/* the comparison itself can fail: a result moved by one part in 1e5 is caught */
static void the_tolerance_catches_a_change(void) {
  ENSURE(same(1.0, 1.0 + 5e-7) && !same(1.0, 1.0 + 1e-5) && !same(0.0, 1e-6) && same(NAN, NAN) && !same(NAN, 0.0));
}

int main(int argc, char **argv) {
  run_all(&now_results);
  if (argc == 3 && strcmp(argv[1], "--write") == 0) {
    write_table(&now_results, argv[2]);
    return 0;
  }
  RUN_TEST(results_match_the_golden_table);
  RUN_TEST(the_tolerance_catches_a_change);
  return TEST_SUMMARY();
}
