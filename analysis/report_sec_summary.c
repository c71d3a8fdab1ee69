/* report_sec_summary.c: the executive summary (retention and tip-over per height class, the
 * device effect, the largest loads, the conclusion) and the worst cases with their replay
 * commands, before section 1. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

/* ------------------------------------------------------------ executive summary */

/* the group (device) label and release height of trial row i */
static void trial_where(const dr_rcampaign *c, size_t i, char *buf, size_t len) {
  double h = c->tr.c[DR_RC_HEIGHT] ? c->tr.c[DR_RC_HEIGHT][i] : NAN;
  int g = c->grp[i];
  if (isfinite(h)) snprintf(buf, len, "%s, %.3g m", g >= 0 ? c->glabel[g] : "failed", h);
  else snprintf(buf, len, "%s, height n/a", g >= 0 ? c->glabel[g] : "failed");
}

typedef double (*worst_fn)(const dr_rcampaign *, size_t);
static double w_peak(const dr_rcampaign *c, size_t i) { return dr_rpeak_total(c, i, NULL); }
static double w_arm(const dr_rcampaign *c, size_t i) { return c->tr.c[DR_RC_ARM_MOMENT] ? c->tr.c[DR_RC_ARM_MOMENT][i] : NAN; }
static double w_tilt(const dr_rcampaign *c, size_t i) {
  if (c->flight && c->tr.c[DR_RC_FLIGHT_MAX_TILT]) return c->tr.c[DR_RC_FLIGHT_MAX_TILT][i]; /* after the failure */
  if (c->tr.c[DR_RC_FINAL_TILT]) return c->tr.c[DR_RC_FINAL_TILT][i];
  return c->tr.c[DR_RC_MAX_TILT] ? c->tr.c[DR_RC_MAX_TILT][i] : NAN;
}

/* rows of the k largest values (ok trials, value > 0), largest first; returns the count */
static int worst_rows(const dr_rcampaign *c, worst_fn f, int k, size_t *rows) {
  int m = 0;
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0) continue;
    double v = f(c, i);
    if (!isfinite(v) || !(v > 0)) continue;
    int pos = m < k ? m : k;
    while (pos > 0 && f(c, rows[pos - 1]) < v) pos--;
    if (pos >= k) continue;
    int last = m < k ? m : k - 1;
    for (int j = last; j > pos; j--) rows[j] = rows[j - 1];
    rows[pos] = i;
    if (m < k) m++;
  }
  return m;
}

void dr_rsec_summary(dr_doc *d, const dr_rcampaign *c, double *buf) {
  char b[6][96];
  dr_doc_heading(d, 2, "Summary");
  /* what was run */
  dr_sbuf s = {0};
  dr_sb_printf(&s, "`%s`: %zu trials, %zu with status ok", c->name, c->tr.n, c->status_count[0]);
  if (c->grouped) dr_sb_printf(&s, " (%s: %zu, %s: %zu)", c->glabel[0], c->gcount[0], c->glabel[1], c->gcount[1]);
  dr_sb_puts(&s, ". ");
  if (c->hb.n == 0) {
    dr_sb_puts(&s, "No release height column (`cfg_release_height`): the trials form one class.");
  } else if (c->hb.continuous) {
    dr_sb_printf(&s, "The release height is a continuous design variable (%zu distinct values from %.3g to %.3g m): "
                 "it is grouped into %d quantile bins with the edges ", c->hb.ndistinct, c->hb.lo[0],
                 c->hb.hi[c->hb.n - 1], c->hb.n);
    for (int k = 0; k < c->hb.n; k++) dr_sb_printf(&s, "%.4g, ", c->hb.lo[k]);
    dr_sb_printf(&s, "%.4g m (each bin includes its lower edge; the last also its upper edge).", c->hb.hi[c->hb.n - 1]);
  } else {
    dr_sb_printf(&s, "Release heights: ");
    for (int k = 0; k < c->hb.n; k++) dr_sb_printf(&s, "%s%s", k ? ", " : "", c->hb.label[k]);
    dr_sb_puts(&s, ".");
  }
  dr_doc_para(d, "%s", dr_sb_str(&s));
  dr_sb_free(&s);

  /* retention and tip-over per height class and group */
  int have_tip = c->tr.c[DR_RC_TIPPED] != NULL && !c->no_ground; /* no ground: nothing to tip over on */
  const char *hdr[8] = {"release height", "group", "n", "retained", "retention (Wilson 95 %)",
                        "tipped over (of determined)", "tip-over (Wilson 95 %)", "undetermined (did not rest)"};
  dr_doc_table(d, 8, hdr, "llrrrrrr");
  int nh = c->hb.n ? c->hb.n : 1;
  long tot_tip[2] = {0, 0}, tot_ntip[2] = {0, 0};
  for (int k = 0; k < nh; k++)
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
      const dr_hcell *e = &c->cell[k][g];
      if (e->n == 0) continue;
      tot_tip[g] += e->tipped;
      tot_ntip[g] += e->n_tip;
      dr_doc_cell(d, "%s", c->hb.n ? c->hb.label[k] : "all");
      dr_doc_cell(d, "%s", c->glabel[g]);
      dr_doc_cell(d, "%ld", e->n);
      dr_doc_cell(d, "%ld", e->retained);
      dr_doc_cell(d, "%s", c->tr.c[DR_RC_RETAINED] ? dr_rsec_pct_ci(b[0], sizeof b[0], e->retained, e->n, e->ret_lo, e->ret_hi) : "n/a");
      if (have_tip) {
        dr_doc_cell(d, "%ld of %ld", e->tipped, e->n_tip);
        dr_doc_cell(d, "%s", e->n_tip ? dr_rsec_pct_ci(b[1], sizeof b[1], e->tipped, e->n_tip, e->tip_lo, e->tip_hi) : "no verdict");
        dr_doc_cell(d, "%ld", e->tip_undet);
      } else {
        dr_doc_cell(d, "n/a");
        dr_doc_cell(d, "n/a");
        dr_doc_cell(d, "n/a");
      }
    }
  if (c->no_ground)
    dr_doc_para(d, "Tip-over does not apply: no trial touched the ground.");
  else if (!have_tip)
    dr_doc_para(d, "Tip-over is not reported: this file has no `tipped_over` / `rested` columns (written by newer "
                "droprig versions). Retained counts the attitude from release to first contact only; the final "
                "tilt at the end of the run is in section 4.");
  else {
    long nr = 0, nt = 0;
    for (int k = 0; k < nh; k++)
      for (int g = 0; g < 2; g++) {
        nr += c->cell[k][g].rested;
        nt += c->cell[k][g].n;
      }
    char rs[160] = "";
    if (c->tr.c[DR_RC_RESTED])
      snprintf(rs, sizeof rs, " %ld of %ld ok trials came to rest within the run (`rested`)%s", nr, nt,
               nr < nt ? "; the others were still moving at its end." : ".");
    long nu = 0;
    for (int k = 0; k < nh; k++)
      for (int g = 0; g < 2; g++) nu += c->cell[k][g].tip_undet;
    char rt[32] = "", ut[32] = "", ac[32] = "";
    dr_rconfig_str(c->config_resolved, "metrics.retention_tilt", rt, sizeof rt);
    dr_rconfig_str(c->config_resolved, "metrics.upright_tilt", ut, sizeof ut);
    dr_rconfig_str(c->config_resolved, "sim.after_contact", ac, sizeof ac);
    dr_doc_para(d, "Retained: tilt below `metrics.retention_tilt`%s%s%s from release to first contact. Tipped over: "
                "upright at first contact and tilted past `metrics.upright_tilt`%s%s%s at rest; a trial that did not "
                "come to rest within `sim.after_contact`%s%s%s has no verdict (undetermined: %ld of %ld) and the "
                "tip-over rate is taken over the determined trials only.%s",
                rt[0] ? " (" : "", rt, rt[0] ? " deg)" : "", ut[0] ? " (" : "", ut, ut[0] ? " deg)" : "",
                ac[0] ? " (" : "", ac, ac[0] ? " s)" : "", nu, nt, rs);
    if (nt > 0 && nu == nt)
      dr_doc_para(d, "**No trial came to rest**, so tip-over is undetermined for all of them: lengthen "
                  "`sim.after_contact` (the run after first contact) if tip-over is the question.");
  }

  /* paired effect */
  dr_rsec_paper_cmp m;
  dr_rsec_measure(c, buf, &m);
  int have_eff = m.have_ret[0] && m.have_ret[1];
  double delta = have_eff ? 100.0 * (m.rate[1] - m.rate[0]) : NAN;
  int significant = 0, paired = m.pairs > 0;
  if (have_eff && paired) {
    significant = m.p < 0.05;
    dr_doc_para(d, "Paired effect of the device (pooled over heights): retention %s off vs %s on (%+.1f percentage "
                "points) over %ld pairs; b = %ld kept the attitude only with the device off, c = %ld only with it on; "
                "exact McNemar p = %s.", dr_fmt_pct(b[0], sizeof b[0], m.rate[0]), dr_fmt_pct(b[1], sizeof b[1], m.rate[1]),
                delta, m.pairs, m.b, m.c, dr_fmt_g(b[2], sizeof b[2], m.p));
  } else if (have_eff) {
    significant = m.rlo[1] > m.rhi[0] || m.rlo[0] > m.rhi[1];
    dr_doc_para(d, "Effect of the device (unpaired, pooled over heights): retention %s off vs %s on (%+.1f percentage "
                "points); the Wilson 95 %% intervals %s.", dr_fmt_pct(b[0], sizeof b[0], m.rate[0]),
                dr_fmt_pct(b[1], sizeof b[1], m.rate[1]), delta, significant ? "do not overlap" : "overlap");
  } else {
    dr_doc_para(d, "No device effect can be computed: the file lacks a device-off or a device-on group with retention.");
  }

  /* worst loads against the allowables */
  double pmax = NAN, amax = NAN;
  long n_over = 0, n_arm = 0;
  size_t prow = 0, arow = 0;
  int ppart = -1;
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0) continue;
    int part;
    double p = dr_rpeak_total(c, i, &part);
    if (isfinite(p) && (!isfinite(pmax) || p > pmax)) {
      pmax = p;
      prow = i;
      ppart = part;
    }
    double a = w_arm(c, i);
    if (isfinite(a)) {
      n_arm++;
      if (!isfinite(amax) || a > amax) {
        amax = a;
        arow = i;
      }
      if (isfinite(c->allow_arm_moment) && a > c->allow_arm_moment) n_over++;
    }
  }
  dr_sbuf w = {0};
  if (c->no_ground) {
    dr_sb_puts(&w, "No trial touched the ground: there are no impact loads (sections 3, 4 and 6 do not apply).");
  } else if (isfinite(pmax)) {
    trial_where(c, prow, b[3], sizeof b[3]);
    dr_sb_printf(&w, "Largest peak ground force: %.4g N on the %s (trial %.0f, %s). ", pmax,
                 ppart >= 0 ? dr_report_part_names[ppart] : "?", c->tr.c[DR_RC_INDEX][prow], b[3]);
  }
  if (c->no_ground) {
  } else if (n_arm > 0 && amax > 0) {
    trial_where(c, arow, b[3], sizeof b[3]);
    dr_sb_printf(&w, "Largest arm root bending moment: %.3g N m (trial %.0f, %s) against the allowable %s N m: "
                 "%ld of %ld trials above it.", amax, c->tr.c[DR_RC_INDEX][arow], b[3],
                 dr_fmt_g(b[4], sizeof b[4], c->allow_arm_moment), n_over, n_arm);
  } else if (n_arm > 0) {
    dr_sb_printf(&w, "Arm root bending moment: no load (0 N m in all %ld trials; allowable %s N m).", n_arm,
                 dr_fmt_g(b[4], sizeof b[4], c->allow_arm_moment));
  } else {
    dr_sb_puts(&w, "Arm root bending moment: `loads_arm_root_moment_max` is not in this file.");
  }
  dr_doc_para(d, "%s", dr_sb_str(&w));
  dr_sb_free(&w);
  dr_rsec_flight_summary(d, c, buf); /* thrust scenarios: recovery after the failure */

  /* one sentence that follows the statistics above */
  dr_sbuf z = {0};
  if (!have_eff)
    dr_sb_puts(&z, "Conclusion: this campaign has no device-off / device-on comparison");
  else if (significant && delta > 0)
    dr_sb_printf(&z, "Conclusion: the device raises retention from %s to %s, a statistically significant gain at the 5 %% "
                 "level (%s)", dr_fmt_pct(b[0], sizeof b[0], m.rate[0]), dr_fmt_pct(b[1], sizeof b[1], m.rate[1]),
                 paired ? "paired McNemar" : "non-overlapping Wilson intervals");
  else if (significant)
    dr_sb_printf(&z, "Conclusion: the device lowers retention from %s to %s, a statistically significant loss at the 5 %% "
                 "level (%s)", dr_fmt_pct(b[0], sizeof b[0], m.rate[0]), dr_fmt_pct(b[1], sizeof b[1], m.rate[1]),
                 paired ? "paired McNemar" : "non-overlapping Wilson intervals");
  else
    dr_sb_printf(&z, "Conclusion: this campaign does not resolve an effect of the device on retention (%s off vs %s on, "
                 "not significant at the 5 %% level)", dr_fmt_pct(b[0], sizeof b[0], m.rate[0]),
                 dr_fmt_pct(b[1], sizeof b[1], m.rate[1]));
  if (have_tip && tot_ntip[0] > 0 && c->grouped && tot_ntip[1] > 0)
    dr_sb_printf(&z, ", tip-over after the bounce is %s off vs %s on",
                 dr_fmt_pct(b[2], sizeof b[2], (double)tot_tip[0] / (double)tot_ntip[0]),
                 dr_fmt_pct(b[3], sizeof b[3], (double)tot_tip[1] / (double)tot_ntip[1]));
  if (n_arm > 0 && isfinite(c->allow_arm_moment) && !c->no_ground)
    dr_sb_printf(&z, ", and %s", n_over == 0 ? "no trial exceeded the allowable arm root moment"
                                              : "some trials exceeded the allowable arm root moment (above)");
  dr_sb_puts(&z, ".");
  dr_doc_para(d, "%s", dr_sb_str(&z));
  dr_sb_free(&z);

  /* the worst trials, each with the command that re-runs it */
  dr_doc_heading(d, 3, "Worst cases");
  dr_doc_para(d, "The trials with the largest %s%s (ok trials; each row replays bit for bit with its command, run in "
              "the folder of the campaign file).", c->no_ground ? "" : "peak force, arm root moment and ",
              c->flight && c->tr.c[DR_RC_FLIGHT_MAX_TILT] ? "tilt after the failure"
              : c->tr.c[DR_RC_FINAL_TILT]                 ? "final tilt"
                                                          : "maximum tilt before contact");
  const char *by[3] = {"peak force (N)", "arm root moment (N m)",
                       c->flight && c->tr.c[DR_RC_FLIGHT_MAX_TILT] ? "tilt after the failure (deg)" : "tilt (deg)"};
  worst_fn fs[3] = {w_peak, w_arm, w_tilt};
  const char *wh[5] = {"by", "trial", "where", "value", "replay"};
  dr_doc_table(d, 5, wh, "lrlrl");
  for (int k = c->no_ground ? 2 : 0; k < 3; k++) { /* no ground: no peak force or arm moment */
    size_t rows[3];
    int nr = worst_rows(c, fs[k], 3, rows);
    if (nr == 0) {
      dr_doc_cell(d, "%s", by[k]);
      dr_doc_cell(d, "-");
      dr_doc_cell(d, "%s", k < 2 ? "no load / no value above 0 in any trial" : "no tilt above 0 in any trial");
      dr_doc_cell(d, "-");
      dr_doc_cell(d, "-");
    }
    for (int r = 0; r < nr; r++) {
      size_t i = rows[r];
      trial_where(c, i, b[5], sizeof b[5]);
      dr_doc_cell(d, "%s", r == 0 ? by[k] : "");
      dr_doc_cell(d, "%.0f", c->tr.c[DR_RC_INDEX][i]);
      dr_doc_cell(d, "%s", b[5]);
      dr_doc_cell(d, "%s", dr_fmt_g(b[4], sizeof b[4], fs[k](c, i)));
      dr_doc_cell(d, "`droprig replay %s --trial %.0f`", c->name, c->tr.c[DR_RC_INDEX][i]);
    }
  }
}
