/* report_sections.c: the report's sections as a document (report_doc.c) plus its
 * figures (report_fig.c). Numbers that /summary holds are printed from /summary; pooled
 * or trial-based numbers say what they were computed from. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_impl.h"
#include "stats.h"

#define Z95 1.959963984540054
#define SCATTER_MAX_POINTS 5000

static const char *const section_titles[DR_REPORT_NSECTIONS] = {
    "1. Campaign metadata",
    "2. Stability retention",
    "3. Impact loads per part class",
    "4. Tilt and orientation at impact",
    "5. Attitude time series of sample trials",
    "6. Tilt at impact vs arm load",
    "7. Comparison with the paper's Table 3",
    "8. Filmstrips",
};

const char *dr_report_section_title(int i) {
  return i >= 0 && i < DR_REPORT_NSECTIONS ? section_titles[i] : "";
}

/* ------------------------------------------------------------ helpers */

typedef struct {
  const char *col;    /* table column */
  const char *header;
  char kind;          /* g general, i integer, p percent, m mode label, c part class, h height */
  int optional;       /* left out when the table lacks the column (else printed as n/a) */
} col_spec;

static void emit_table(dr_doc *d, const dr_rcampaign *c, const dr_rtable *t, const col_spec *sp,
                       int ns) {
  const char *hdr[24];
  char align[25];
  int idx[24], use[24], nu = 0;
  for (int k = 0; k < ns && k < 24; k++) {
    int col = dr_rtable_col(t, sp[k].col);
    if (col < 0 && sp[k].optional) continue;
    use[nu] = k;
    hdr[nu] = sp[k].header;
    align[nu] = sp[k].kind == 'm' || sp[k].kind == 'c' ? 'l' : 'r';
    idx[nu] = col;
    nu++;
  }
  align[nu] = '\0';
  dr_doc_table(d, nu, hdr, align);
  char b[96];
  for (size_t r = 0; r < t->nrows; r++)
    for (int j = 0; j < nu; j++) {
      int k = use[j];
      double v = dr_rtable_get(t, r, idx[j]);
      switch (sp[k].kind) {
      case 'i': dr_doc_cell(d, "%s", isfinite(v) ? (snprintf(b, sizeof b, "%.0f", v), b) : "n/a"); break;
      case 'p': dr_doc_cell(d, "%s", dr_fmt_pct(b, sizeof b, v)); break;
      case 'h': dr_doc_cell(d, "%s", isfinite(v) ? (snprintf(b, sizeof b, "%g", v), b) : "n/a"); break;
      case 'm':
        if (isfinite(v)) dr_rmode_label(c, v, b, sizeof b);
        else snprintf(b, sizeof b, "n/a");
        dr_doc_cell(d, "%s", b);
        break;
      case 'c': {
        int p = (int)v;
        dr_doc_cell(d, "%s", isfinite(v) && v == p && p >= 0 && p <= DR_NPART ? dr_report_part_names[p] : "n/a");
        break;
      }
      default: dr_doc_cell(d, "%s", dr_fmt_g(b, sizeof b, v));
      }
    }
}

static const char *source_of(const dr_rtable *t, const char *name, char *buf, size_t len) {
  if (t->present) snprintf(buf, len, "from `/summary/%s`", name);
  else if (t->computed) snprintf(buf, len, "computed from `/trials` (`/summary/%s` is not in this file)", name);
  else snprintf(buf, len, "`/summary/%s` is not in this file", name);
  return buf;
}

static void figure(dr_doc *d, int rc, const char *name, const char *caption,
                   const char *nodata) {
  if (rc == 0) dr_doc_image(d, name, caption);
  else if (rc == 1) dr_doc_para(d, "%s", nodata);
  /* rc < 0: o->failed is set, the caller stops */
}

static const char *pct_ci(char *buf, size_t len, long k, long n, double lo, double hi) {
  char a[32], b[32], e[32];
  if (n <= 0) snprintf(buf, len, "n/a");
  else snprintf(buf, len, "%s (%s - %s)", dr_fmt_pct(a, sizeof a, (double)k / (double)n), dr_fmt_pct(b, sizeof b, lo),
                dr_fmt_pct(e, sizeof e, hi));
  return buf;
}

/* 1 when column rc has a finite non-zero value in some ok trial */
static int any_load(const dr_rcampaign *c, int rc) {
  if (!c->tr.c[rc]) return 0;
  for (size_t i = 0; i < c->tr.n; i++)
    if (c->grp[i] >= 0 && isfinite(c->tr.c[rc][i]) && c->tr.c[rc][i] != 0.0) return 1;
  return 0;
}

static double *tmp_values(const dr_rcampaign *c) { return malloc((c->tr.n ? c->tr.n : 1) * sizeof(double)); }

/* p50 / p95 / max of a column per group, as a table */
static void group_stat_table(dr_doc *d, const dr_rcampaign *c, double *buf, const int *rcs,
                             const char *const *names, int nrc, const char *unit) {
  const char *hdr[6] = {"quantity", "group", "n", "median", "p95", "max"};
  dr_doc_table(d, 6, hdr, "llrrrr");
  char b[3][48];
  for (int k = 0; k < nrc; k++)
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      size_t n = dr_rgather(c, rcs[k], c->grouped ? g : -1, buf);
      dr_rstat s = dr_rstat_of(buf, n);
      dr_doc_cell(d, "%s%s%s%s", names[k], unit[0] ? " (" : "", unit, unit[0] ? ")" : "");
      dr_doc_cell(d, "%s", c->glabel[g]);
      dr_doc_cell(d, "%zu", n);
      dr_doc_cell(d, "%s", dr_fmt_g(b[0], sizeof b[0], s.p50));
      dr_doc_cell(d, "%s", dr_fmt_g(b[1], sizeof b[1], s.p95));
      dr_doc_cell(d, "%s", dr_fmt_g(b[2], sizeof b[2], s.max));
    }
}

/* the value of `key: value` in a YAML-ish text, "" when absent (first match of the last
 * path component): only for the campaign file's own text (nested YAML) of files without
 * config_resolved; a resolved configuration is read with dr_rconfig_str */
static void config_value(const char *text, const char *key, char *buf, size_t len) {
  buf[0] = '\0';
  if (!text) return;
  size_t kl = strlen(key);
  for (const char *p = text; (p = strstr(p, key)) != NULL; p += kl) {
    if (p != text && p[-1] != ' ' && p[-1] != '\n' && p[-1] != '.') continue;
    const char *q = p + kl;
    if (*q != ':' && *q != '=') continue;
    q++;
    while (*q == ' ' || *q == '\t') q++;
    size_t n = strcspn(q, "\n#");
    while (n > 0 && (q[n - 1] == ' ' || q[n - 1] == '\r')) n--;
    snprintf(buf, len, "%.*s", (int)n, q);
    return;
  }
}

/* ------------------------------------------------------------ 1. metadata */

static void sec_metadata(dr_doc *d, const dr_rcampaign *c) {
  const dr_rtrials *t = &c->tr;
  char b[128];
  dr_doc_heading(d, 2, section_titles[0]);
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

/* orientation counts per (height class, group) from /trials */
static void orientation_bins(dr_doc *d, const dr_rcampaign *c) {
  const char *hh[7] = {"release height", "group", "n", "upright", "side", "inverted", "none"};
  dr_doc_table(d, 7, hh, "llrrrrr");
  int nb = c->hb.n ? c->hb.n : 1;
  for (int k = 0; k < nb; k++)
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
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

/* ------------------------------------------------------------ 2. retention */

static void sec_retention(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  char src[160];
  dr_doc_heading(d, 2, section_titles[1]);
  if (c->retention_criterion) dr_doc_para(d, "Retention criterion: %s", c->retention_criterion);
  else dr_doc_para(d, "Retention criterion: not in this file (`/summary` attribute `retention_criterion`).");
  dr_doc_heading(d, 3, "2.1 Retention per release height");
  if (c->retention.nrows == 0) {
    dr_doc_para(d, "No retention numbers: %s and `/trials` has no `retained` column.",
                source_of(&c->retention, "retention", src, sizeof src));
  } else {
    double conf = isfinite(c->confidence) && !c->retention.computed ? c->confidence : 0.95;
    char lo_h[48], hi_h[48];
    snprintf(lo_h, sizeof lo_h, "Wilson %g%% low", 100.0 * conf);
    snprintf(hi_h, sizeof hi_h, "Wilson %g%% high", 100.0 * conf);
    dr_doc_para(d, "Share of trials that kept their attitude until first contact, %s; "
                "Wilson score interval at %g %%.%s%s%s", source_of(&c->retention, "retention", src, sizeof src),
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
          const dr_hcell *e = &c->cell[k][g];
          if (e->n == 0) continue;
          dr_doc_cell(d, "%s", c->hb.label[k]);
          dr_doc_cell(d, "%s", c->glabel[g]);
          dr_doc_cell(d, "%ld", e->n);
          dr_doc_cell(d, "%ld", e->retained);
          dr_doc_cell(d, "%s", pct_ci(pb, sizeof pb, e->retained, e->n, e->ret_lo, e->ret_hi));
        }
      dr_doc_para(d, "The per-height rows (n = 1 or so each) are not printed: they are in `/summary/retention` "
                  "and trials.csv.");
    } else {
      emit_table(d, c, &c->retention, sp, (int)(sizeof sp / sizeof sp[0]));
    }
    figure(d, dr_fig_retention(c, o, "retention.png"), "retention.png",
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
    return;
  }
  if (c->paired.nrows == 0) {
    dr_doc_para(d, "No paired comparison: %s%s.", source_of(&c->paired, "paired", src, sizeof src),
                c->paired.computed ? "" : " and it cannot be recomputed (needs `retained`, `draw` and `device`)");
    return;
  }
  dr_doc_para(d, "Device-off and device-on trials of the same dispersion draw form a pair, %s. "
              "b = retained with the device off only, c = retained with the device on only; chi2 with "
              "continuity correction, exact two-sided binomial p, delta = rate on - rate off.",
              source_of(&c->paired, "paired", src, sizeof src));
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
  emit_table(d, c, &c->paired, sp, (int)(sizeof sp / sizeof sp[0]));
}

/* ------------------------------------------------------------ 3. loads */

static void sec_loads(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf) {
  char src[160], b[4][48];
  dr_doc_heading(d, 2, section_titles[2]);
  dr_doc_para(d, "Ground impulse and peak force per part class over the ok trials, pooled over "
              "release heights. The impulse is robust; the peak force depends on the contact "
              "stiffness and step size (see the resolved configuration).");
  dr_doc_heading(d, 3, "3.1 Impulse and peak force");
  figure(d, dr_fig_loads_box(c, o, "loads_impulse.png", 0), "loads_impulse.png",
         "Ground impulse per part class, device off vs on.", "Impulse columns (`loads_*_impulse`): not in this file.");
  if (o->failed) return;
  figure(d, dr_fig_loads_box(c, o, "loads_peak_force.png", 1), "loads_peak_force.png",
         "Peak ground force per part class, device off vs on.",
         "Peak force columns (`loads_*_peak_force`): not in this file.");
  if (o->failed) return;
  if (c->loads.nrows == 0) {
    dr_doc_para(d, "Load table: %s.", source_of(&c->loads, "loads", src, sizeof src));
  } else {
    dr_doc_para(d, "Impulse (N s) and peak force (N) per class, %s.", source_of(&c->loads, "loads", src, sizeof src));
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
    emit_table(d, c, &c->loads, sp, (int)(sizeof sp / sizeof sp[0]));
  }

  {
    dr_sbuf nl = {0};
    int nn = 0;
    for (int p = 0; p < DR_NPART; p++)
      if (c->tr.c[DR_RC_PEAK_HUB + p] && !any_load(c, DR_RC_PEAK_HUB + p) && !any_load(c, DR_RC_IMP_HUB + p))
        dr_sb_printf(&nl, "%s%s", nn++ ? ", " : "", dr_report_part_names[p]);
    if (nn) dr_doc_para(d, "No load on: %s (0 in every ok trial; named \"no load\" in the figures).", dr_sb_str(&nl));
    dr_sb_free(&nl);
  }
  dr_doc_heading(d, 3, "3.1a Loads per release height");
  figure(d, dr_fig_loads_speed(c, o, "loads_speed.png", 0), "loads_speed.png",
         "Largest peak ground force of each trial (over the part classes) against its impact speed.",
         "No impact speed / release height or peak force columns in this file.");
  if (o->failed) return;
  if (c->hb.n > 0) {
    const char *hh[6] = {"release height", "group", "n", "peak force p50 (N)", "p95 (N)", "max (N)"};
    dr_doc_table(d, 6, hh, "llrrrr");
    for (int k = 0; k < c->hb.n; k++)
      for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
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
  figure(d,
         dr_fig_hist(c, o, "gear_share.png", DR_RC_GEAR_SHARE, "Share of the ground impulse on the landing gear",
                     "gear impulse / sum of the class impulses", 0.0, 1.0),
         "gear_share.png", "Gear share of the impulse (`loads_gear_share`), device off vs on.",
         "`loads_gear_share`: not in this file.");
  if (o->failed) return;
  if (c->tr.c[DR_RC_GEAR_SHARE]) {
    const char *hdr[5] = {"group", "n", "mean", "median", "trials with share >= 0.9"};
    dr_doc_table(d, 5, hdr, "lrrrr");
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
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
  if (!allow[0]) config_value(c->meta.config_yaml, "allowable_arm_moment", allow, sizeof allow); /* older files */
  if (c->tr.c[DR_RC_ARM_MOMENT] && !any_load(c, DR_RC_ARM_MOMENT)) {
    dr_doc_para(d, "Arm root bending moment: no load (0 N m in every ok trial: no arm or motor touched the ground).");
  } else {
    char al[48];
    snprintf(al, sizeof al, "allowable %.3g N m", c->allow_arm_moment);
    dr_refline ref = {1, c->allow_arm_moment, al, 3};
    figure(d,
           dr_fig_hist_ref(c, o, "arm_moment.png", DR_RC_ARM_MOMENT, "Arm root bending moment (max over the 4 arms)",
                           "bending moment (N m)", 0.0, NAN, isfinite(c->allow_arm_moment) ? &ref : NULL),
           "arm_moment.png", "Largest arm root bending moment of each trial, device off vs on; dashed: the allowable moment.",
           "`loads_arm_root_moment_max`: not in this file.");
    if (o->failed) return;
    if (c->tr.c[DR_RC_ARM_MOMENT])
      figure(d, dr_fig_loads_speed(c, o, "arm_moment_speed.png", 1), "arm_moment_speed.png",
             "Largest arm root bending moment of each trial against its impact speed; dashed: the allowable moment.",
             "No impact speed column in this file.");
    if (o->failed) return;
  }
  if (c->tr.c[DR_RC_ARM_MOMENT] || c->tr.c[DR_RC_ARMS_DAMAGED]) {
    const char *hdr[7] = {"group", "n", "median (N m)", "p95 (N m)", "max (N m)", "trials with a damaged arm",
                          "Wilson 95%"};
    dr_doc_table(d, 7, hdr, "lrrrrrr");
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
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

/* ------------------------------------------------------------ 4. tilt, orientation */

static void sec_tilt(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf) {
  char src[160];
  dr_doc_heading(d, 2, section_titles[3]);
  dr_doc_heading(d, 3, "4.1 Tilt at impact");
  figure(d,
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
  if (nn) group_stat_table(d, c, buf, rr, nm, nn, "deg");
  if (c->tr.c[DR_RC_FINAL_TILT]) {
    static const int rf[1] = {DR_RC_FINAL_TILT};
    static const char *const nf[1] = {"final tilt (at the end of the run)"};
    group_stat_table(d, c, buf, rf, nf, 1, "deg");
    figure(d, dr_fig_final_tilt(c, o, "final_tilt.png"), "final_tilt.png",
           "Tilt at the end of the run against the tilt at first contact: points above the dashed upright limit "
           "that came in upright tipped over after the bounce.",
           "`final_tilt` or `tilt_at_impact`: not in this file.");
    if (o->failed) return;
  }
  dr_doc_heading(d, 3, "4.2 Orientation class at impact");
  if (c->orientation.nrows == 0) {
    dr_doc_para(d, "Orientation counts: %s and `/trials` has no `orientation_at_impact` column.",
                source_of(&c->orientation, "orientation", src, sizeof src));
    return;
  }
  static const col_spec sp[] = {{"release_height", "release height (m)", 'h', 0}, {"mode", "mode", 'm', 0},
                                {"upright", "upright", 'i', 0}, {"side", "side", 'i', 0},
                                {"inverted", "inverted", 'i', 0}, {"none", "none", 'i', 0},
                                {"n_failed", "failed", 'i', 1}};
  if (c->hb.continuous && c->tr.c[DR_RC_ORIENT]) {
    dr_doc_para(d, "Trials per orientation class at first contact per release-height class (computed from "
                "`/trials`, ok trials; `/summary/orientation` holds one row per exact height and is not printed).");
    orientation_bins(d, c);
  } else {
    dr_doc_para(d, "Trials per orientation class at first contact, %s.",
                source_of(&c->orientation, "orientation", src, sizeof src));
    emit_table(d, c, &c->orientation, sp, (int)(sizeof sp / sizeof sp[0]));
  }
  figure(d, dr_fig_orientation(c, o, "orientation.png"), "orientation.png",
         "Orientation class at first contact, share of trials per device state (pooled over heights).",
         "No orientation counts to plot.");
  if (o->failed) return;
  dr_doc_heading(d, 3, "4.3 Settling time and stage energy");
  if (c->tr.c[DR_RC_SETTLING]) {
    static const int rs[1] = {DR_RC_SETTLING};
    static const char *const ns[1] = {"settling time"};
    group_stat_table(d, c, buf, rs, ns, 1, "s");
  } else {
    dr_doc_para(d, "`settling_time`: not in this file.");
  }
  if (c->tr.c[DR_RC_STAGE_ENERGY]) {
    static const int rs[1] = {DR_RC_STAGE_ENERGY};
    static const char *const ns[1] = {"stage energy (eq. 24)"};
    group_stat_table(d, c, buf, rs, ns, 1, "J");
  } else {
    dr_doc_para(d, "`stage_energy`: not in this file.");
  }
}

/* ------------------------------------------------------------ 5. time series */

static void sec_timeseries(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  dr_doc_heading(d, 2, section_titles[4]);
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
    figure(d, dr_fig_attitude(c, o, name, k), name, cap, "The series has no t/roll/pitch/yaw channels.");
    if (o->failed) return;
    snprintf(name, sizeof name, "stage_%s.png", k ? "on" : "off");
    snprintf(cap, sizeof cap, "Trial %d: stage x/y position and command.", s->index);
    figure(d, dr_fig_stage(c, o, name, k), name, cap, "The series has no stage channels.");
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
    double y = (c->tr.c[DR_RC_IMP_ARM] ? c->tr.c[DR_RC_IMP_ARM][i] : 0.0) +
               (c->tr.c[DR_RC_IMP_MOTOR] ? c->tr.c[DR_RC_IMP_MOTOR][i] : 0.0);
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

static void sec_scatter(dr_doc *d, const dr_rcampaign *c, dr_rout *o) {
  dr_doc_heading(d, 2, section_titles[5]);
  if ((c->tr.c[DR_RC_IMP_ARM] || c->tr.c[DR_RC_IMP_MOTOR]) && !any_load(c, DR_RC_IMP_ARM) && !any_load(c, DR_RC_IMP_MOTOR)) {
    dr_doc_para(d, "No load on arms and motors in any ok trial (their impulse is 0), so there is nothing to correlate "
                "with the tilt at impact.");
    return;
  }
  int rc = dr_fig_scatter(c, o, "scatter_tilt_arm.png", SCATTER_MAX_POINTS);
  figure(d, rc, "scatter_tilt_arm.png",
         "Tilt at first contact against the impulse taken by arms and motors, device off vs on.",
         "`tilt_at_impact` or the arm/motor impulse columns: not in this file.");
  if (rc != 0) return;
  char b[2][32];
  if (c->grouped)
    dr_doc_para(d, "Pearson correlation of tilt at impact and arm + motor impulse: %s %s, %s %s. "
                "Up to %d points per group are drawn (evenly spaced in trial order).",
                c->glabel[0], dr_fmt_fixed(b[0], sizeof b[0], pearson(c, 0), 2), c->glabel[1],
                dr_fmt_fixed(b[1], sizeof b[1], pearson(c, 1), 2), SCATTER_MAX_POINTS);
  else
    dr_doc_para(d, "Pearson correlation of tilt at impact and arm + motor impulse: %s.",
                dr_fmt_fixed(b[0], sizeof b[0], pearson(c, 0), 2));
}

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

typedef struct {
  dr_rstat ang[2][2]; /* [roll, pitch][off, on]: per-trial maxima */
  long ocnt[2][DR_NORIENT], otot[2];
  long rn[2], rk[2];
  int have_ret[2];
  double rate[2], rlo[2], rhi[2];
  long pairs, b, c;   /* pooled paired counts; pairs = 0 when absent */
  double p;
} paper_cmp;

static void measure(const dr_rcampaign *c, double *buf, paper_cmp *m) {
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

static void sec_paper(dr_doc *d, const dr_rcampaign *c, const dr_paper_table *paper, double *buf) {
  dr_doc_heading(d, 2, section_titles[6]);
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
  paper_cmp m;
  measure(c, buf, &m);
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

static void sec_summary(dr_doc *d, const dr_rcampaign *c, double *buf) {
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
  int have_tip = c->tr.c[DR_RC_TIPPED] != NULL;
  const char *hdr[8] = {"release height", "group", "n", "retained", "retention (Wilson 95 %)",
                        "tipped over (of determined)", "tip-over (Wilson 95 %)", "undetermined (did not rest)"};
  dr_doc_table(d, 8, hdr, "llrrrrrr");
  int nh = c->hb.n ? c->hb.n : 1;
  long tot_tip[2] = {0, 0}, tot_ntip[2] = {0, 0};
  for (int k = 0; k < nh; k++)
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      const dr_hcell *e = &c->cell[k][g];
      if (e->n == 0) continue;
      tot_tip[g] += e->tipped;
      tot_ntip[g] += e->n_tip;
      dr_doc_cell(d, "%s", c->hb.n ? c->hb.label[k] : "all");
      dr_doc_cell(d, "%s", c->glabel[g]);
      dr_doc_cell(d, "%ld", e->n);
      dr_doc_cell(d, "%ld", e->retained);
      dr_doc_cell(d, "%s", c->tr.c[DR_RC_RETAINED] ? pct_ci(b[0], sizeof b[0], e->retained, e->n, e->ret_lo, e->ret_hi) : "n/a");
      if (have_tip) {
        dr_doc_cell(d, "%ld of %ld", e->tipped, e->n_tip);
        dr_doc_cell(d, "%s", e->n_tip ? pct_ci(b[1], sizeof b[1], e->tipped, e->n_tip, e->tip_lo, e->tip_hi) : "no verdict");
        dr_doc_cell(d, "%ld", e->tip_undet);
      } else {
        dr_doc_cell(d, "n/a");
        dr_doc_cell(d, "n/a");
        dr_doc_cell(d, "n/a");
      }
    }
  if (!have_tip)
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
  paper_cmp m;
  measure(c, buf, &m);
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
  if (isfinite(pmax)) {
    trial_where(c, prow, b[3], sizeof b[3]);
    dr_sb_printf(&w, "Largest peak ground force: %.4g N on the %s (trial %.0f, %s). ", pmax,
                 ppart >= 0 ? dr_report_part_names[ppart] : "?", c->tr.c[DR_RC_INDEX][prow], b[3]);
  }
  if (n_arm > 0 && amax > 0) {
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
  if (n_arm > 0 && isfinite(c->allow_arm_moment))
    dr_sb_printf(&z, ", and %s", n_over == 0 ? "no trial exceeded the allowable arm root moment"
                                              : "some trials exceeded the allowable arm root moment (above)");
  dr_sb_puts(&z, ".");
  dr_doc_para(d, "%s", dr_sb_str(&z));
  dr_sb_free(&z);

  /* the worst trials, each with the command that re-runs it */
  dr_doc_heading(d, 3, "Worst cases");
  dr_doc_para(d, "The trials with the largest peak force, arm root moment and %s (ok trials; each row replays "
              "bit for bit with its command, run in the folder of the campaign file).",
              c->tr.c[DR_RC_FINAL_TILT] ? "final tilt" : "maximum tilt before contact");
  static const char *const by[3] = {"peak force (N)", "arm root moment (N m)", "tilt (deg)"};
  worst_fn fs[3] = {w_peak, w_arm, w_tilt};
  const char *wh[5] = {"by", "trial", "where", "value", "replay"};
  dr_doc_table(d, 5, wh, "lrlrl");
  for (int k = 0; k < 3; k++) {
    size_t rows[3];
    int nr = worst_rows(c, fs[k], 3, rows);
    if (nr == 0) {
      dr_doc_cell(d, "%s", by[k]);
      dr_doc_cell(d, "-");
      dr_doc_cell(d, "no load / no value above 0 in any trial");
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

/* ------------------------------------------------------------ configuration (last) */

void dr_report_sec_config(dr_doc *d, const dr_rcampaign *c) {
  dr_doc_heading(d, 2, "Configuration");
  dr_doc_code(d, "Campaign configuration (`config_yaml`)", "yaml",
              c->meta.config_yaml[0] ? c->meta.config_yaml : "# not in this file\n");
  dr_doc_code(d, "Resolved configuration (`config_resolved`)", "yaml",
              c->config_resolved ? c->config_resolved : "# not in this file\n");
  if (c->campaign_resolved)
    dr_doc_code(d, "Campaign settings and dispersions (`campaign_resolved`)", "yaml", c->campaign_resolved);
}

/* ------------------------------------------------------------ 8 filmstrips */

/* a /trials column at row (NaN when absent) */
static double film_col(const dr_rcampaign *c, int rc, long row) {
  return c->tr.c[rc] && row >= 0 ? c->tr.c[rc][row] : NAN;
}

/* "Trial 1, device on (controller mode roll_pitch), draw 0: release 15 m, tilt at impact
 * 2.4°, first contact: gear." */
static void film_caption(const dr_rcampaign *c, int k, const dr_rfilm *f, char *buf, size_t len) {
  long row = c->film_row[k];
  double mode = film_col(c, DR_RC_MODE, row), draw = film_col(c, DR_RC_DRAW, row), hgt = film_col(c, DR_RC_HEIGHT, row);
  double tilt = film_col(c, DR_RC_TILT, row), part = film_col(c, DR_RC_FIRST_PART, row);
  char m[64] = "", dr[32] = "", h[48] = "", t[48] = "", p[48] = "", g[32];
  if (isfinite(mode) && mode == (int)mode && mode >= 0 && mode < 4)
    snprintf(m, sizeof m, " (controller mode %s)", dr_report_mode_names[(int)mode]);
  if (isfinite(draw)) snprintf(dr, sizeof dr, ", draw %.0f", draw);
  if (isfinite(hgt)) snprintf(h, sizeof h, "release %s m", dr_fmt_g(g, sizeof g, hgt));
  if (isfinite(tilt)) snprintf(t, sizeof t, "%stilt at impact %s°", h[0] ? ", " : "", dr_fmt_fixed(g, sizeof g, tilt, 1));
  if (isfinite(part) && part == (int)part && part >= 0 && part <= DR_NPART)
    snprintf(p, sizeof p, "%sfirst contact: %s", h[0] || t[0] ? ", " : "", dr_report_part_names[(int)part]);
  snprintf(buf, len, "Trial %d, device %s%s%s%s%s%s%s.", f->index, k ? "on" : "off", m, dr, h[0] || t[0] || p[0] ? ": " : "",
           h, t, p);
}

static void sec_films(dr_doc *d, const dr_rcampaign *c, const dr_rfilm film[2]) {
  dr_doc_heading(d, 2, dr_report_section_title(7));
  if (!film[0].present && !film[1].present) {
    dr_doc_para(d, "No trial with status ok in this file: there is no trial to render.");
    return;
  }
  double d0 = film_col(c, DR_RC_DRAW, c->film_row[0]), d1 = film_col(c, DR_RC_DRAW, c->film_row[1]);
  int twins = film[0].present && film[1].present && isfinite(d0) && d0 == d1;
  char which[256];
  if (c->film_from_samples) snprintf(which, sizeof which, "They are the trials of section 5%s.",
                                     twins ? " (one dispersion draw with the device off and on)" : "");
  else if (twins) snprintf(which, sizeof which, "They are the first device-off trial with status ok and its paired "
                                                "twin (the same dispersion draw with the device on).");
  else snprintf(which, sizeof which, "They are the first device-off and the first device-on trial with status ok.");
  dr_doc_para(d, "This section shows contact sheets of key frames of one device-off and one device-on trial, each re-run from the "
              "scenario stored in this file and rendered headless: the release, the fall, the first-contact "
              "frame (captioned HIT with the part class that touched first) and the frames after it; each tile "
              "gives its frame number, the time since release and the tilt. %s "
              "`droprig render %s --trial I -o DIR` writes every frame of trial I.", which, c->name);
  int same = !film[0].rendered && !film[1].rendered &&
             (!film[0].present || !film[1].present || !strcmp(film[0].reason, film[1].reason));
  if (same) {
    dr_doc_para(d, "The filmstrips were not rendered: %s.", film[film[0].present ? 0 : 1].reason);
    return;
  }
  for (int k = 0; k < 2; k++) {
    const dr_rfilm *f = &film[k];
    char head[64], cap[512];
    snprintf(head, sizeof head, "8.%d Device %s", k + 1, k ? "on" : "off");
    dr_doc_heading(d, 3, head);
    if (!f->present) {
      dr_doc_para(d, "No device-%s trial with status ok in this file.", k ? "on" : "off");
      continue;
    }
    if (!f->rendered) {
      dr_doc_para(d, "Trial %d was not rendered: %s.", f->index, f->reason);
      continue;
    }
    film_caption(c, k, f, cap, sizeof cap);
    dr_doc_image_sized(d, f->file, cap, f->width, f->height);
  }
}

/* ------------------------------------------------------------ all sections */

int dr_report_build(const dr_rcampaign *c, const dr_paper_table *paper, const dr_rfilm film[2], dr_rout *o,
                    dr_doc *d) {
  double *buf = tmp_values(c);
  if (!buf) {
    snprintf(o->err, sizeof o->err, "%s: out of memory", o->dir);
    return -1;
  }
  char title[256];
  snprintf(title, sizeof title, "droprig campaign report: %s", c->name);
  dr_doc_heading(d, 1, title);
  dr_doc_para(d, "Generated by `droprig report` from `%s`. Figures and tables use the trials with status "
              "ok unless stated otherwise; every scalar `/trials` column is in `trials.csv`.", c->name);
  if (c->meta.n_trials > 0 && c->tr.n < (size_t)c->meta.n_trials) /* a checkpoint, shard or partial merge */
    dr_doc_para(d, "**Partial file: %zu of %d planned trials.** The campaign is unfinished (resume it with "
                "`droprig campaign ... --resume`), a shard, or a merge with `--allow-partial`.", c->tr.n,
                c->meta.n_trials);
  sec_summary(d, c, buf);
  sec_metadata(d, c);
  if (!o->failed) sec_retention(d, c, o);
  if (!o->failed) sec_loads(d, c, o, buf);
  if (!o->failed) sec_tilt(d, c, o, buf);
  if (!o->failed) sec_timeseries(d, c, o);
  if (!o->failed) sec_scatter(d, c, o);
  if (!o->failed) dr_report_sec_gear(d, c, o); /* report_gear.c */
  if (!o->failed) sec_paper(d, c, paper, buf);
  if (!o->failed) sec_films(d, c, film); /* rendered by report_film.c */
  free(buf);
  if (d->oom && !o->failed) {
    snprintf(o->err, sizeof o->err, "%s: out of memory building the report", o->dir);
    return -1;
  }
  return o->failed ? -1 : 0;
}
