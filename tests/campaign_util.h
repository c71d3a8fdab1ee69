/* campaign_util.h: helpers for the campaign tests: run the droprig binary (DROPRIG_BIN)
 * as a child process (the tests' one fork/exec: cu_spawn_argv, also under strace and with a
 * file-size limit), the test's temporary directory (cu_setup / cu_teardown), small files,
 * /trials comparison. */
#ifndef DR_CAMPAIGN_UTIL_H
#define DR_CAMPAIGN_UTIL_H
#define _POSIX_C_SOURCE 200809L
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "h5log.h"

#define CU_MAX_ARGS 32

/* 1 in an AddressSanitizer build (gcc or clang), where shadow memory and quarantine make a
 * child's peak RSS meaningless; 0 otherwise. A value, not only #ifdef, so that the tests it
 * skips still compile. */
#if defined(__SANITIZE_ADDRESS__)
#define CU_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CU_SANITIZED 1
#endif
#endif
#ifndef CU_SANITIZED
#define CU_SANITIZED 0
#endif

static inline const char *cu_bin(void) {
  const char *b = getenv("DROPRIG_BIN");
  if (!b || !b[0]) {
    fprintf(stderr, "DROPRIG_BIN is not set (run the test through ctest)\n");
    exit(3);
  }
  return b;
}

static inline double cu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* in a child before exec (or a test main whose children fontconfig's caches outlive):
 * LeakSanitizer off. It cannot run under ptrace (strace) and would turn the caches kept
 * until exit into a non-zero exit status of a sanitizer build. */
static inline void cu_no_leak_check(void) {
  const char *asan = getenv("ASAN_OPTIONS");
  char opts[1024];
  snprintf(opts, sizeof opts, "%s%sdetect_leaks=0", asan ? asan : "", asan && asan[0] ? ":" : "");
  setenv("ASAN_OPTIONS", opts, 1);
}

/* how a child runs (cu_spawn_argv); NULL: as the test itself */
typedef struct cu_child {
  long fsize_limit;  /* > 0: RLIMIT_FSIZE in bytes, SIGXFSZ ignored (writes past it fail with EFBIG) */
  int no_leak_check; /* cu_no_leak_check() in the child */
} cu_child;

/* the tests' one fork / dup2 / exec: starts argv[0] with argv (NULL-terminated), stdout and
 * stderr into log; returns the pid (cu_wait) */
static inline pid_t cu_spawn_argv(const char *log, const char *const *argv, const cu_child *opt) {
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) {
    int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    if (opt && opt->fsize_limit > 0) {
      struct rlimit rl = {(rlim_t)opt->fsize_limit, (rlim_t)opt->fsize_limit};
      setrlimit(RLIMIT_FSIZE, &rl);
      signal(SIGXFSZ, SIG_IGN); /* inherited */
    }
    if (opt && opt->no_leak_check) cu_no_leak_check();
    execv(argv[0], (char *const *)argv);
    _exit(127);
  }
  return pid;
}

/* starts `droprig ARGS...` (NULL-terminated) with stdout+stderr into log, as opt says;
 * returns the pid */
static inline pid_t cu_spawn_opt(const char *log, const char *const *args, const cu_child *opt) {
  const char *argv[CU_MAX_ARGS + 2];
  int n = 0;
  argv[n++] = cu_bin();
  for (; args[n - 1] && n < CU_MAX_ARGS; n++) argv[n] = args[n - 1];
  argv[n] = NULL;
  return cu_spawn_argv(log, argv, opt);
}

static inline pid_t cu_spawnv(const char *log, const char *const *args) { return cu_spawn_opt(log, args, NULL); }

static inline int cu_wait(pid_t pid) {
  int st;
  if (waitpid(pid, &st, 0) < 0) return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* runs `droprig a0 a1 ... NULL`, output into log; returns the exit status */
static inline int cu_run(const char *log, ...) {
  const char *args[CU_MAX_ARGS + 1];
  int n = 0;
  va_list ap;
  va_start(ap, log);
  for (const char *a; n < CU_MAX_ARGS && (a = va_arg(ap, const char *));) args[n++] = a;
  va_end(ap);
  args[n] = NULL;
  return cu_wait(cu_spawnv(log, args));
}

/* runs `droprig ARGS...` with a file-size limit of limit bytes (a full disk); the exit status */
static inline int cu_run_limited(const char *log, long limit, const char *const *args) {
  cu_child opt = {limit, 0};
  return cu_wait(cu_spawn_opt(log, args, &opt));
}

static inline char *cu_read_text(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return calloc(1, 1);
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *b = malloc((size_t)n + 1);
  size_t got = fread(b, 1, (size_t)n, f);
  b[got] = '\0';
  fclose(f);
  return b;
}

static inline void cu_write_text(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  if (!f) {
    perror(path);
    exit(3);
  }
  fputs(text, f);
  fclose(f);
}

/* 1 when the file log (a child's output) contains s; what it holds said otherwise */
static inline int cu_log_has(const char *log, const char *s) {
  char *t = cu_read_text(log);
  int r = strstr(t, s) != NULL;
  if (!r) fprintf(stderr, "  log lacks '%s': %s\n", s, t);
  free(t);
  return r;
}

static inline int cu_exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

/* a fresh directory under the test's working directory */
static inline void cu_tmpdir(char *dir, size_t n, const char *name) {
  snprintf(dir, n, "tmp_%s_XXXXXX", name);
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    exit(3);
  }
}

static inline void cu_path(char *out, size_t n, const char *dir, const char *file) { snprintf(out, n, "%s/%s", dir, file); }

/* removes the files in dir (flat) and dir */
static inline void cu_rmdir(const char *dir) {
  char cmd[1200];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
}

/* a test's scaffolding: dir = a fresh tmp_NAME_XXXXXX, then for each (char out[CU_PATH],
 * const char *file) pair of the NULL-terminated list out = dir/file */
#define CU_PATH 512
static inline void cu_setup(char *dir, size_t n, const char *name, ...) {
  cu_tmpdir(dir, n, name);
  va_list ap;
  va_start(ap, name);
  for (char *out; (out = va_arg(ap, char *));) cu_path(out, CU_PATH, dir, va_arg(ap, const char *));
  va_end(ap);
}

/* the end of a test main: dir removed when rc says every test passed, kept (and said)
 * otherwise; returns rc */
static inline int cu_teardown(const char *dir, int rc) {
  if (rc == EXIT_SUCCESS) cu_rmdir(dir);
  else fprintf(stderr, "files kept in %s\n", dir);
  return rc;
}

typedef struct cu_table {
  dr_schema schema;
  void *rows;
  size_t n;
} cu_table;

static inline int cu_read_trials(const char *path, cu_table *t) {
  char err[1024];
  t->rows = NULL;
  t->n = 0;
  if (dr_h5_read_trials(path, &t->schema, &t->rows, &t->n, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    return -1;
  }
  return 0;
}

/* 1 when both files' /trials have the same schema and identical row bytes */
static inline int cu_same_trials(const char *a, const char *b) {
  cu_table *x = malloc(sizeof *x), *y = malloc(sizeof *y);
  int same = 0;
  if (cu_read_trials(a, x) == 0 && cu_read_trials(b, y) == 0) {
    same = dr_schema_equal(&x->schema, &y->schema) && x->n == y->n && x->n > 0 &&
           memcmp(x->rows, y->rows, x->n * x->schema.row_size) == 0;
    if (!same)
      fprintf(stderr, "/trials of %s (%zu rows) and %s (%zu rows) differ\n", a, x->n, b, y->n);
  }
  free(x->rows);
  free(y->rows);
  free(x);
  free(y);
  return same;
}

/* distinct trial indices in a (possibly unfinished) file; -1 when it does not open */
static inline int cu_distinct_rows(const char *path) {
  cu_table *t = malloc(sizeof *t);
  int n = -1;
  if (cu_read_trials(path, t) == 0) {
    dr_rows_sort_dedupe(&t->schema, t->rows, &t->n);
    n = (int)t->n;
  }
  free(t->rows);
  free(t);
  return n;
}

#endif
