/* report_sec_attitude.c: section 4 (tilt and orientation class at impact, settling time and
 * stage energy), section 5 (attitude time series of sample trials), section 6 (tilt at impact
 * against the arm load). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

/* orientation counts per (height class, group) from /trials */
void dr_rsec_orientation_bins(dr_doc *d, const dr_rcampaign *c) {
  const char *hh[7] = {"release height", "group", "n", "upright", "side", "inverted", "none"};
  dr_doc_table(d, 7, hh, "llrrrrr");
  int nb = c->hb.n ? c->hb.n : 1;
  for (int k = 0; k < nb; k++)
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
      long cnt[DR_NORIENT] = {0}, n = 0;
      for (size_t i = 0; i < c->tr.n; i++) {
        if (c->grp[i] < 0 || (c->hb.n && c->hbin[i] != k) || (c->grouped && c->grp[i] != g)) continue;
        double v = c->tr.c[DR_RC_ORIENT][i];
        int o = isfinite(v) && v >= 0 && v < DR_NORIENT ? (int)v : 0;
        cnt[o]++;
        n++;
      }
      if (n == 0) continue;
      dr_doc_cell(d, "%s", c->hb.n ? c->hb.label[k] : "all");
      dr_doc_cell(d, "%s", c->glabel[g]);
      dr_doc_cell(d, "%ld", n);
      for (int o = 1; o <= 3; o++) dr_doc_cell(d, "%ld", cnt[o]);
      dr_doc_cell(d, "%ld", cnt[0]);
    }
}

/* ------------------------------------------------------------ 4. tilt, orientation */

void dr_rsec_tilt(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf) {
  char src[160];
  dr_doc_heading(d, 2, dr_rsec_titles[3]);
  dr_doc_heading(d, 3, "4.1 Tilt at impact");
  dr_rsec_figure(d,
                 dr_fig_hist(c, o, "tilt_at_impact.png", DR_RC_TILT, "Tilt at first contact",
                             "tilt: angle between body z and world z (deg)", 0.0, NAN),
                 "tilt_at_impact.png", "Tilt at first contact, device off vs on (ok trials, pooled over heights).",
                 "`tilt_at_impact`: not in this file.");
  if (o->failed) return;
  static const int rcs[4] = {DR_RC_TILT, DR_RC_MAX_TILT, DR_RC_MAX_ROLL, DR_RC_MAX_PITCH};
  static const char *const names[4] = {"tilt at impact", "max tilt before contact", "max roll", "max pitch"};
  int rr[4], nn = 0;
  const char *nm[4];
  for (int k = 0; k < 4; k++)
    if (c->tr.c[rcs[k]]) {
      rr[nn] = rcs[k];
      nm[nn++] = names[k];
    }
  if (nn) dr_rsec_group_stats(d, c, buf, rr, nm, nn, "deg");
  if (c->tr.c[DR_RC_FINAL_TILT]) {
    static const int rf[1] = {DR_RC_FINAL_TILT};
    static const char *const nf[1] = {"final tilt (at the end of the run)"};
    dr_rsec_group_stats(d, c, buf, rf, nf, 1, "deg");
    dr_rsec_figure(d, dr_fig_final_tilt(c, o, "final_tilt.png"), "final_tilt.png",
                   "Tilt at the end of the run against the tilt at first contact: points above the dashed upright limit "
                   "that came in upright tipped over after the bounce.",
                   "`final_tilt` or `tilt_at_impact`: not in this file.");
    if (o->failed) return;
  }
  dr_doc_heading(d, 3, "4.2 Orientation class at impact");
  if (c->orientation.nrows == 0) {
    dr_doc_para(d, "Orientation counts: %s and `/trials` has no `orientation_at_impact` column.",
                dr_rsec_source(&c->orientation, "orientation", src, sizeof src));
    return;
  }
  static const col_spec sp[] = {{"release_height", "release height (m)", 'h', 0}, {"mode", "mode", 'm', 0},
                                {"upright", "upright", 'i', 0}, {"side", "side", 'i', 0},
                                {"inverted", "inverted", 'i', 0}, {"none", "none", 'i', 0},
                                {"n_failed", "failed", 'i', 1}};
  if (c->hb.continuous && c->tr.c[DR_RC_ORIENT]) {
    dr_doc_para(d, "Trials per orientation class at first contact per release-height class (computed from "
                "`/trials`, ok trials; `/summary/orientation` holds one row per exact height and is not printed).");
    dr_rsec_orientation_bins(d, c);
  } else {
    dr_doc_para(d, "Trials per orientation class at first contact, %s.",
                dr_rsec_source(&c->orientation, "orientation", src, sizeof src));
    dr_rsec_table(d, c, &c->orientation, sp, (int)(sizeof sp / sizeof sp[0]));
  }
  dr_rsec_figure(d, dr_fig_orientation(c, o, "orientation.png"), "orientation.png",
                 "Orientation class at first contact, share of trials per device state (pooled over heights).",
                 "No orientation counts to plot.");
  if (o->failed) return;
  dr_doc_heading(d, 3, "4.3 Settling time and stage energy");
  if (c->tr.c[DR_RC_SETTLING]) {
    static const int rs[1] = {DR_RC_SETTLING};
    static const char *const ns[1] = {"settling time"};
    dr_rsec_group_stats(d, c, buf, rs, ns, 1, "s");
  } else {
    dr_doc_para(d, "`settling_time`: not in this file.");
  }
  if (c->tr.c[DR_RC_STAGE_ENERGY]) {
    static const int rs[1] = {DR_RC_STAGE_ENERGY};
    static const char *const ns[1] = {"stage energy (eq. 24)"};
    dr_rsec_group_stats(d, c, buf, rs, ns, 1, "J");
  } else {
    dr_doc_para(d, "`stage_energy`: not in this file.");
  }
}

/* ------------------------------------------------------------ 5. time series */

void dr_rsec_timeseries(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  dr_doc_heading(d, 2, dr_rsec_titles[4]);
  if (c->n_timeseries == 0) {
    dr_doc_para(d, "No `/timeseries` in this file (the campaign stored none).");
    return;
  }
  dr_doc_para(d, "Roll, pitch and yaw against time since release (as in the paper's Fig. 17/18), and "
              "the stage (battery carriage) position, for one device-off and one device-on trial "
              "(the device-on trial is the paired twin of the device-off one when its series is stored). "
              "%d trials have a stored time series.", c->n_timeseries);
  for (int k = 0; k < 2; k++) {
    const dr_rsample *s = &c->sample[k];
    dr_doc_heading(d, 3, k ? "5.2 Device on" : "5.1 Device off");
    if (!s->present) {
      dr_doc_para(d, "No stored time series of a device-%s trial.", k ? "on" : "off");
      continue;
    }
    char name[64], cap[192];
    snprintf(name, sizeof name, "attitude_%s.png", k ? "on" : "off");
    snprintf(cap, sizeof cap, "Trial %d: roll, pitch and yaw during the fall.", s->index);
    dr_rsec_figure(d, dr_fig_attitude(c, o, name, k), name, cap, "The series has no t/roll/pitch/yaw channels.");
    if (o->failed) return;
    snprintf(name, sizeof name, "stage_%s.png", k ? "on" : "off");
    snprintf(cap, sizeof cap, "Trial %d: stage x/y position and command.", s->index);
    dr_rsec_figure(d, dr_fig_stage(c, o, name, k), name, cap, "The series has no stage channels.");
    if (o->failed) return;
  }
}

/* ------------------------------------------------------------ 6. scatter */

static double pearson(const dr_rcampaign *c, int g) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  size_t n = 0;
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0 || (c->grouped && c->grp[i] != g)) continue;
    double x = c->tr.c[DR_RC_TILT][i];
    double y = dr_rarmset_impulse(c, i);
    if (!isfinite(x) || !isfinite(y)) continue;
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
    n++;
  }
  if (n < 3) return NAN;
  double vx = sxx - sx * sx / (double)n, vy = syy - sy * sy / (double)n;
  return vx > 0 && vy > 0 ? (sxy - sx * sy / (double)n) / sqrt(vx * vy) : NAN;
}

void dr_rsec_scatter(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  dr_doc_heading(d, 2, dr_rsec_titles[5]);
  if (dr_rarmset_present(c) && !dr_rarmset_any_load(c)) {
    dr_doc_para(d, "No load on any arm set (arm + motor + prop) in any ok trial (its impulse is 0), so there is "
                "nothing to correlate with the tilt at impact.");
    return;
  }
  int rc = dr_fig_scatter(c, o, "scatter_tilt_arm.png", SCATTER_MAX_POINTS);
  dr_rsec_figure(d, rc, "scatter_tilt_arm.png",
                 "Tilt at first contact against the impulse taken by the arm sets (arm + motor + prop), device off vs on.",
                 "`tilt_at_impact` or the arm, motor and prop impulse columns: not in this file.");
  if (rc != 0) return;
  char b[2][32];
  if (c->grouped)
    dr_doc_para(d, "Pearson correlation of tilt at impact and arm set (arm + motor + prop) impulse: %s %s, %s %s. "
                "Up to %d points per group are drawn (evenly spaced in trial order).",
                c->glabel[0], dr_fmt_fixed(b[0], sizeof b[0], pearson(c, 0), 2), c->glabel[1],
                dr_fmt_fixed(b[1], sizeof b[1], pearson(c, 1), 2), SCATTER_MAX_POINTS);
  else
    dr_doc_para(d, "Pearson correlation of tilt at impact and arm set (arm + motor + prop) impulse: %s.",
                dr_fmt_fixed(b[0], sizeof b[0], pearson(c, 0), 2));
}
