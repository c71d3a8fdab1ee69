/* strace_util.h: running `droprig ARGS` under strace with fault injection, for the crash
 * tests: a signal delivered on entry to the N-th call of one system call
 * (`-e inject=CALL:signal=SIG:when=N`), or a plain trace of the calls. */
#ifndef DR_STRACE_UTIL_H
#define DR_STRACE_UTIL_H
#include "campaign_util.h"

static char su_strace[512];
static const cu_child su_child = {0, 1}; /* LeakSanitizer cannot run under ptrace */

/* 1 when strace is installed (scripts/deps.sh installs it) */
static inline int su_find(void) {
  const char *cands[] = {"/usr/bin/strace", "/bin/strace", "/usr/local/bin/strace"};
  for (int i = 0; i < 3; i++)
    if (access(cands[i], X_OK) == 0) {
      snprintf(su_strace, sizeof su_strace, "%s", cands[i]);
      return 1;
    }
  return 0;
}

/* strace -f -qq -o TRACE [-P PATH] -e trace=TRACED [-e inject=CALL:signal=SIG:when=N] droprig ARGS...
 * (args NULL-terminated); output of droprig into log. call NULL: trace only. Returns
 * droprig's exit status (128 + signal when killed: strace passes a fatal signal on). */
static inline int su_run_path(const char *log, const char *trace_out, const char *only_path, const char *traced,
                              const char *call, const char *sig, int when, const char *const *args) {
  char inject[160], trace[256];
  snprintf(trace, sizeof trace, "trace=%s", traced);
  snprintf(inject, sizeof inject, "inject=%s:signal=%s:when=%d", call ? call : "", sig ? sig : "KILL", when);
  const char *argv[48];
  int n = 0;
  argv[n++] = su_strace;
  argv[n++] = "-f";
  argv[n++] = "-qq";
  argv[n++] = "-o";
  argv[n++] = trace_out ? trace_out : "/dev/null";
  if (only_path) { /* only calls on this path count (and get the injection) */
    argv[n++] = "-P";
    argv[n++] = only_path;
  }
  argv[n++] = "-e";
  argv[n++] = trace;
  if (call) {
    argv[n++] = "-e";
    argv[n++] = inject;
  }
  argv[n++] = cu_bin();
  for (int i = 0; args[i] && n < 46; i++) argv[n++] = args[i];
  argv[n] = NULL;
  return cu_wait(cu_spawn_argv(log, argv, &su_child));
}

static inline int su_run(const char *log, const char *trace_out, const char *traced, const char *call, const char *sig,
                         int when, const char *const *args) {
  return su_run_path(log, trace_out, NULL, traced, call, sig, when, args);
}

/* occurrences of " CALL(" in a trace file */
static inline int su_count(const char *trace, const char *call) {
  char *t = cu_read_text(trace);
  char pat[64];
  snprintf(pat, sizeof pat, " %s(", call);
  int n = 0;
  for (const char *p = t; (p = strstr(p, pat)); p++) n++;
  free(t);
  return n;
}

#endif
