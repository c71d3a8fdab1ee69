/* report_sec_loads.c: section 3, impact loads per part class: impulse and peak force, loads
 * per release height, the gear share, the arm root bending moment, the first part to touch. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

/* ------------------------------------------------------------ 3. loads */

void dr_rsec_loads(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf) {
  char src[160], b[4][48];
  dr_doc_heading(d, 2, dr_rsec_titles[2]);
  dr_doc_para(d, "Ground impulse and peak force per part class over the ok trials, pooled over "
              "release heights. The impulse is robust; the peak force depends on the contact "
              "stiffness and step size (see the resolved configuration).");
  dr_doc_heading(d, 3, "3.1 Impulse and peak force");
  dr_rsec_figure(d, dr_fig_loads_box(c, o, "loads_impulse.png", 0), "loads_impulse.png",
                 "Ground impulse per part class, device off vs on.", "Impulse columns (`loads_*_impulse`): not in this file.");
  if (o->failed) return;
  dr_rsec_figure(d, dr_fig_loads_box(c, o, "loads_peak_force.png", 1), "loads_peak_force.png",
                 "Peak ground force per part class, device off vs on.",
                 "Peak force columns (`loads_*_peak_force`): not in this file.");
  if (o->failed) return;
  if (c->loads.nrows == 0) {
    dr_doc_para(d, "Load table: %s.", dr_rsec_source(&c->loads, "loads", src, sizeof src));
  } else {
    dr_doc_para(d, "Impulse (N s) and peak force (N) per class, %s.", dr_rsec_source(&c->loads, "loads", src, sizeof src));
    static const col_spec sp[] = {{"class", "class", 'c', 0},
                                  {"mode", "mode", 'm', 0},
                                  {"n", "n", 'i', 1},
                                  {"impulse_mean", "impulse mean", 'g', 0},
                                  {"impulse_p50", "p50", 'g', 0},
                                  {"impulse_p95", "p95", 'g', 0},
                                  {"impulse_max", "max", 'g', 0},
                                  {"peak_force_mean", "peak force mean", 'g', 0},
                                  {"peak_force_p50", "p50", 'g', 0},
                                  {"peak_force_p95", "p95", 'g', 0},
                                  {"peak_force_max", "max", 'g', 0}};
    dr_rsec_table(d, c, &c->loads, sp, (int)(sizeof sp / sizeof sp[0]));
  }

  {
    dr_sbuf nl = {0};
    int nn = 0;
    for (int p = 0; p < DR_NPART; p++)
      if (c->tr.c[DR_RC_PEAK_HUB + p] && !dr_rsec_any_load(c, DR_RC_PEAK_HUB + p) && !dr_rsec_any_load(c, DR_RC_IMP_HUB + p))
        dr_sb_printf(&nl, "%s%s", nn++ ? ", " : "", dr_report_part_names[p]);
    if (nn) dr_doc_para(d, "No load on: %s (0 in every ok trial; named \"no load\" in the figures).", dr_sb_str(&nl));
    dr_sb_free(&nl);
  }
  dr_doc_heading(d, 3, "3.1a Loads per release height");
  dr_rsec_figure(d, dr_fig_loads_speed(c, o, "loads_speed.png", 0), "loads_speed.png",
                 "Largest peak ground force of each trial (over the part classes) against its impact speed.",
                 "No impact speed / release height or peak force columns in this file.");
  if (o->failed) return;
  if (c->hb.n > 0) {
    const char *hh[6] = {"release height", "group", "n", "peak force p50 (N)", "p95 (N)", "max (N)"};
    dr_doc_table(d, 6, hh, "llrrrr");
    for (int k = 0; k < c->hb.n; k++)
      for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
        if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
        size_t m = 0;
        for (size_t i = 0; i < c->tr.n; i++) {
          if (c->grp[i] < 0 || c->hbin[i] != k || (c->grouped && c->grp[i] != g)) continue;
          double v = dr_rpeak_total(c, i, NULL);
          if (isfinite(v)) buf[m++] = v;
        }
        if (m == 0) continue;
        dr_rstat st = dr_rstat_of(buf, m);
        dr_doc_cell(d, "%s", c->hb.label[k]);
        dr_doc_cell(d, "%s", c->glabel[g]);
        dr_doc_cell(d, "%zu", m);
        dr_doc_cell(d, "%s", dr_fmt_g(b[0], sizeof b[0], st.p50));
        dr_doc_cell(d, "%s", dr_fmt_g(b[1], sizeof b[1], st.p95));
        dr_doc_cell(d, "%s", dr_fmt_g(b[2], sizeof b[2], st.max));
      }
  }
  dr_doc_heading(d, 3, "3.2 Share of the impact taken by the landing gear");
  int share_all = c->tr.c[DR_RC_GEAR_SHARE] != NULL, share_n = 0;
  for (size_t i = 0; share_all && i < c->tr.n; i++) {
    double v = c->tr.c[DR_RC_GEAR_SHARE][i];
    if (c->grp[i] < 0 || !isfinite(v)) continue;
    share_n++;
    if (v < 0.999) share_all = 0;
  }
  if (share_all && share_n > 0)
    dr_doc_para(d, "The landing gear took the whole impulse (share >= 99.9 %%) in all %d ok trials, so there is no "
                "distribution to draw.", share_n);
  else
  dr_rsec_figure(d,
                 dr_fig_hist(c, o, "gear_share.png", DR_RC_GEAR_SHARE, "Share of the ground impulse on the landing gear",
                             "gear impulse / sum of the class impulses", 0.0, 1.0),
                 "gear_share.png", "Gear share of the impulse (`loads_gear_share`), device off vs on.",
                 "`loads_gear_share`: not in this file.");
  if (o->failed) return;
  if (c->tr.c[DR_RC_GEAR_SHARE]) {
    const char *hdr[5] = {"group", "n", "mean", "median", "trials with share >= 0.9"};
    dr_doc_table(d, 5, hdr, "lrrrr");
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
      size_t n = dr_rgather(c, DR_RC_GEAR_SHARE, c->grouped ? g : -1, buf), hi = 0;
      for (size_t i = 0; i < n; i++) hi += buf[i] >= 0.9;
      dr_rstat s = dr_rstat_of(buf, n);
      dr_doc_cell(d, "%s", c->glabel[g]);
      dr_doc_cell(d, "%zu", n);
      dr_doc_cell(d, "%s", dr_fmt_fixed(b[0], sizeof b[0], s.mean, 3));
      dr_doc_cell(d, "%s", dr_fmt_fixed(b[1], sizeof b[1], s.p50, 3));
      dr_doc_cell(d, "%zu (%s)", hi, dr_fmt_pct(b[2], sizeof b[2], n ? (double)hi / (double)n : NAN));
    }
  }

  dr_doc_heading(d, 3, "3.3 Arm root bending moment");
  char allow[64];
  dr_rconfig_str(c->config_resolved, "loads.allowable_arm_moment", allow, sizeof allow);
  if (!allow[0]) dr_rsec_yaml_value(c->meta.config_yaml, "allowable_arm_moment", allow, sizeof allow); /* older files */
  if (c->tr.c[DR_RC_ARM_MOMENT] && !dr_rsec_any_load(c, DR_RC_ARM_MOMENT)) {
    dr_doc_para(d, "Arm root bending moment: no load (0 N m in every ok trial: no arm set (arm, motor or prop) touched the ground).");
  } else {
    char al[48];
    snprintf(al, sizeof al, "allowable %.3g N m", c->allow_arm_moment);
    dr_refline ref = {1, c->allow_arm_moment, al, 3};
    dr_rsec_figure(d,
                   dr_fig_hist_ref(c, o, "arm_moment.png", DR_RC_ARM_MOMENT, "Arm root bending moment (max over the 4 arms)",
                                   "bending moment (N m)", 0.0, NAN, isfinite(c->allow_arm_moment) ? &ref : NULL),
                   "arm_moment.png", "Largest arm root bending moment of each trial, device off vs on; dashed: the allowable moment.",
                   "`loads_arm_root_moment_max`: not in this file.");
    if (o->failed) return;
    if (c->tr.c[DR_RC_ARM_MOMENT])
      dr_rsec_figure(d, dr_fig_loads_speed(c, o, "arm_moment_speed.png", 1), "arm_moment_speed.png",
                     "Largest arm root bending moment of each trial against its impact speed; dashed: the allowable moment.",
                     "No impact speed column in this file.");
    if (o->failed) return;
  }
  if (c->tr.c[DR_RC_ARM_MOMENT] || c->tr.c[DR_RC_ARMS_DAMAGED]) {
    const char *hdr[7] = {"group", "n", "median (N m)", "p95 (N m)", "max (N m)", "trials with a damaged arm",
                          "Wilson 95%"};
    dr_doc_table(d, 7, hdr, "lrrrrrr");
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
      int gg = c->grouped ? g : -1;
      size_t n = dr_rgather(c, DR_RC_ARM_MOMENT, gg, buf);
      dr_rstat s = dr_rstat_of(buf, n);
      size_t nd = dr_rgather(c, DR_RC_ARMS_DAMAGED, gg, buf), dmg = 0;
      for (size_t i = 0; i < nd; i++) dmg += buf[i] > 0;
      dr_doc_cell(d, "%s", c->glabel[g]);
      dr_doc_cell(d, "%zu", n ? n : nd);
      dr_doc_cell(d, "%s", dr_fmt_g(b[0], sizeof b[0], s.p50));
      dr_doc_cell(d, "%s", dr_fmt_g(b[1], sizeof b[1], s.p95));
      dr_doc_cell(d, "%s", dr_fmt_g(b[2], sizeof b[2], s.max));
      if (c->tr.c[DR_RC_ARMS_DAMAGED]) {
        double lo, hi;
        dr_wilson_interval((int)dmg, (int)nd, Z95, &lo, &hi);
        dr_doc_cell(d, "%zu of %zu (%s)", dmg, nd, dr_fmt_pct(b[3], sizeof b[3], nd ? (double)dmg / (double)nd : NAN));
        dr_doc_cell(d, "%s - %s", dr_fmt_pct(b[0], sizeof b[0], lo), dr_fmt_pct(b[1], sizeof b[1], hi));
      } else {
        dr_doc_cell(d, "`loads_arms_damaged` not in this file");
        dr_doc_cell(d, "n/a");
      }
    }
    dr_doc_para(d, "An arm counts as damaged when its root moment exceeds `loads.allowable_arm_moment`%s%s%s.",
                allow[0] ? " (" : "", allow, allow[0] ? " N m in this campaign)" : " (value not in this file)");
  }

  dr_doc_heading(d, 3, "3.4 First part to touch the ground");
  if (!c->tr.c[DR_RC_FIRST_PART]) {
    dr_doc_para(d, "`first_contact_part`: not in this file.");
    return;
  }
  const char *hdr[DR_NPART + 3] = {"group"};
  char align[DR_NPART + 4] = "l";
  for (int p = 0; p <= DR_NPART; p++) hdr[1 + p] = dr_report_part_names[p], align[1 + p] = 'r';
  hdr[DR_NPART + 2] = "n";
  align[DR_NPART + 2] = 'r';
  align[DR_NPART + 3] = 0;
  dr_doc_table(d, DR_NPART + 3, hdr, align);
  for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
    if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
    size_t n = dr_rgather(c, DR_RC_FIRST_PART, c->grouped ? g : -1, buf), cnt[DR_NPART + 1] = {0};
    for (size_t i = 0; i < n; i++) {
      int p = (int)buf[i];
      cnt[p >= 0 && p <= DR_NPART ? p : DR_NPART]++;
    }
    dr_doc_cell(d, "%s", c->glabel[g]);
    for (int p = 0; p <= DR_NPART; p++) dr_doc_cell(d, "%zu", cnt[p]);
    dr_doc_cell(d, "%zu", n);
  }
}
