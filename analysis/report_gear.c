/* report_gear.c: section 6.1, where the gear stops protecting the arms. Gear share of the
 * impact impulse and the largest arm load (arm + motor + prop) against release height and
 * tilt at impact, one series per gear model (p_gear_model when gear.model is dispersed),
 * and the heights at which the gear first bottoms and first breaks. Files without the
 * per-arm column (before the compliant gear) get no section. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_impl.h"

#define DR_GEAR_NMODEL 2
static const char *const model_names[DR_GEAR_NMODEL] = {"rigid gear", "compliant gear"};

/* the model of trial i: 0 rigid, 1 compliant; -1 failed trial. p_gear_model when gear.model
   is dispersed, else the file's gear.model (config_resolved); rigid only for a file that
   names neither (written before the compliant gear) */
static int model_of(const dr_rcampaign *c, size_t i) {
  if (c->grp[i] < 0) return -1;
  const double *gm = c->tr.c[DR_RC_GEAR_MODEL];
  if (gm) return isfinite(gm[i]) && gm[i] > 0.5 ? 1 : 0;
  return c->gear_model_cfg == 1;
}

/* one scatter, one series per model present; 1 = nothing to draw */
static int gear_scatter(const dr_rcampaign *c, dr_rout *o, const char *name, int xrc, int yrc, const char *title,
                        const char *xlabel, const char *ylabel) {
  if (!c->tr.c[xrc] || !c->tr.c[yrc]) return 1;
  size_t n = c->tr.n ? c->tr.n : 1;
  double *x = malloc(2 * n * sizeof *x), *y = malloc(2 * n * sizeof *y);
  if (!x || !y) {
    free(x);
    free(y);
    snprintf(o->err, sizeof o->err, "%.900s/%.60s: out of memory", o->dir, name);
    o->failed = 1;
    return -1;
  }
  size_t cnt[DR_GEAR_NMODEL] = {0, 0};
  for (size_t i = 0; i < c->tr.n; i++) {
    int g = model_of(c, i);
    double xv = c->tr.c[xrc][i], yv = c->tr.c[yrc][i];
    if (g < 0 || !isfinite(xv) || !isfinite(yv)) continue;
    x[(size_t)g * n + cnt[g]] = xv;
    y[(size_t)g * n + cnt[g]] = yv;
    cnt[g]++;
  }
  dr_plot_series s[DR_GEAR_NMODEL];
  char labels[DR_GEAR_NMODEL][64];
  size_t ns = 0;
  for (int g = 0; g < DR_GEAR_NMODEL; g++) {
    if (!cnt[g]) continue;
    memset(&s[ns], 0, sizeof s[ns]);
    snprintf(labels[g], sizeof labels[g], "%s (n = %zu)", model_names[g], cnt[g]);
    s[ns].label = labels[g];
    s[ns].x = x + (size_t)g * n;
    s[ns].y = y + (size_t)g * n;
    s[ns].n = cnt[g];
    s[ns].color = g;
    ns++;
  }
  int rc = 1;
  if (ns) {
    dr_plot_def d = dr_default_plot_def();
    d.width = DR_REPORT_FIG_W;
    d.height = DR_REPORT_FIG_H;
    d.title = title;
    d.xlabel = xlabel;
    d.ylabel = ylabel;
    d.ymin = 0;
    rc = dr_rfig_write(o, name, DR_RFIG_SCATTER, &d, s, ns);
  }
  free(x);
  free(y);
  return rc;
}

static void image_or(dr_doc *d, int rc, const char *name, const char *caption, const char *nodata) {
  if (rc == 0) dr_doc_image(d, name, caption);
  else if (rc == 1) dr_doc_para(d, "%s", nodata);
}

/* per-leg and per-arm peak forces: the 95th percentile over the trials of each gear model, as
   bars (legs 0-3, arm sets 0-3); "all zero" in words instead of an empty panel */
static void per_leg_arm_bars(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  static const char *const cats[8] = {"leg 0", "leg 1", "leg 2", "leg 3", "arm 0", "arm 1", "arm 2", "arm 3"};
  static const int rcs[8] = {DR_RC_LEG0_PEAK, DR_RC_LEG1_PEAK, DR_RC_LEG2_PEAK, DR_RC_LEG3_PEAK,
                             DR_RC_ARMSET0_PEAK, DR_RC_ARMSET1_PEAK, DR_RC_ARMSET2_PEAK, DR_RC_ARMSET3_PEAK};
  for (int k = 0; k < 8; k++)
    if (!c->tr.c[rcs[k]]) return; /* stored before the per-leg columns */
  double val[DR_GEAR_NMODEL][8];
  size_t cnt[DR_GEAR_NMODEL] = {0, 0};
  int any[2] = {0, 0}; /* legs, arms */
  double *buf = malloc((c->tr.n ? c->tr.n : 1) * sizeof *buf);
  if (!buf) {
    snprintf(o->err, sizeof o->err, "%.900s: out of memory", o->dir);
    o->failed = 1;
    return;
  }
  for (int g = 0; g < DR_GEAR_NMODEL; g++)
    for (int k = 0; k < 8; k++) {
      size_t n = 0;
      for (size_t i = 0; i < c->tr.n; i++)
        if (model_of(c, i) == g && isfinite(c->tr.c[rcs[k]][i])) buf[n++] = c->tr.c[rcs[k]][i];
      cnt[g] = n;
      val[g][k] = n ? dr_rstat_of(buf, n).p95 : NAN;
      if (n && val[g][k] > 0) any[k >= 4] = 1;
    }
  free(buf);
  if (!any[0]) dr_doc_para(d, "Per-leg peak force (95th percentile): all zero in this file.");
  if (!any[1]) dr_doc_para(d, "Per-arm peak force (arm + motor + prop, 95th percentile): all zero in this file.");
  if (!any[0] && !any[1]) return;
  dr_plot_series s[DR_GEAR_NMODEL];
  char labels[DR_GEAR_NMODEL][64];
  size_t ns = 0;
  for (int g = 0; g < DR_GEAR_NMODEL; g++) {
    if (!cnt[g]) continue;
    memset(&s[ns], 0, sizeof s[ns]);
    snprintf(labels[g], sizeof labels[g], "%s (n = %zu)", model_names[g], cnt[g]);
    s[ns].label = labels[g];
    s[ns].y = val[g];
    s[ns].n = 8;
    s[ns].color = g;
    ns++;
  }
  dr_plot_def pd = dr_default_plot_def();
  pd.width = DR_REPORT_FIG_W;
  pd.height = DR_REPORT_FIG_H;
  pd.title = "Peak force per leg and per arm (95th percentile)";
  pd.ylabel = "peak force (N)";
  pd.categories = cats;
  pd.ncat = 8;
  const char *name = "gear_leg_arm_peaks.png";
  if (dr_rfig_write(o, name, DR_RFIG_BARS, &pd, s, ns) == 0)
    dr_doc_image(d, name, "Peak force of each landing-gear leg and of each arm with its motor and prop (95th percentile over the trials).");
}

void dr_report_sec_gear(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  if (!c->tr.c[DR_RC_PER_ARM_PEAK]) return; /* a file from before the per-arm loads */
  dr_doc_heading(d, 3, "6.1 Where the gear stops protecting the arms");
  dr_doc_para(d, "Gear share of the impact impulse (`loads_gear_share`) and the largest arm load "
              "(`loads_per_arm_peak_force`: arm + motor + prop, the largest of the four) against the release "
              "height and the tilt at impact, per gear model (`gear.model`; rigid and compliant in one campaign "
              "when it is dispersed, e.g. config/gear-envelope.yaml). A compliant leg bottoms at `gear.stroke` "
              "(`gear_bottomed`) and breaks above `gear.fail_force` (`gear_failed`).");
  /* the settings named above, from this file */
  char gm[32] = "", stroke[32] = "", fail[32] = "";
  dr_rconfig_str(c->config_resolved, "gear.model", gm, sizeof gm);
  dr_rconfig_str(c->config_resolved, "gear.stroke", stroke, sizeof stroke);
  dr_rconfig_str(c->config_resolved, "gear.fail_force", fail, sizeof fail);
  if (c->tr.c[DR_RC_GEAR_MODEL])
    dr_doc_para(d, "In this file `gear.model` is dispersed (`p_gear_model`); `gear.stroke` %s m, `gear.fail_force` %s N.",
                stroke[0] ? stroke : "n/a", fail[0] ? fail : "n/a");
  else if (gm[0])
    dr_doc_para(d, "In this file every trial has `gear.model: %s` (not dispersed)%s%s%s%s%s.", gm,
                c->gear_model_cfg == 1 ? "; `gear.stroke` " : "", c->gear_model_cfg == 1 ? stroke : "",
                c->gear_model_cfg == 1 ? " m, `gear.fail_force` " : "", c->gear_model_cfg == 1 ? fail : "",
                c->gear_model_cfg == 1 ? " N" : "");
  else
    dr_doc_para(d, "This file names no `gear.model` (written before the compliant gear): its trials are rigid gear.");
  per_leg_arm_bars(d, c, o);
  if (o->failed) return;
  int any_arm = 0;
  for (size_t i = 0; i < c->tr.n; i++)
    if (model_of(c, i) >= 0 && c->tr.c[DR_RC_PER_ARM_PEAK][i] > 0) any_arm = 1;
  int rc = gear_scatter(c, o, "gear_share_height.png", DR_RC_HEIGHT, DR_RC_GEAR_SHARE, "Gear share against release height",
                        "release height (m)", "gear share of the impulse");
  if (rc < 0) return;
  image_or(d, rc, "gear_share_height.png", "Gear share of the impact impulse against release height.",
           "Gear share against height: `cfg_release_height` or `loads_gear_share` not in this file.");
  if (!any_arm) {
    dr_doc_para(d, "Largest arm load (arm + motor + prop): all zero in this file; the gear and the stage took every impact.");
    return;
  }
  rc = gear_scatter(c, o, "arm_load_tilt.png", DR_RC_TILT, DR_RC_PER_ARM_PEAK, "Largest arm load against tilt at impact",
                    "tilt at first contact (deg)", "largest arm + motor + prop peak force (N)");
  if (rc < 0) return;
  image_or(d, rc, "arm_load_tilt.png", "Largest arm load (arm + motor + prop) against tilt at impact.",
           "Arm load against tilt: `tilt_at_impact` not in this file.");
  rc = gear_scatter(c, o, "arm_load_height.png", DR_RC_HEIGHT, DR_RC_PER_ARM_PEAK, "Largest arm load against release height",
                    "release height (m)", "largest arm + motor + prop peak force (N)");
  if (rc < 0) return;
  image_or(d, rc, "arm_load_height.png", "Largest arm load (arm + motor + prop) against release height.",
           "Arm load against height: `cfg_release_height` not in this file.");
  /* lowest heights of the first bottoming and the first break, and the arm-loaded share */
  const char *hdr[7] = {"gear", "n", "bottomed", "lowest height bottomed (m)", "broke", "lowest height broke (m)",
                        "arm loaded > 0"};
  dr_doc_table(d, 7, hdr, "lrrrrrr");
  for (int g = 0; g < DR_GEAR_NMODEL; g++) {
    size_t n = 0, nb = 0, nf = 0, na = 0;
    double hb = INFINITY, hf = INFINITY;
    for (size_t i = 0; i < c->tr.n; i++) {
      if (model_of(c, i) != g) continue;
      n++;
      double h = c->tr.c[DR_RC_HEIGHT] ? c->tr.c[DR_RC_HEIGHT][i] : NAN;
      if (c->tr.c[DR_RC_GEAR_BOTTOMED] && c->tr.c[DR_RC_GEAR_BOTTOMED][i] > 0) {
        nb++;
        if (h < hb) hb = h;
      }
      if (c->tr.c[DR_RC_GEAR_FAILED] && c->tr.c[DR_RC_GEAR_FAILED][i] > 0) {
        nf++;
        if (h < hf) hf = h;
      }
      if (c->tr.c[DR_RC_PER_ARM_PEAK][i] > 0) na++;
    }
    if (!n) continue;
    dr_doc_cell(d, "%s", model_names[g]);
    dr_doc_cell(d, "%zu", n);
    dr_doc_cell(d, "%zu", nb);
    if (isfinite(hb)) dr_doc_cell(d, "%.1f", hb);
    else dr_doc_cell(d, "never");
    dr_doc_cell(d, "%zu", nf);
    if (isfinite(hf)) dr_doc_cell(d, "%.1f", hf);
    else dr_doc_cell(d, "never");
    dr_doc_cell(d, "%zu", na);
  }
}
