/* dr_test.h: a minimal plain-C test harness (ENSURE / RUN_TEST), one executable per
 * test file, registered with ctest. ENSURE records a failure and continues; the
 * executable exits non-zero when any check failed. */
#ifndef DR_TEST_H
#define DR_TEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int dr_test_failures = 0;
static int dr_test_checks = 0;
static int dr_test_passed = 0;
static int dr_test_failed = 0;

#define ENSURE(cond)                                                                   \
  do {                                                                                 \
    dr_test_checks++;                                                                  \
    if (!(cond)) {                                                                     \
      dr_test_failures++;                                                              \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);         \
    }                                                                                  \
  } while (0)

/* |a - b| <= tol, printing both values on failure */
#define ENSURE_NEAR(a, b, tol)                                                         \
  do {                                                                                 \
    double ea_ = (double)(a), eb_ = (double)(b), et_ = (double)(tol);                  \
    dr_test_checks++;                                                                  \
    if (!(fabs(ea_ - eb_) <= et_)) {                                                   \
      dr_test_failures++;                                                              \
      fprintf(stderr, "%s:%d: %s = %.9g, expected %s = %.9g within %.3g\n", __FILE__,  \
              __LINE__, #a, ea_, #b, eb_, et_);                                        \
    }                                                                                  \
  } while (0)

#define RUN_TEST(fn)                                                                   \
  do {                                                                                 \
    int before_ = dr_test_failures;                                                    \
    fprintf(stderr, "-- %s\n", #fn);                                                   \
    fn();                                                                              \
    if (dr_test_failures == before_) dr_test_passed++; else dr_test_failed++;          \
  } while (0)

#define TEST_SUMMARY()                                                                 \
  (fprintf(stderr, "%d passed, %d failed (%d checks)\n", dr_test_passed,               \
           dr_test_failed, dr_test_checks),                                            \
   dr_test_failed ? EXIT_FAILURE : EXIT_SUCCESS)

/* the whole file at path, NUL-terminated (free it); NULL when it does not open or reads
 * short. len (may be NULL) receives its size in bytes, 0 with NULL. */
static inline char *dr_test_slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (len) *len = 0;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
  if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
    free(s);
    s = NULL;
  }
  fclose(f);
  if (s) s[n] = '\0';
  if (len && s) *len = (size_t)n;
  return s;
}

#endif
