/* report_sec_flight.c: flight after the failure, for thrust scenarios (flight.enabled: a
 * hover or climb under the flight controller until failure.time; motor_out, fade, all_cut).
 * Per device group: trials recovered (the tilt back below flight.recovery_tilt for good,
 * flight_recovery_time finite) and recovered within T for a few T, with Wilson 95 %
 * intervals; the recovery time, the largest tilt after the failure, the rotor and stage
 * energy over the time after it (median, p95, max). Files without the flight columns or
 * with flight.enabled false get nothing. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

static const double recover_within[] = {0.5, 1.0, 2.0}; /* s */
#define N_WITHIN (int)(sizeof recover_within / sizeof recover_within[0])

/* trials of group g recovered within t seconds (t = INFINITY: at all) over its ok trials */
static void recovered(const dr_rcampaign *c, int g, double t, long *k, long *n) {
  *k = *n = 0;
  const double *rt = c->tr.c[DR_RC_FLIGHT_RECOVERY];
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0 || (c->grouped && c->grp[i] != g)) continue;
    (*n)++;
    *k += isfinite(rt[i]) && rt[i] <= t;
  }
}

static void stat_row(dr_doc *d, const dr_rcampaign *c, double *buf, int rc, const char *what, int g) {
  char b[3][48];
  size_t n = dr_rgather(c, rc, c->grouped ? g : -1, buf);
  dr_rstat s = dr_rstat_of(buf, n);
  dr_doc_cell(d, "%s", what);
  dr_doc_cell(d, "%s", c->glabel[g]);
  dr_doc_cell(d, "%zu", n);
  dr_doc_cell(d, "%s", dr_fmt_g(b[0], sizeof b[0], s.p50));
  dr_doc_cell(d, "%s", dr_fmt_g(b[1], sizeof b[1], s.p95));
  dr_doc_cell(d, "%s", dr_fmt_g(b[2], sizeof b[2], s.max));
}

void dr_rsec_flight(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf) {
  if (!c->flight || !c->tr.c[DR_RC_FLIGHT_RECOVERY] || !c->tr.c[DR_RC_FLIGHT_MAX_TILT]) return;
  dr_doc_heading(d, 2, "Flight after the failure");
  char mode[32] = "", ft[32] = "", mot[32] = "", rt[32] = "", dd[32] = "";
  dr_rconfig_str(c->config_resolved, "failure.mode", mode, sizeof mode);
  dr_rconfig_str(c->config_resolved, "failure.time", ft, sizeof ft);
  dr_rconfig_str(c->config_resolved, "failure.motors", mot, sizeof mot);
  dr_rconfig_str(c->config_resolved, "flight.recovery_tilt", rt, sizeof rt);
  dr_rconfig_str(c->config_resolved, "flight.detect_delay", dd, sizeof dd);
  int disp_time = c->campaign_resolved && strstr(c->campaign_resolved, "\ndispersions.failure.time:");
  int disp_mot = c->campaign_resolved && strstr(c->campaign_resolved, "\ndispersions.failure.motors:");
  char ftxt[48];
  snprintf(ftxt, sizeof ftxt, "%s%s", disp_time ? "dispersed" : ft, disp_time ? "" : " s");
  dr_doc_para(d, "The vehicle flies under the flight controller (`flight.enabled: true`) until the failure "
              "(`failure.mode: %s`%s%s, `failure.time` %s); the controller learns of it `flight.detect_delay` "
              "(%s s) later. Recovered: after the failure the tilt came back below `flight.recovery_tilt` "
              "(%s deg) and stayed there until first contact or the end of the run (`flight_recovery_time`, "
              "measured from the failure; not recovered: NaN). Energies are counted from the failure to first "
              "contact or the end (`flight_time_after_failure`).",
              mode[0] ? mode : "?", !strcmp(mode, "motor_out") ? ", `failure.motors` " : "",
              !strcmp(mode, "motor_out") ? (disp_mot ? "dispersed" : mot) : "", ftxt, dd[0] ? dd : "?",
              rt[0] ? rt : "?");
  int ng = c->grouped ? 2 : 1;
  /* recovery rates */
  const char *hdr[3 + N_WITHIN] = {"group", "n", "recovered (Wilson 95 %)"};
  char hb[N_WITHIN][48];
  for (int k = 0; k < N_WITHIN; k++) {
    snprintf(hb[k], sizeof hb[k], "within %g s (Wilson 95 %%)", recover_within[k]);
    hdr[3 + k] = hb[k];
  }
  dr_doc_table(d, 3 + N_WITHIN, hdr, "lrrrrr");
  char b[96];
  for (int g = 0; g < ng; g++) {
    long k, n;
    recovered(c, g, INFINITY, &k, &n);
    if (n == 0) continue;
    double lo, hi;
    dr_doc_cell(d, "%s", c->glabel[g]);
    dr_doc_cell(d, "%ld", n);
    dr_wilson_interval((int)k, (int)n, Z95, &lo, &hi);
    dr_doc_cell(d, "%ld: %s", k, dr_rsec_pct_ci(b, sizeof b, k, n, lo, hi));
    for (int w = 0; w < N_WITHIN; w++) {
      recovered(c, g, recover_within[w], &k, &n);
      dr_wilson_interval((int)k, (int)n, Z95, &lo, &hi);
      dr_doc_cell(d, "%ld: %s", k, dr_rsec_pct_ci(b, sizeof b, k, n, lo, hi));
    }
  }
  /* distributions */
  const char *sh[6] = {"quantity", "group", "n", "median", "p95", "max"};
  dr_doc_table(d, 6, sh, "llrrrr");
  for (int g = 0; g < ng; g++) {
    stat_row(d, c, buf, DR_RC_FLIGHT_RECOVERY, "recovery time (s), recovered trials", g);
    stat_row(d, c, buf, DR_RC_FLIGHT_MAX_TILT, "largest tilt after the failure (deg)", g);
    if (c->tr.c[DR_RC_FLIGHT_ROTOR_E]) stat_row(d, c, buf, DR_RC_FLIGHT_ROTOR_E, "rotor energy (J)", g);
    if (c->tr.c[DR_RC_FLIGHT_STAGE_E]) stat_row(d, c, buf, DR_RC_FLIGHT_STAGE_E, "stage energy (J)", g);
    if (c->tr.c[DR_RC_FLIGHT_TIME]) stat_row(d, c, buf, DR_RC_FLIGHT_TIME, "time after the failure (s)", g);
  }
  dr_rsec_figure(d,
                 dr_fig_hist(c, o, "flight_max_tilt.png", DR_RC_FLIGHT_MAX_TILT, "Largest tilt after the failure",
                             "tilt (deg)", 0.0, NAN),
                 "flight_max_tilt.png", "Largest tilt from the failure to first contact or the end, device off vs on.",
                 "No finite `flight_max_tilt_after_failure` in this file.");
}

void dr_rsec_flight_summary(dr_doc *d, const dr_rcampaign *c, double *buf) {
  if (!c->flight || !c->tr.c[DR_RC_FLIGHT_RECOVERY] || !c->tr.c[DR_RC_FLIGHT_MAX_TILT]) return;
  dr_sbuf s = {0};
  dr_sb_puts(&s, "Flight after the failure: recovered (back below `flight.recovery_tilt` for good) ");
  int shown = 0;
  for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
    if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
    long k, n;
    double lo, hi;
    char b[96], p[32];
    recovered(c, g, INFINITY, &k, &n);
    if (n == 0) continue;
    dr_wilson_interval((int)k, (int)n, Z95, &lo, &hi);
    size_t m = dr_rgather(c, DR_RC_FLIGHT_MAX_TILT, c->grouped ? g : -1, buf);
    dr_rstat st = dr_rstat_of(buf, m);
    dr_sb_printf(&s, "%s%s: %ld of %ld, %s, largest tilt after the failure p95 %s deg", shown++ ? "; " : "", c->glabel[g], k,
                 n, dr_rsec_pct_ci(b, sizeof b, k, n, lo, hi), dr_fmt_g(p, sizeof p, st.p95));
  }
  dr_sb_puts(&s, ". Details under \"Flight after the failure\".");
  dr_doc_para(d, "%s", dr_sb_str(&s));
  dr_sb_free(&s);
}
