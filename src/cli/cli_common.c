/* cli_common.c: argument helpers shared by the droprig commands. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <droprig/model.h>

#include "cli.h"
#include "sweep.h"

int dr_cli_exit(int rc) {
  switch (rc) {
    case DR_OK: return 0;
    case DR_FAIL: return 1;
    case DR_BAD_INPUT: return 2;
    case DR_INTERRUPTED: return 130;
    case DR_TERMINATED: return 143;
    default: return 1;
  }
}

int dr_cli_parse_count(const char *cmd, const char *opt, const char *v, unsigned long long lo,
                       unsigned long long hi, unsigned long long *out) {
  char *end;
  errno = 0;
  unsigned long long x = v ? strtoull(v, &end, 10) : 0;
  if (!v || end == v || *end || errno || v[0] == '-' || x < lo || x > hi) {
    fprintf(stderr, "droprig %s: option '%s': value '%s' is not an integer in [%llu, %llu]\n", cmd, opt, v ? v : "",
            lo, hi);
    return -1;
  }
  *out = x;
  return 0;
}

int dr_cli_parse_u64(const char *cmd, const char *opt, const char *v, unsigned long long *out) {
  if (!v) return -1;
  char *end;
  errno = 0;
  unsigned long long x = strtoull(v, &end, 10);
  if (end == v || *end || errno || v[0] == '-') {
    fprintf(stderr, "droprig %s: option '%s': value '%s' is not a non-negative integer\n", cmd, opt, v);
    return -1;
  }
  *out = x;
  return 0;
}

int dr_cli_is_help(const char *a) { return !strcmp(a, "-h") || !strcmp(a, "--help"); }

#ifndef DR_INSTALL_DATADIR
#define DR_INSTALL_DATADIR "/usr/local/share/droprig"
#endif

const char *dr_cli_find_config(const char *name) {
  static char found[4][4096]; /* a command takes at most a few -c */
  static int nfound;
  if (!name || !name[0] || name[0] == '/' || access(name, F_OK) == 0) return name;
  char cand[2][3960];
  int nc = 0;
  char exe[4096];
  ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (k > 0) { /* BIN/../share/droprig/config: the tree `cmake --install --prefix P` made */
    exe[k] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash) {
      *slash = '\0';
      snprintf(cand[nc++], sizeof cand[0], "%.3000s/../share/droprig/config/%.900s", exe, name);
    }
  }
  snprintf(cand[nc++], sizeof cand[0], "%.3000s/config/%.900s", DR_INSTALL_DATADIR, name);
  for (int i = 0; i < nc; i++)
    if (access(cand[i], F_OK) == 0) {
      char *slot = found[nfound++ % 4];
      snprintf(slot, sizeof found[0], "%.4000s", cand[i]);
      return slot;
    }
  return name; /* not found anywhere: the loader's message names it as given */
}

int dr_cli_refuse_campaign_file(const char *cmd, const char *path) {
  if (!path || !dr_cli_is_campaign_file(path)) return DR_EXIT_OK;
  if (dr_study_is_study_file(path))
    fprintf(stderr, "droprig %s: %s is a study file (design:, campaign:, dispersions:), not a scenario; run it with "
            "`droprig sweep -c %s -o OUT.h5`\n", cmd, path, path);
  else if (!strcmp(cmd, "trial"))
    fprintf(stderr, "droprig %s: %s is a campaign file (campaign:, dispersions:), not a scenario; run it with "
            "`droprig campaign -c %s -o OUT.h5`, or one of its trials with `droprig trial -c %s --index I`\n", cmd,
            path, path, path);
  else if (!strcmp(cmd, "render"))
    fprintf(stderr, "droprig %s: %s is a campaign file (campaign:, dispersions:), not a scenario; run it with "
            "`droprig campaign -c %s -o OUT.h5`, then render one of its trials with `droprig render OUT.h5 --trial I "
            "-o DIR`\n", cmd, path, path);
  else
    fprintf(stderr, "droprig %s: %s is a campaign file (campaign:, dispersions:), not a scenario; "
            "`droprig config -c %s` validates it and prints its resolved scenario\n", cmd, path, path);
  return DR_EXIT_USAGE;
}

int dr_cli_load_spec(const dr_cli_scenario *sc, dr_spec *spec) {
  char err[1024];
  if (dr_config_load_spec(sc->config, sc->sets, sc->nsets, spec, err, sizeof err) != 0) {
    fprintf(stderr, "droprig: %s\n", err);
    return DR_EXIT_USAGE;
  }
  return DR_EXIT_OK;
}

int dr_cli_load_trial_spec(const dr_cli_scenario *sc, dr_spec *spec) {
  char err[1024];
  if (dr_config_load_trial_spec(sc->config, sc->sets, sc->nsets, spec, err, sizeof err) != 0) {
    fprintf(stderr, "droprig: %s\n", err);
    return DR_EXIT_USAGE;
  }
  return DR_EXIT_OK;
}

dr_rc dr_cli_write_atomic(const char *path, const char *data, size_t n, char *err, size_t errlen) {
  char tmp[4096];
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
    return DR_FAIL;
  }
  struct sigaction ign, old; /* a file-size limit: EFBIG, reported, instead of a kill */
  memset(&ign, 0, sizeof ign);
  ign.sa_handler = SIG_IGN;
  sigaction(SIGXFSZ, &ign, &old);
  size_t w = fwrite(data, 1, n, f);
  int e = w == n && fflush(f) == 0 && fsync(fileno(f)) == 0 ? 0 : errno;
  if (fclose(f) != 0 && !e) e = errno;
  sigaction(SIGXFSZ, &old, NULL);
  if (e || w != n) {
    remove(tmp);
    snprintf(err, errlen, "%s: write failed: %s", path, strerror(e ? e : EIO));
    return DR_FAIL;
  }
  if (rename(tmp, path) != 0) {
    remove(tmp);
    snprintf(err, errlen, "%s: cannot rename into place: %s", path, strerror(errno));
    return DR_FAIL;
  }
  return DR_OK;
}

int dr_cli_load_model(const dr_cli_scenario *sc, const char *cmd, int runnable, dr_model **out) {
  *out = NULL;
  dr_spec spec;
  int rc = runnable ? dr_cli_load_trial_spec(sc, &spec) : dr_cli_load_spec(sc, &spec);
  if (rc) return rc;
  char err[1024];
  dr_model *m = malloc(sizeof *m);
  if (!m) {
    fprintf(stderr, "droprig %s: out of memory\n", cmd);
    return DR_EXIT_FAIL;
  }
  if (dr_model_build(&spec, m, err, sizeof err) != 0) {
    fprintf(stderr, "droprig %s: %s: %s\n", cmd, sc->config ? sc->config : "(defaults)", err);
    free(m);
    return DR_EXIT_USAGE;
  }
  *out = m;
  return DR_EXIT_OK;
}
