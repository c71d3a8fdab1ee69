/* report_sections.c: the report's sections in order (each written by a report_sec_*.c file,
 * see report_sec.h) and the helpers they share. Numbers that /summary holds are printed from
 * /summary; pooled or trial-based numbers say what they were computed from. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

const char *const dr_rsec_titles[DR_REPORT_NSECTIONS] = {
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
  return i >= 0 && i < DR_REPORT_NSECTIONS ? dr_rsec_titles[i] : "";
}

/* ------------------------------------------------------------ helpers */

void dr_rsec_table(dr_doc *d, const dr_rcampaign *c, const dr_rtable *t, const col_spec *sp, int ns) {
  const char *hdr[24] = {0};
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

const char *dr_rsec_source(const dr_rtable *t, const char *name, char *buf, size_t len) {
  if (t->present) snprintf(buf, len, "from `/summary/%s`", name);
  else if (t->computed) snprintf(buf, len, "computed from `/trials` (`/summary/%s` is not in this file)", name);
  else snprintf(buf, len, "`/summary/%s` is not in this file", name);
  return buf;
}

void dr_rsec_figure(dr_doc *d, int rc, const char *name, const char *caption, const char *nodata) {
  if (rc == 0) dr_doc_image(d, name, caption);
  else if (rc == 1) dr_doc_para(d, "%s", nodata);
  /* rc < 0: o->failed is set, the caller stops */
}

const char *dr_rsec_pct_ci(char *buf, size_t len, long k, long n, double lo, double hi) {
  char a[32], b[32], e[32];
  if (n <= 0) snprintf(buf, len, "n/a");
  else snprintf(buf, len, "%s (%s - %s)", dr_fmt_pct(a, sizeof a, (double)k / (double)n), dr_fmt_pct(b, sizeof b, lo),
                dr_fmt_pct(e, sizeof e, hi));
  return buf;
}

/* 1 when column rc has a finite non-zero value in some ok trial */
int dr_rsec_any_load(const dr_rcampaign *c, int rc) {
  if (!c->tr.c[rc]) return 0;
  for (size_t i = 0; i < c->tr.n; i++)
    if (c->grp[i] >= 0 && isfinite(c->tr.c[rc][i]) && c->tr.c[rc][i] != 0.0) return 1;
  return 0;
}

double *dr_rsec_values(const dr_rcampaign *c) { return malloc((c->tr.n ? c->tr.n : 1) * sizeof(double)); }

/* p50 / p95 / max of a column per group, as a table */
void dr_rsec_group_stats(dr_doc *d, const dr_rcampaign *c, double *buf, const int *rcs, const char *const *names,
                         int nrc, const char *unit) {
  const char *hdr[6] = {"quantity", "group", "n", "median", "p95", "max"};
  dr_doc_table(d, 6, hdr, "llrrrr");
  char b[3][48];
  for (int k = 0; k < nrc; k++)
    for (int g = 0; g < (c->grouped ? 2 : 1); g++) {
      if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
      if (c->grouped && c->gcount[g] == 0) continue; /* an empty group (unpaired campaign): no row */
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
void dr_rsec_yaml_value(const char *text, const char *key, char *buf, size_t len) {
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

/* ------------------------------------------------------------ all sections */

int dr_report_build(const dr_rcampaign *c, const dr_paper_table *paper, const dr_rfilm film[2], dr_rout *o,
                    dr_doc *d) {
  double *buf = dr_rsec_values(c);
  if (!buf) {
    snprintf(o->err, sizeof o->err, "%s: out of memory", o->dir);
    return -1;
  }
  char title[256];
  snprintf(title, sizeof title, "droprig campaign report: %s", c->name);
  dr_doc_heading(d, 1, title);
  dr_doc_para(d, "Generated by `droprig report` from `%s`. Figures and tables use the trials with status "
              "ok unless stated otherwise; every scalar `/trials` column is in `trials.csv`.%s", c->name,
              o->vector == DR_PLOT_SVG   ? " Every figure NAME.png is also in NAME.svg, with the data behind it in NAME.csv."
              : o->vector == DR_PLOT_PDF ? " Every figure NAME.png is also in NAME.pdf, with the data behind it in NAME.csv."
                                         : "");
  if (c->meta.n_trials > 0 && c->tr.n < (size_t)c->meta.n_trials) /* a checkpoint, shard or partial merge */
    dr_doc_para(d, "**Partial file: %zu of %d planned trials.** The campaign is unfinished (resume it with "
                "`droprig campaign ... --resume`), a shard, or a merge with `--allow-partial`.", c->tr.n,
                c->meta.n_trials);
  dr_rsec_summary(d, c, buf);
  dr_rsec_metadata(d, c);
  if (!o->failed) dr_rsec_retention(d, c, o);
  if (!o->failed) dr_rsec_flight(d, c, o, buf); /* thrust scenarios only */
  /* no ground contact: the impact sections do not apply (one sentence each, no empty panels) */
  char ng[200];
  snprintf(ng, sizeof ng, "Does not apply: no trial touched the ground (%s).",
           c->no_ground && c->config_resolved && strstr(c->config_resolved, "\nground.enabled: false")
               ? "`ground.enabled: false`"
               : "every `first_contact_part` is none");
  if (c->no_ground) {
    dr_doc_heading(d, 2, dr_rsec_titles[2]);
    dr_doc_para(d, "%s", ng);
    dr_doc_heading(d, 2, dr_rsec_titles[3]);
    dr_doc_para(d, "%s", ng);
  } else {
    if (!o->failed) dr_rsec_loads(d, c, o, buf);
    if (!o->failed) dr_rsec_worst(d, c, o); /* report_worst.c */
    if (!o->failed) dr_rsec_tilt(d, c, o, buf);
  }
  if (!o->failed) dr_rsec_timeseries(d, c, o);
  if (c->no_ground) {
    dr_doc_heading(d, 2, dr_rsec_titles[5]);
    dr_doc_para(d, "%s", ng);
  } else {
    if (!o->failed) dr_rsec_scatter(d, c, o);
    if (!o->failed) dr_report_sec_gear(d, c, o); /* report_gear.c */
  }
  if (c->flight || c->no_ground) {
    /* the paper's Table 3 compares free-fall drops onto the ground */
    dr_doc_heading(d, 2, dr_rsec_titles[6]);
    dr_doc_para(d, "Does not apply: the paper's Table 3 compares free-fall drops onto the ground, and this campaign %s.",
                c->flight ? "flies under the flight controller until a failure (`flight.enabled: true`)"
                          : "has no ground contact");
  } else if (!o->failed) {
    dr_rsec_paper(d, c, paper, buf);
  }
  if (!o->failed) dr_rsec_films(d, c, film); /* rendered by report_film.c */
  free(buf);
  if (d->oom && !o->failed) {
    snprintf(o->err, sizeof o->err, "%s: out of memory building the report", o->dir);
    return -1;
  }
  return o->failed ? -1 : 0;
}
