/* report_sec_retention.c: section 1 (campaign metadata: file, counts, columns present) and
 * section 2 (stability retention per release height, the paired effect of the device). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

/* ------------------------------------------------------------ 1. metadata */

void dr_rsec_metadata(dr_doc *d, const dr_rcampaign *c) {
  const dr_rtrials *t = &c->tr;
  char b[128];
  dr_doc_heading(d, 2, dr_rsec_titles[0]);
  const char *hdr[2] = {"field", "value"};
  dr_doc_table(d, 2, hdr, "ll");
  dr_doc_cell(d, "campaign file");
  dr_doc_cell(d, "`%s`", c->name);
  dr_doc_cell(d, "droprig version");
  dr_doc_cell(d, "%s", c->meta.version[0] ? c->meta.version : "not in this file");
  dr_doc_cell(d, "file format version");
  dr_doc_cell(d, "%d", c->meta.format_version);
  dr_doc_cell(d, "seed");
  dr_doc_cell(d, "%llu", (unsigned long long)c->meta.seed);
  dr_doc_cell(d, "trials planned");
  dr_doc_cell(d, "%d", c->meta.n_trials);
  dr_doc_cell(d, "trials in the file");
  dr_doc_cell(d, "%zu", t->n);
  dr_doc_cell(d, "trials ok / failed");
  dr_doc_cell(d, "%zu ok / %zu failed (nan %zu, no_contact %zu, error %zu%s)", c->status_count[0],
              t->n - c->status_count[0], c->status_count[1], c->status_count[2], c->status_count[3],
              c->status_count[4] ? ", other" : "");
  dr_doc_cell(d, "trials per group (ok)");
  if (c->grouped) dr_doc_cell(d, "%s: %zu, %s: %zu", c->glabel[0], c->gcount[0], c->glabel[1], c->gcount[1]);
  else dr_doc_cell(d, "no `device` / `cfg_controller_mode` column: one group, %zu", c->gcount[0]);
  dr_doc_cell(d, "created");
  dr_doc_cell(d, "%s", c->meta.created[0] ? c->meta.created : "not in this file");
  dr_doc_cell(d, "run time");
  if (isfinite(c->run_time_s)) dr_doc_cell(d, "%.1f s", c->run_time_s);
  else dr_doc_cell(d, "not in this file");
  dr_doc_cell(d, "shard");
  dr_doc_cell(d, "%s", c->meta.shard[0] ? c->meta.shard : "not in this file");
  dr_doc_cell(d, "`/trials` columns");
  dr_doc_cell(d, "%d (all in trials.csv)", t->ncols_file);
  dr_doc_cell(d, "stored time series");
  dr_doc_cell(d, "%d", c->n_timeseries);
  dr_doc_cell(d, "`/summary` tables");
  {
    dr_sbuf s = {0};
    const dr_rtable *tabs[4] = {&c->retention, &c->orientation, &c->loads, &c->paired};
    static const char *const nm[4] = {"retention", "orientation", "loads", "paired"};
    for (int k = 0; k < 4; k++)
      dr_sb_printf(&s, "%s%s%s", k ? ", " : "", nm[k],
                   tabs[k]->present ? "" : tabs[k]->computed ? " (not in this file: computed from /trials)"
                                                             : " (not in this file)");
    dr_doc_cell(d, "%s", dr_sb_str(&s));
    dr_sb_free(&s);
  }
  if (!t->was_sorted)
    dr_doc_para(d, "Note: `/trials` holds %zu rows that are not sorted by index or repeat an index "
                "(a campaign that was not finished); the report uses %zu unique trials, the first "
                "row of a repeated index.", t->nrows_file, t->n);
  /* columns the report would use but that the file lacks */
  dr_sbuf miss = {0};
  int nmiss = 0;
  for (int r = 0; r < DR_RC_N; r++) {
    if (r == DR_RC_GEAR_MODEL && c->gear_model_cfg >= 0) continue; /* not dispersed: the file's gear.model */
    if (r == DR_RC_DESIGN) continue;                                   /* sweep files only */
    if (!t->c[r]) dr_sb_printf(&miss, "%s`%s`", nmiss++ ? ", " : "", dr_rc_name(r));
  }
  if (nmiss) dr_doc_para(d, "Columns not in this file (the parts of the report that need them say so): %s.", dr_sb_str(&miss));
  dr_sb_free(&miss);
  dr_doc_para(d, "The configuration (campaign file, resolved scenario, dispersions) is at the end of the report.");
  (void)b;
}

/* ------------------------------------------------------------ 2. retention */

void dr_rsec_retention(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  char src[160];
  dr_doc_heading(d, 2, dr_rsec_titles[1]);
  if (c->retention_criterion) dr_doc_para(d, "Retention criterion: %s", c->retention_criterion);
  else dr_doc_para(d, "Retention criterion: not in this file (`/summary` attribute `retention_criterion`).");
  dr_doc_heading(d, 3, "2.1 Retention per release height");
  if (c->retention.nrows == 0) {
    dr_doc_para(d, "No retention numbers: %s and `/trials` has no `retained` column.",
                dr_rsec_source(&c->retention, "retention", src, sizeof src));
  } else {
    double conf = isfinite(c->confidence) && !c->retention.computed ? c->confidence : 0.95;
    char lo_h[48], hi_h[48];
    snprintf(lo_h, sizeof lo_h, "Wilson %g%% low", 100.0 * conf);
    snprintf(hi_h, sizeof hi_h, "Wilson %g%% high", 100.0 * conf);
    dr_doc_para(d, "Share of trials that kept their attitude until first contact, %s; "
                "Wilson score interval at %g %%.%s%s%s", dr_rsec_source(&c->retention, "retention", src, sizeof src),
                100.0 * conf, c->summary_counted && c->retention.present ? " Counted: " : "",
                c->summary_counted && c->retention.present ? c->summary_counted : "",
                c->summary_counted && c->retention.present && !strchr(".!", c->summary_counted[strlen(c->summary_counted) ? strlen(c->summary_counted) - 1 : 0]) ? "." : "");
    const col_spec sp[] = {{"release_height", "release height (m)", 'h', 0},
                           {"mode", "mode", 'm', 0},
                           {"n", "n", 'i', 0},
                           {"retained", "retained", 'i', 0},
                           {"rate", "rate", 'p', 0},
                           {"wilson_lo", lo_h, 'p', 0},
                           {"wilson_hi", hi_h, 'p', 0},
                           {"n_failed", "failed", 'i', 1}};
    if (c->hb.continuous) {
      dr_doc_para(d, "The release height is continuous: `/summary/retention` holds %zu rows, one per exact height. "
                  "Grouped into %d quantile bins of the release height (computed from `/trials`, ok trials):",
                  c->retention.nrows, c->hb.n);
      const char *hh[5] = {"release height", "group", "n", "retained", "retention (Wilson 95 %)"};
      dr_doc_table(d, 5, hh, "llrrr");
      char pb[96];
      for (int k = 0; k < c->hb.n; k++)
        for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
          if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
          const dr_hcell *e = &c->cell[k][g];
          if (e->n == 0) continue;
          dr_doc_cell(d, "%s", c->hb.label[k]);
          dr_doc_cell(d, "%s", c->glabel[g]);
          dr_doc_cell(d, "%ld", e->n);
          dr_doc_cell(d, "%ld", e->retained);
          dr_doc_cell(d, "%s", dr_rsec_pct_ci(pb, sizeof pb, e->retained, e->n, e->ret_lo, e->ret_hi));
        }
      dr_doc_para(d, "The rows per exact height are not printed (about one trial each): they are in "
                  "`/summary/retention` and trials.csv.");
    } else {
      dr_rsec_table(d, c, &c->retention, sp, (int)(sizeof sp / sizeof sp[0]));
    }
    dr_rsec_figure(d, dr_fig_retention(c, o, "retention.png"), "retention.png",
                   "Stability retention per release height, device off vs on; error bars: Wilson 95 % interval.",
                   "No retention figure: no rates to plot.");
    /* cross-check against /trials */
    if (c->retention.present && c->tr.c[DR_RC_RETAINED]) {
      const dr_rtable *t = &c->retention;
      int ch = dr_rtable_col(t, "release_height"), cm = dr_rtable_col(t, "mode");
      int cn = dr_rtable_col(t, "n"), ck = dr_rtable_col(t, "retained");
      int rcm = c->summary_mode_is_device || !c->tr.c[DR_RC_MODE] ? DR_RC_DEVICE : DR_RC_MODE;
      int agree = cm >= 0 && cn >= 0 && ck >= 0 && c->tr.c[rcm];
      for (size_t r = 0; agree && r < t->nrows; r++) {
        double h = dr_rtable_get(t, r, ch), m = dr_rtable_get(t, r, cm);
        double n_all = 0, n_ok = 0, k_all = 0, k_ok = 0;
        for (size_t i = 0; i < c->tr.n; i++) {
          if (c->tr.c[rcm][i] != m) continue;
          if (ch >= 0 && c->tr.c[DR_RC_HEIGHT] && c->tr.c[DR_RC_HEIGHT][i] != h) continue;
          int ret = c->tr.c[DR_RC_RETAINED][i] != 0.0, ok = c->tr.c[DR_RC_STATUS][i] == 0.0;
          n_all++;
          k_all += ret;
          n_ok += ok;
          k_ok += ok && ret;
        }
        double n = dr_rtable_get(t, r, cn), k = dr_rtable_get(t, r, ck);
        if (!((n == n_all && k == k_all) || (n == n_ok && k == k_ok))) agree = 0;
      }
      if (agree) dr_doc_para(d, "Cross-check: the counts agree with the `retained` column of `/trials`.");
      else dr_doc_para(d, "Cross-check: the counts in `/summary/retention` do NOT agree with the `retained` "
                       "column of `/trials` (grouped by release height and mode); the table above shows "
                       "the stored summary.");
    }
  }
  dr_doc_heading(d, 3, "2.2 Paired effect of the device (McNemar)");
  dr_rpairs pr;
  if ((c->hb.continuous || c->tr.c[DR_RC_DESIGN]) && dr_rpairs_compute(c, &pr) == 0) {
    /* per height class from /trials: /summary/paired has one row per exact height (continuous)
       or pairs by draw across the design points (sweep) */
    dr_doc_para(d, "Device-off and device-on trials of the same %s form a pair (computed from `/trials`, both halves "
                "ok), per release-height class of the pair. b = retained with the device off only, c = retained "
                "with the device on only; exact two-sided binomial p, delta = rate on - rate off.%s",
                pr.by_design ? "design point and dispersion draw" : "dispersion draw",
                c->hb.continuous ? " `/summary/paired` holds one row per exact height and is not printed." : "");
    const char *hh[8] = {"release height", "pairs", "both retained", "off only (b)", "on only (c)", "neither",
                         "exact p", "delta"};
    dr_doc_table(d, 8, hh, "lrrrrrrr");
    char pb[2][48];
    int nb = c->hb.n ? c->hb.n : 1;
    for (int k = 0; k <= nb; k++) {
      const dr_rpair_cell *e = k < nb ? &pr.bin[k] : &pr.all;
      if (e->n == 0 || (k == nb && nb == 1)) continue;
      dr_doc_cell(d, "%s", k == nb ? "all" : c->hb.n ? c->hb.label[k] : "all");
      dr_doc_cell(d, "%ld", e->n);
      dr_doc_cell(d, "%ld", e->both);
      dr_doc_cell(d, "%ld", e->off_only);
      dr_doc_cell(d, "%ld", e->on_only);
      dr_doc_cell(d, "%ld", e->neither);
      dr_doc_cell(d, "%s", dr_fmt_g(pb[0], sizeof pb[0], e->p));
      dr_doc_cell(d, "%s", dr_fmt_pct(pb[1], sizeof pb[1], e->delta));
    }
    if (pr.unpaired) dr_doc_para(d, "%ld ok trials have no twin (the other half failed or is missing).", pr.unpaired);
    dr_rfloor_section(d, c);
    return;
  }
  if (c->paired.nrows == 0) {
    dr_doc_para(d, "No paired comparison: %s%s.", dr_rsec_source(&c->paired, "paired", src, sizeof src),
                c->paired.computed ? "" : " and it cannot be recomputed (needs `retained`, `draw` and `device`)");
    return;
  }
  dr_doc_para(d, "Device-off and device-on trials of the same dispersion draw form a pair, %s. "
              "b = retained with the device off only, c = retained with the device on only; chi2 with "
              "continuity correction, exact two-sided binomial p, delta = rate on - rate off.",
              dr_rsec_source(&c->paired, "paired", src, sizeof src));
  static const col_spec sp[] = {{"release_height", "release height (m)", 'h', 0},
                                {"n_pairs", "pairs", 'i', 0},
                                {"both", "both retained", 'i', 0},
                                {"off_only", "off only (b)", 'i', 0},
                                {"on_only", "on only (c)", 'i', 0},
                                {"neither", "neither", 'i', 0},
                                {"mcnemar_chi2", "chi2", 'g', 0},
                                {"mcnemar_p", "exact p", 'g', 0},
                                {"delta_rate", "delta", 'p', 0},
                                {"n_unpaired", "unpaired", 'i', 1}};
  dr_rsec_table(d, c, &c->paired, sp, (int)(sizeof sp / sizeof sp[0]));
  dr_rfloor_section(d, c);
}
