/* test_contrast.c: Table 3's campaign with the full and the reduced model (10 draws each,
 * same seed), `droprig contrast` and the reduced-model label of `droprig report`.
 * Physics checked on the campaign rows: with the stage centred eq. 15 has no torque, so
 * every device-off trial of the reduced model hits the ground at its release tilt; the full
 * model's drag moves the attitude. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "report_reduced.h"

static const char *env(const char *k, const char *d) {
  const char *v = getenv(k);
  return v ? v : d;
}

static int sh(const char *fmt, const char *a, const char *b, const char *c) {
  char cmd[4096];
  snprintf(cmd, sizeof cmd, fmt, a, b, c);
  int rc = system(cmd);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static const char *bin, *src;

static void campaigns_contrast_and_label(void) {
  ENSURE(sh("rm -rf ct_full.h5 ct_red.h5 ct_rep ct_out.md%s%s%s", "", "", "") == 0);
  ENSURE(sh("%s campaign -c %s/config/paper-table3.yaml -o ct_full.h5 --trials 10 --threads 2 --quiet%s", bin, src, "") == 0);
  ENSURE(sh("%s campaign -c %s/config/paper-table3-reduced.yaml -o ct_red.h5 --trials 10 --threads 2 --quiet%s", bin, src,
            "") == 0);
  /* the rows: reduced, device off: tilt at impact = release tilt = max tilt */
  dr_rcampaign c[2];
  char err[1024];
  const char *paths[2] = {"ct_full.h5", "ct_red.h5"};
  for (int k = 0; k < 2; k++) {
    ENSURE(dr_rcampaign_read(paths[k], &c[k], err, sizeof err) == DR_REPORT_OK);
    ENSURE(dr_rcampaign_derive(&c[k]) == 0);
  }
  ENSURE(!dr_rcampaign_is_reduced(&c[0]));
  ENSURE(dr_rcampaign_is_reduced(&c[1]));
  double worst_red = 0, least_full = INFINITY;
  size_t n_off = 0;
  for (size_t i = 0; i < c[1].tr.n; i++) {
    if (c[1].grp[i] != 0) continue;
    n_off++;
    worst_red = fmax(worst_red, fabs(c[1].tr.c[DR_RC_TILT][i] - c[1].tr.c[DR_RC_MAX_TILT][i]));
  }
  for (size_t i = 0; i < c[0].tr.n; i++)
    if (c[0].grp[i] == 0)
      least_full = fmin(least_full, fabs(c[0].tr.c[DR_RC_TILT][i] - c[0].tr.c[DR_RC_MAX_TILT][i]));
  fprintf(stderr, "   device off, |tilt at impact - max tilt|: reduced worst %.2e deg over %zu trials; full least %.3f deg\n",
          worst_red, n_off, least_full);
  ENSURE(n_off == 10);
  ENSURE(worst_red < 1e-9);
  ENSURE(least_full > 0.5);
  for (int k = 0; k < 2; k++) dr_rcampaign_free(&c[k]);

  /* the contrast, either order; the same model twice is bad input */
  ENSURE(sh("%s contrast ct_red.h5 ct_full.h5 -o ct_out.md%s%s", bin, "", "") == 0);
  char *md = dr_test_slurp("ct_out.md", NULL);
  ENSURE(md != NULL);
  if (md) {
    ENSURE(strstr(md, "| paper_reduced (eqs. 15-16) | device off") != NULL);
    ENSURE(strstr(md, "| full (Bullet, drag) | device on") != NULL);
    ENSURE(strstr(md, "m_s g y_s") != NULL);
    ENSURE(strstr(md, "Reduced model: `ct_red.h5`") != NULL);
  }
  free(md);
  ENSURE(sh("%s contrast ct_full.h5 ct_red.h5 -o ct_out.md 2>/dev/null%s%s", bin, "", "") == 2); /* exists */
  ENSURE(sh("%s contrast ct_full.h5 ct_full.h5 2>/dev/null >/dev/null%s%s", bin, "", "") == 2);
  ENSURE(sh("%s contrast ct_full.h5 no_such.h5 2>/dev/null >/dev/null%s%s", bin, "", "") == 2);

  /* the report of a reduced campaign says so right after its title; a full one does not */
  ENSURE(sh("%s report ct_red.h5 -o ct_rep --format md --no-render >/dev/null%s%s", bin, "", "") == 0);
  char *rep = dr_test_slurp("ct_rep/report.md", NULL);
  ENSURE(rep != NULL);
  if (rep) {
    const char *note = strstr(rep, "Model: paper_reduced.");
    const char *sec = strstr(rep, "\n## ");
    ENSURE(note != NULL && sec != NULL && note < sec);
  }
  free(rep);
  ENSURE(sh("%s report ct_full.h5 -o ct_rep --format md --no-render --force >/dev/null%s%s", bin, "", "") == 0);
  rep = dr_test_slurp("ct_rep/report.md", NULL);
  ENSURE(rep && !strstr(rep, "Model: paper_reduced."));
  free(rep);
}

int main(void) {
  /* sanitizer builds: `droprig report` children keep fontconfig's caches until exit, which
   * LeakSanitizer would turn into a failure (as in test_report); this process stays checked */
  const char *asan = getenv("ASAN_OPTIONS");
  char opts[1024];
  snprintf(opts, sizeof opts, "%s%sdetect_leaks=0", asan ? asan : "", asan && asan[0] ? ":" : "");
  setenv("ASAN_OPTIONS", opts, 1);
  bin = env("DROPRIG_BIN", "droprig");
  src = env("DROPRIG_SOURCE_DIR", "..");
  RUN_TEST(campaigns_contrast_and_label);
  return TEST_SUMMARY();
}
