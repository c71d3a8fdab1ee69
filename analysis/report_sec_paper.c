/* report_sec_paper.c: section 7, the paper's Table 3 beside the values measured here, and
 * why they differ; dr_rsec_measure is also the executive summary's pooled effect. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

/* ------------------------------------------------------------ 7. paper table 3 */

static const char *majority(const long cnt[DR_NORIENT], long tot, char *buf, size_t len) {
  if (tot <= 0) {
    snprintf(buf, len, "n/a");
    return buf;
  }
  int best = 1;
  static const int order[DR_NORIENT] = {1, 2, 3, 0};
  for (int k = 0; k < DR_NORIENT; k++)
    if (cnt[order[k]] > cnt[best]) best = order[k];
  char p[32];
  snprintf(buf, len, "%s (%s of %ld)", dr_report_orient_names[best],
           dr_fmt_pct(p, sizeof p, (double)cnt[best] / (double)tot), tot);
  return buf;
}

static int majority_class(const long cnt[DR_NORIENT]) {
  int best = 1;
  static const int order[DR_NORIENT] = {1, 2, 3, 0};
  for (int k = 0; k < DR_NORIENT; k++)
    if (cnt[order[k]] > cnt[best]) best = order[k];
  return best;
}


/* case-insensitive equality of a paper entry ("Inverted") and a class name ("inverted") */
static int same_class(const char *paper_text, const char *name) {
  size_t i = 0;
  for (; paper_text[i] && name[i]; i++) {
    char a = paper_text[i], b = name[i];
    if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
    if (a != b) return 0;
  }
  return paper_text[i] == '\0' && name[i] == '\0';
}

/* "within" / "outside" the paper's bound for a measured value; "n/a" without one */
static const char *verdict(const dr_paper_row *r, int side, double v) {
  if (!r || !isfinite(v)) return "n/a";
  if (isfinite(r->hi[side])) return v < r->hi[side] ? "within" : "outside";
  if (isfinite(r->lo[side])) return v > r->lo[side] ? "within" : "outside";
  if (isfinite(r->value[side]))
    return fabs(v - r->value[side]) <= 0.2 * fabs(r->value[side]) ? "close (within 20 %)" : "far";
  return "n/a";
}

void dr_rsec_measure(const dr_rcampaign *c, double *buf, dr_rsec_paper_cmp *m) {
  static const int angle_rc[2] = {DR_RC_MAX_ROLL, DR_RC_MAX_PITCH};
  memset(m, 0, sizeof *m);
  for (int g = 0; g < 2; g++) {
    for (int a = 0; a < 2; a++) {
      size_t n = c->grouped || g == 0 ? dr_rgather(c, angle_rc[a], c->grouped ? g : -1, buf) : 0;
      m->ang[a][g] = dr_rstat_of(buf, n);
    }
    m->otot[g] = dr_rpooled_orientation(c, g, m->ocnt[g]);
    m->have_ret[g] = dr_rpooled_retention(c, g, &m->rn[g], &m->rk[g]) == 0 && m->rn[g] > 0;
    m->rate[g] = m->rlo[g] = m->rhi[g] = NAN;
    if (m->have_ret[g]) {
      m->rate[g] = (double)m->rk[g] / (double)m->rn[g];
      dr_wilson_interval((int)m->rk[g], (int)m->rn[g], Z95, &m->rlo[g], &m->rhi[g]);
    }
  }
  const dr_rtable *t = &c->paired;
  int cp = dr_rtable_col(t, "n_pairs"), cb = dr_rtable_col(t, "off_only"), cc = dr_rtable_col(t, "on_only");
  m->p = NAN;
  dr_rpairs pr;
  if (c->tr.c[DR_RC_DESIGN] && dr_rpairs_compute(c, &pr) == 0) {
    /* a sweep file: its /summary/paired pairs by draw across the design points */
    m->pairs = pr.all.n, m->b = pr.all.off_only, m->c = pr.all.on_only, m->p = pr.all.p;
  } else if (cp >= 0 && cb >= 0 && cc >= 0) {
    for (size_t r = 0; r < t->nrows; r++) {
      m->pairs += (long)dr_rtable_get(t, r, cp);
      m->b += (long)dr_rtable_get(t, r, cb);
      m->c += (long)dr_rtable_get(t, r, cc);
    }
    if (m->pairs > 0) dr_mcnemar((int)m->b, (int)m->c, NULL, &m->p);
  }
}

void dr_rsec_paper(dr_doc *d, const dr_rcampaign *c, const dr_paper_table *paper, double *buf) {
  dr_doc_heading(d, 2, dr_rsec_titles[6]);
  if (paper->found)
    dr_doc_para(d, "The paper's Table 3 (\"Comparison of Drone Free-Fall Stability with and without CoM "
                "Shifting Device\", read from `%s` of the data folder) beside the values measured in this campaign. Measured "
                "angles are over the ok trials pooled over release heights, given as median / p95 / max of "
                "the per-trial maximum |roll| or |pitch| from release to first contact (the p95 is compared "
                "with the paper); the orientation is the most frequent class at first contact; retention "
                "is pooled over release heights from the retention table with its Wilson 95 %% interval.",
                "paper/table3.csv");
  else
    dr_doc_para(d, "The paper's Table 3 could not be read: %s. Set DROPRIG_DATA_DIR to the folder that "
                "holds paper/table3.csv. The measured values follow.", paper->error);

  const dr_paper_row *pr[4] = {dr_paper_find(paper, "max_roll"), dr_paper_find(paper, "max_pitch"),
                               dr_paper_find(paper, "final_orientation"), dr_paper_find(paper, "retention")};
  static const char *const label[4] = {"Max roll deviation (°)", "Max pitch deviation (°)",
                                       "Final impact orientation", "Stability retention"};
  dr_rsec_paper_cmp m;
  dr_rsec_measure(c, buf, &m);
  const char *hdr[7] = {"parameter", "paper, device off", "measured, device off", "vs paper",
                        "paper, device on", "measured, device on", "vs paper"};
  dr_doc_table(d, 7, hdr, "lllllll");
  char mv[2][128], b[4][32];
  for (int row = 0; row < 4; row++) {
    const dr_paper_row *r = pr[row];
    const char *vs[2] = {"n/a", "n/a"};
    for (int g = 0; g < 2; g++) {
      if (row < 2) {
        dr_rstat s = m.ang[row][g];
        if (s.n == 0) snprintf(mv[g], sizeof mv[g], "n/a");
        else snprintf(mv[g], sizeof mv[g], "%s° / %s° / %s°", dr_fmt_fixed(b[0], sizeof b[0], s.p50, 1),
                      dr_fmt_fixed(b[1], sizeof b[1], s.p95, 1), dr_fmt_fixed(b[2], sizeof b[2], s.max, 1));
        vs[g] = verdict(r, g, s.p95);
      } else if (row == 2) {
        majority(m.ocnt[g], m.otot[g], mv[g], sizeof mv[g]);
        if (r && r->text[g][0] && m.otot[g] > 0)
          vs[g] = same_class(r->text[g], dr_report_orient_names[majority_class(m.ocnt[g])]) ? "same" : "differs";
      } else {
        if (!m.have_ret[g]) snprintf(mv[g], sizeof mv[g], "n/a");
        else snprintf(mv[g], sizeof mv[g], "%s (%ld of %ld; 95%%: %s - %s)", dr_fmt_pct(b[0], sizeof b[0], m.rate[g]),
                      m.rk[g], m.rn[g], dr_fmt_pct(b[1], sizeof b[1], m.rlo[g]), dr_fmt_pct(b[2], sizeof b[2], m.rhi[g]));
        vs[g] = verdict(r, g, 100.0 * m.rate[g]);
      }
    }
    dr_doc_cell(d, "%s", r ? r->parameter : label[row]);
    dr_doc_cell(d, "%s", r ? r->text[0] : "n/a");
    dr_doc_cell(d, "%s", mv[0]);
    dr_doc_cell(d, "%s", vs[0]);
    dr_doc_cell(d, "%s", r ? r->text[1] : "n/a");
    dr_doc_cell(d, "%s", mv[1]);
    dr_doc_cell(d, "%s", vs[1]);
  }

  /* --- explanation: what was measured against what the paper says --- */
  const char *pt[4][2];
  for (int row = 0; row < 4; row++)
    for (int g = 0; g < 2; g++) pt[row][g] = pr[row] && pr[row]->text[g][0] ? pr[row]->text[g] : "n/a";
  dr_doc_heading(d, 3, "7.1 Why the numbers differ");
  dr_sbuf s = {0};
  char x[6][48];
  if (m.have_ret[0] || m.have_ret[1])
    dr_sb_printf(&s, "Measured stability retention: device off %s vs paper %s, device on %s vs paper %s. ",
                 dr_fmt_pct(x[0], sizeof x[0], m.rate[0]), pt[3][0], dr_fmt_pct(x[1], sizeof x[1], m.rate[1]),
                 pt[3][1]);
  else
    dr_sb_puts(&s, "Retention was not measured in this file (no retention table, no `retained` column). ");
  if (m.ang[0][0].n || m.ang[0][1].n)
    dr_sb_printf(&s, "95th percentile of the maximum roll: off %s° vs paper %s, on %s° vs paper %s; of the "
                 "maximum pitch: off %s° vs paper %s, on %s° vs paper %s. ",
                 dr_fmt_fixed(x[0], sizeof x[0], m.ang[0][0].p95, 1), pt[0][0],
                 dr_fmt_fixed(x[1], sizeof x[1], m.ang[0][1].p95, 1), pt[0][1],
                 dr_fmt_fixed(x[2], sizeof x[2], m.ang[1][0].p95, 1), pt[1][0],
                 dr_fmt_fixed(x[3], sizeof x[3], m.ang[1][1].p95, 1), pt[1][1]);
  if (m.otot[0] > 0 || m.otot[1] > 0)
    dr_sb_printf(&s, "Most frequent orientation at first contact: off %s vs paper %s, on %s vs paper %s.",
                 m.otot[0] > 0 ? dr_report_orient_names[majority_class(m.ocnt[0])] : "n/a", pt[2][0],
                 m.otot[1] > 0 ? dr_report_orient_names[majority_class(m.ocnt[1])] : "n/a", pt[2][1]);
  dr_doc_para(d, "%s", dr_sb_str(&s));
  dr_sb_free(&s);

  /* the device's effect in this campaign; the closing paragraph must agree with it */
  int gain = 0; /* a statistically significant improvement */
  if (m.have_ret[0] && m.have_ret[1]) {
    double delta = 100.0 * (m.rate[1] - m.rate[0]);
    int significant;
    if (m.pairs > 0) {
      significant = m.p < 0.05;
      dr_doc_para(d, "Effect of the device here: retention changes by %+.1f percentage points (on - off, "
                  "pooled); over %ld paired draws b = %ld pairs kept their attitude only with the device "
                  "off and c = %ld only with it on, exact McNemar p = %s (pooled over heights). %s",
                  delta, m.pairs, m.b, m.c, dr_fmt_g(x[0], sizeof x[0], m.p),
                  significant ? (delta > 0 ? "The improvement is statistically significant at the 5 % level."
                                           : "The change is a statistically significant loss at the 5 % level.")
                              : "The change is not statistically significant at the 5 % level.");
    } else {
      significant = m.rlo[1] > m.rhi[0] || m.rlo[0] > m.rhi[1];
      dr_doc_para(d, "Effect of the device here: retention changes by %+.1f percentage points (on - off, "
                  "pooled, unpaired); the Wilson intervals %s.", delta,
                  significant ? "do not overlap" : "overlap, so the difference is not resolved by this campaign");
    }
    gain = significant && delta > 0;
  }
  dr_doc_para(d, "In free fall without air, moving the battery is an internal force: it cannot create a net "
              "torque about the centre of mass, so the device can only act through forces that do not pass "
              "through the CoM — drag, thrust, contact. The paper's eq. 11 assumes a support at the body "
              "origin.");
  dr_sbuf w = {0};
  const dr_paper_row *rr = pr[3];
  double off_hi = rr ? rr->hi[0] : 10.0, on_lo = rr ? rr->lo[1] : 90.0;
  if (!isfinite(off_hi)) off_hi = 10.0;
  if (!isfinite(on_lo)) on_lo = 90.0;
  int off_high = m.have_ret[0] && 100.0 * m.rate[0] >= off_hi;
  int on_high = m.have_ret[1] && 100.0 * m.rate[1] > on_lo;
  if (m.have_ret[0]) {
    if (off_high && m.ang[0][0].n && m.ang[0][0].p95 < 30.0)
      dr_sb_printf(&w, "Without the device the simulated vehicle keeps its attitude in %s of the trials, "
                   "not below %g %% as in the paper: with zero thrust only the release perturbation and "
                   "the aerodynamic moments on the airframe can tip it, and here they do not tip it "
                   "towards ~90° (p95 of the maximum roll %s°). ", dr_fmt_pct(x[0], sizeof x[0], m.rate[0]),
                   off_hi, dr_fmt_fixed(x[1], sizeof x[1], m.ang[0][0].p95, 1));
    else if (off_high)
      dr_sb_printf(&w, "Without the device the simulated vehicle keeps its attitude in %s of the trials, "
                   "not below %g %% as in the paper; the others tip over, which with zero thrust can only "
                   "come from the release perturbation and the aerodynamic moments on the airframe. ",
                   dr_fmt_pct(x[0], sizeof x[0], m.rate[0]), off_hi);
    else
      dr_sb_printf(&w, "Without the device the vehicle loses its attitude in most trials (retention %s), "
                   "as in the paper; in this model that can only come from the release perturbation and "
                   "the aerodynamic moments on the airframe, not from gravity. ",
                   dr_fmt_pct(x[0], sizeof x[0], m.rate[0]));
  }
  if (m.have_ret[1]) {
    if (!on_high)
      dr_sb_printf(&w, "With the device the retention %s stays below the paper's > %g %%: the stage shifts "
                   "the system CoM only by the battery's mass fraction times its travel, which changes the "
                   "lever arm of drag and, at touchdown, of the contact forces, but cannot produce the "
                   "m_s g d torque of the paper's pivot experiment. ",
                   dr_fmt_pct(x[1], sizeof x[1], m.rate[1]), on_lo);
    else if (off_high && gain)
      dr_sb_printf(&w, "With the device the retention rises to %s, a statistically significant gain (above): "
                   "the device helps, through drag and contact, but the contrast is far smaller than the "
                   "paper's (below %g %% to above %g %%) because the vehicle already keeps its attitude in "
                   "most trials without it. ",
                   dr_fmt_pct(x[1], sizeof x[1], m.rate[1]), off_hi, on_lo);
    else if (off_high)
      dr_sb_printf(&w, "With the device the retention is %s as well: the vehicle stays level with or without "
                   "the device, so the paper's contrast between the two does not appear in this campaign. ",
                   dr_fmt_pct(x[1], sizeof x[1], m.rate[1]));
    else
      dr_sb_printf(&w, "With the device the retention %s reaches the paper's > %g %%; since the stage cannot "
                   "create a torque in vacuum, that effect must come through drag or contact in this "
                   "model (see `aero` in the resolved configuration). ",
                   dr_fmt_pct(x[1], sizeof x[1], m.rate[1]), on_lo);
  }
  dr_sb_puts(&w, "These are results of droprig's model and this campaign's dispersions, not a test of the "
             "paper's prototype.");
  dr_doc_para(d, "%s", dr_sb_str(&w));
  dr_sb_free(&w);
}
