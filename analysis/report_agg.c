/* report_agg.c: groups of trials (device off / on), the meaning of /summary's `mode`
 * column, pooled counts, and the tables recomputed from /trials when /summary lacks
 * them (labelled "computed from /trials" in the report). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report_impl.h"
#include "stats.h"
#include "summary.h"

#define Z95 1.959963984540054

static double tv(const dr_rcampaign *c, int rc, size_t i) { return c->tr.c[rc] ? c->tr.c[rc][i] : NAN; }

static int ok_trial(const dr_rcampaign *c, size_t i) { return tv(c, DR_RC_STATUS, i) == 0.0; }

size_t dr_rgather(const dr_rcampaign *c, int rc, int g, double *out) {
  size_t m = 0;
  if (!c->tr.c[rc] || !c->grp) return 0;
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0 || (g >= 0 && c->grp[i] != g)) continue;
    double v = c->tr.c[rc][i];
    if (isfinite(v)) out[m++] = v;
  }
  return m;
}

dr_rstat dr_rstat_of(double *v, size_t n) { return dr_sample_stats_of(v, n); }

int dr_rmode_device(const dr_rcampaign *c, double mode) {
  if (c->summary_mode_is_device) return mode != 0.0;
  if (c->tr.c[DR_RC_MODE] && c->tr.c[DR_RC_DEVICE])
    for (size_t i = 0; i < c->tr.n; i++)
      if (c->tr.c[DR_RC_MODE][i] == mode) return c->tr.c[DR_RC_DEVICE][i] != 0.0;
  return mode >= 2.0;
}

void dr_rmode_label(const dr_rcampaign *c, double mode, char *buf, size_t len) {
  int dev = dr_rmode_device(c, mode);
  if (c->summary_mode_is_device) {
    snprintf(buf, len, "device %s", dev ? "on" : "off");
    return;
  }
  int m = (int)mode;
  if (mode == m && m >= 0 && m < 4)
    snprintf(buf, len, "%s (device %s)", dr_report_mode_names[m], dev ? "on" : "off");
  else
    snprintf(buf, len, "mode %g (device %s)", mode, dev ? "on" : "off");
}

/* the `mode` key of trial i as the summary tables use it */
static double mode_key(const dr_rcampaign *c, size_t i) {
  if (c->summary_mode_is_device) return tv(c, DR_RC_DEVICE, i);
  double m = tv(c, DR_RC_MODE, i);
  return isfinite(m) ? m : tv(c, DR_RC_DEVICE, i);
}

static double height_key(const dr_rcampaign *c, size_t i) {
  double h = tv(c, DR_RC_HEIGHT, i);
  return isfinite(h) ? h : 0.0;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* does the retention table's n agree with grouping the trials by (height, key)? */
static int retention_matches(const dr_rcampaign *c, int by_device) {
  const dr_rtable *t = &c->retention;
  int ch = dr_rtable_col(t, "release_height"), cm = dr_rtable_col(t, "mode"), cn = dr_rtable_col(t, "n");
  int rc = by_device ? DR_RC_DEVICE : DR_RC_MODE;
  if (cm < 0 || cn < 0 || !c->tr.c[rc] || t->nrows == 0) return 0;
  for (size_t r = 0; r < t->nrows; r++) {
    double h = dr_rtable_get(t, r, ch), m = dr_rtable_get(t, r, cm), n = dr_rtable_get(t, r, cn);
    double all = 0, ok = 0;
    for (size_t i = 0; i < c->tr.n; i++) {
      if (c->tr.c[rc][i] != m || (ch >= 0 && isfinite(h) && height_key(c, i) != h)) continue;
      all++;
      ok += ok_trial(c, i);
    }
    if (n != all && n != ok) return 0;
  }
  return 1;
}

/* the /trials columns of one load kind per part class, in src/rig.h's class order */
#define RC_IMP_(pass, ID, name, drag, r, g, b, label) DR_RC_IMP_##ID,
#define RC_PEAK_(pass, ID, name, drag, r, g, b, label) DR_RC_PEAK_##ID,
static const int rc_impulse[DR_NPART] = {DR_PART_CLASSES(RC_IMP_, 0)};
static const int rc_peak[DR_NPART] = {DR_PART_CLASSES(RC_PEAK_, 0)};
#undef RC_IMP_
#undef RC_PEAK_

/* fills t (columns names[0..ncols)) with the rows keep() accepts of nsrc rows, row(k, out)
 * giving the values of source row k */
typedef int (*keep_fn)(const dr_summary *sm, size_t k);
typedef void (*row_fn)(const dr_summary *sm, size_t k, double *out);

static int fill_table(dr_rtable *t, int ncols, const char *const *names, const dr_summary *sm, size_t nsrc,
                      keep_fn keep, row_fn row) {
  size_t nr = 0;
  for (size_t k = 0; k < nsrc; k++) nr += keep(sm, k) != 0;
  if (dr_rtable_alloc(t, nr, ncols, names) != 0) return -1;
  t->computed = 1;
  size_t r = 0;
  double v[16];
  for (size_t k = 0; k < nsrc; k++) {
    if (!keep(sm, k)) continue;
    row(sm, k, v);
    for (int col = 0; col < ncols; col++) t->v[(size_t)col * nr + r] = v[col];
    r++;
  }
  return 0;
}

/* the report shows the groups with ok trials and a mode key */
static int keep_group(const dr_summary *sm, size_t k) { return sm->group[k].n > 0 && isfinite(sm->group[k].mode); }
static int keep_loads(const dr_summary *sm, size_t k) { return isfinite(sm->loads[k].mode); }
static int keep_pair(const dr_summary *sm, size_t k) { return sm->pair[k].n_pairs > 0; }

static void row_retention(const dr_summary *sm, size_t k, double *v) {
  const dr_summary_group *g = &sm->group[k];
  double row[7] = {g->height, g->mode, g->n, g->retained, g->rate, g->wilson_lo, g->wilson_hi};
  memcpy(v, row, sizeof row);
}

static void row_orientation(const dr_summary *sm, size_t k, double *v) {
  const dr_summary_group *g = &sm->group[k];
  double row[6] = {g->height, g->mode, g->orient[DR_ORIENT_UPRIGHT], g->orient[DR_ORIENT_SIDE],
                   g->orient[DR_ORIENT_INVERTED], g->orient[DR_ORIENT_NONE]};
  memcpy(v, row, sizeof row);
}

static void row_loads(const dr_summary *sm, size_t k, double *v) {
  const dr_summary_loads *e = &sm->loads[k];
  double row[10] = {e->mode, e->part_class, e->impulse.mean, e->impulse.p50, e->impulse.p95, e->impulse.max,
                    e->peak_force.mean, e->peak_force.p50, e->peak_force.p95, e->peak_force.max};
  memcpy(v, row, sizeof row);
}

static void row_paired(const dr_summary *sm, size_t k, double *v) {
  const dr_summary_pair *e = &sm->pair[k];
  double row[9] = {e->height, e->n_pairs, e->both, e->off_only, e->on_only, e->neither,
                   e->mcnemar_chi2, e->mcnemar_p, e->delta_rate};
  memcpy(v, row, sizeof row);
}

/* the tables /summary lacks, from dr_summary_compute (montecarlo/summary.h) over the trials
 * with the report's keys: the height (0 when not finite), the mode key (mode_key), and for
 * the pairs the device group of the figures */
static int compute_tables(dr_rcampaign *c, size_t nm) {
  static const char *const n_ret[7] = {"release_height", "mode", "n", "retained", "rate", "wilson_lo", "wilson_hi"};
  static const char *const n_ori[6] = {"release_height", "mode", "upright", "side", "inverted", "none"};
  static const char *const n_loads[10] = {"mode", "class", "impulse_mean", "impulse_p50",
                                          "impulse_p95", "impulse_max", "peak_force_mean",
                                          "peak_force_p50", "peak_force_p95", "peak_force_max"};
  static const char *const n_pair[9] = {"release_height", "n_pairs", "both", "off_only", "on_only",
                                        "neither", "mcnemar_chi2", "mcnemar_p", "delta_rate"};
  int want_ret = !c->retention.present && c->tr.c[DR_RC_RETAINED] && nm > 0;
  int want_ori = !c->orientation.present && c->tr.c[DR_RC_ORIENT] && nm > 0;
  int want_loads = !c->loads.present && c->tr.c[DR_RC_IMP_HUB] && nm > 0;
  int want_pair = !c->paired.present && c->tr.c[DR_RC_RETAINED] && c->tr.c[DR_RC_DRAW] && c->grouped;
  if (!want_ret && !want_ori && !want_loads && !want_pair) return 0;
  size_t n = c->tr.n;
  double *keys = malloc((n ? n : 1) * 3 * sizeof *keys);
  if (!keys) return -1;
  double *hk = keys, *mk = keys + n, *dev = keys + 2 * n;
  for (size_t i = 0; i < n; i++) {
    hk[i] = height_key(c, i);
    mk[i] = mode_key(c, i);
    double d = tv(c, DR_RC_DEVICE, i), m = tv(c, DR_RC_MODE, i);
    dev[i] = c->grp[i] >= 0 ? c->grp[i] : isfinite(d) ? d != 0.0 : isfinite(m) ? m >= 2.0 : 0;
  }
  dr_summary_input in = {0};
  in.n = n;
  in.status = c->tr.c[DR_RC_STATUS];
  in.height = hk;
  in.mode = mk;
  in.retained = c->tr.c[DR_RC_RETAINED];
  in.max_tilt = c->tr.c[DR_RC_MAX_TILT];
  in.orientation = c->tr.c[DR_RC_ORIENT];
  in.draw = c->tr.c[DR_RC_DRAW];
  in.device = dev;
  in.design = c->tr.c[DR_RC_DESIGN];
  for (int p = 0; p < DR_NPART; p++) {
    in.impulse[p] = c->tr.c[rc_impulse[p]];
    in.peak_force[p] = c->tr.c[rc_peak[p]];
  }
  dr_summary sm;
  int rc = dr_summary_compute(&in, want_pair, &sm);
  free(keys);
  if (rc != 0) return -1;
  if (want_ret) rc |= fill_table(&c->retention, 7, n_ret, &sm, sm.ngroups, keep_group, row_retention);
  if (want_ori) rc |= fill_table(&c->orientation, 6, n_ori, &sm, sm.ngroups, keep_group, row_orientation);
  if (want_loads) rc |= fill_table(&c->loads, 10, n_loads, &sm, sm.nloads, keep_loads, row_loads);
  if (want_pair) rc |= fill_table(&c->paired, 9, n_pair, &sm, sm.npairs, keep_pair, row_paired);
  dr_summary_free(&sm);
  return rc ? -1 : 0;
}

double dr_rpeak_total(const dr_rcampaign *c, size_t i, int *part) {
  double best = NAN;
  int bp = -1;
  for (int p = 0; p < DR_NPART; p++) {
    double v = tv(c, rc_peak[p], i);
    if (isfinite(v) && (!isfinite(best) || v > best)) {
      best = v;
      bp = p;
    }
  }
  if (part) *part = bp;
  return best;
}

int dr_rarmset_present(const dr_rcampaign *c) {
  return c->tr.c[DR_RC_IMP_ARM] || c->tr.c[DR_RC_IMP_MOTOR] || c->tr.c[DR_RC_IMP_PROP];
}

double dr_rarmset_impulse(const dr_rcampaign *c, size_t i) {
  static const int rcs[3] = {DR_RC_IMP_ARM, DR_RC_IMP_MOTOR, DR_RC_IMP_PROP};
  double sum = 0.0;
  int any = 0;
  for (int k = 0; k < 3; k++) {
    if (!c->tr.c[rcs[k]]) continue;
    double v = c->tr.c[rcs[k]][i];
    if (!isfinite(v)) return NAN;
    sum += v;
    any = 1;
  }
  return any ? sum : NAN;
}

int dr_rarmset_any_load(const dr_rcampaign *c) {
  for (size_t i = 0; i < c->tr.n; i++) {
    if (c->grp[i] < 0) continue;
    double v = dr_rarmset_impulse(c, i);
    if (isfinite(v) && v != 0.0) return 1;
  }
  return 0;
}

/* the number in "key: value  # comment" of a resolved config text, NAN when absent */
int dr_rconfig_str(const char *text, const char *key, char *buf, size_t len) {
  if (len) buf[0] = '\0';
  if (!text) return -1;
  size_t kl = strlen(key);
  for (const char *p = text; (p = strstr(p, key)) != NULL; p += kl) {
    if (p != text && p[-1] != '\n') continue; /* the whole key at the start of a line */
    if (p[kl] != ':') continue;
    const char *q = p + kl + 1;
    while (*q == ' ' || *q == '\t') q++;
    size_t n = strcspn(q, "\n#");
    while (n > 0 && (q[n - 1] == ' ' || q[n - 1] == '\t' || q[n - 1] == '\r')) n--;
    snprintf(buf, len, "%.*s", (int)n, q);
    /* a number in its shortest form ("3e+01" -> "30"), as a reader writes it */
    char *end;
    double v = strtod(buf, &end);
    if (buf[0] && end != buf && *end == '\0' && isfinite(v)) snprintf(buf, len, "%.10g", v);
    return 0;
  }
  return -1;
}

double dr_rconfig_num(const char *text, const char *key) {
  char b[64], *end;
  if (dr_rconfig_str(text, key, b, sizeof b) != 0 || !b[0]) return NAN;
  double v = strtod(b, &end);
  return end != b ? v : NAN;
}

/* release-height classes (dr_hbins) and the per-trial class */
static int derive_hbins(dr_rcampaign *c) {
  dr_hbins *b = &c->hb;
  size_t n = c->tr.n;
  memset(b, 0, sizeof *b);
  c->hbin = malloc(n ? n : 1);
  double *h = malloc((n ? n : 1) * sizeof *h);
  if (!c->hbin || !h) {
    free(h);
    return -1;
  }
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    c->hbin[i] = -1;
    double x = tv(c, DR_RC_HEIGHT, i);
    if (isfinite(x)) h[m++] = x;
  }
  qsort(h, m, sizeof *h, cmp_double);
  size_t u = 0;
  for (size_t i = 0; i < m; i++) u += i == 0 || h[i] != h[i - 1];
  b->ndistinct = u;
  if (m == 0) {
    free(h);
    return 0;
  }
  if (u <= DR_HBIN_DISCRETE) {
    for (size_t i = 0; i < m; i++)
      if (i == 0 || h[i] != h[i - 1]) {
        b->lo[b->n] = b->hi[b->n] = h[i];
        snprintf(b->label[b->n], sizeof b->label[b->n], "%g m", h[i]);
        b->n++;
      }
  } else { /* quantile bins: edges at the k/K quantiles, merged when they coincide */
    b->continuous = 1;
    double e[DR_HBIN_QUANTILE + 1];
    int ne = 0;
    for (int k = 0; k <= DR_HBIN_QUANTILE; k++) {
      double q = dr_quantile_sorted(h, m, (double)k / DR_HBIN_QUANTILE);
      if (ne == 0 || q > e[ne - 1]) e[ne++] = q;
    }
    if (ne == 1) e[ne++] = e[0];
    for (int k = 0; k + 1 < ne; k++) {
      b->lo[b->n] = e[k];
      b->hi[b->n] = e[k + 1];
      snprintf(b->label[b->n], sizeof b->label[b->n], "%.4g-%.4g m", e[k], e[k + 1]);
      b->n++;
    }
  }
  for (size_t i = 0; i < n; i++) {
    double x = tv(c, DR_RC_HEIGHT, i);
    if (!isfinite(x)) continue;
    for (int k = 0; k < b->n; k++) {
      /* discrete: equal; bins: [lo, hi), the last one [lo, hi] */
      int in = b->continuous ? x >= b->lo[k] && (x < b->hi[k] || (k == b->n - 1 && x <= b->hi[k]))
                             : x == b->lo[k];
      if (in) {
        c->hbin[i] = (signed char)k;
        break;
      }
    }
  }
  free(h);
  return 0;
}

static void derive_cells(dr_rcampaign *c) {
  memset(c->cell, 0, sizeof c->cell);
  for (size_t i = 0; i < c->tr.n; i++) {
    int g = c->grp[i];
    int k = c->hb.n ? c->hbin[i] : 0;
    if (g < 0 || k < 0) continue;
    dr_hcell *e = &c->cell[k][g];
    e->n++;
    e->retained += tv(c, DR_RC_RETAINED, i) != 0.0 && isfinite(tv(c, DR_RC_RETAINED, i));
    if (c->tr.c[DR_RC_TIPPED]) {
      dr_tip_state t = dr_tip_state_of(tv(c, DR_RC_TIPPED, i));
      e->n_tip += t != DR_TIP_UNDETERMINED;
      e->tipped += t == DR_TIP_TIPPED;
      e->tip_undet += t == DR_TIP_UNDETERMINED;
    }
    e->rested += tv(c, DR_RC_RESTED, i) != 0.0 && isfinite(tv(c, DR_RC_RESTED, i));
  }
  for (int k = 0; k < DR_HBIN_MAX; k++)
    for (int g = 0; g < 2; g++) {
      dr_hcell *e = &c->cell[k][g];
      dr_wilson_interval((int)e->retained, (int)e->n, Z95, &e->ret_lo, &e->ret_hi);
      dr_wilson_interval((int)e->tipped, (int)e->n_tip, Z95, &e->tip_lo, &e->tip_hi);
    }
}

int dr_rcampaign_derive(dr_rcampaign *c) {
  size_t n = c->tr.n;
  c->grp = malloc(n ? n : 1);
  if (!c->grp) return -1;
  c->grouped = c->tr.c[DR_RC_DEVICE] || c->tr.c[DR_RC_MODE];
  c->gcount[0] = c->gcount[1] = 0;
  memset(c->status_count, 0, sizeof c->status_count);
  for (size_t i = 0; i < n; i++) {
    double st = tv(c, DR_RC_STATUS, i);
    int s = st >= 0 && st <= 3 && st == (int)st ? (int)st : 4;
    c->status_count[s]++;
    if (s != 0) {
      c->grp[i] = -1;
      continue;
    }
    double d = tv(c, DR_RC_DEVICE, i), m = tv(c, DR_RC_MODE, i);
    int g = isfinite(d) ? d != 0.0 : isfinite(m) ? m >= 2.0 : 0;
    c->grp[i] = (signed char)g;
    c->gcount[g]++;
  }
  /* group labels: the controller mode when a group has a single one */
  for (int g = 0; g < 2; g++) {
    double mode = NAN;
    int unique = c->tr.c[DR_RC_MODE] != NULL;
    for (size_t i = 0; i < n && unique; i++) {
      if (c->grp[i] != g) continue;
      double m = c->tr.c[DR_RC_MODE][i];
      if (isnan(mode)) mode = m;
      else if (m != mode) unique = 0;
    }
    int mi = (int)mode;
    /* without a per-trial mode: the file's own setting (campaign.device_mode for the device-on
       half of a paired campaign, else controller.mode), never a guess */
    char cm[32] = "";
    if (c->gcount[g] == 0) {
      /* an empty group: no mode to name */
    } else if (!(unique && isfinite(mode))) {
      char paired[16] = "";
      dr_rconfig_str(c->campaign_resolved, "campaign.paired", paired, sizeof paired);
      if (g == 1 && !strcmp(paired, "true")) dr_rconfig_str(c->campaign_resolved, "campaign.device_mode", cm, sizeof cm);
      else if (g == 0 && !strcmp(paired, "true")) snprintf(cm, sizeof cm, "off");
      else dr_rconfig_str(c->config_resolved, "controller.mode", cm, sizeof cm);
    } else if (mode == mi && mi >= 0 && mi < 4) {
      snprintf(cm, sizeof cm, "%s", dr_report_mode_names[mi]);
    }
    if (!c->grouped) snprintf(c->glabel[g], sizeof c->glabel[g], "all trials");
    else if (cm[0])
      snprintf(c->glabel[g], sizeof c->glabel[g], "device %s (%s)", g ? "on" : "off", cm);
    else snprintf(c->glabel[g], sizeof c->glabel[g], "device %s", g ? "on" : "off");
  }
  /* what /summary's `mode` means: the controller mode (contract), unless only the
   * device flag reproduces the stored counts */
  c->summary_mode_is_device = !c->tr.c[DR_RC_MODE] && c->tr.c[DR_RC_DEVICE];
  if (c->retention.present && c->tr.c[DR_RC_MODE] && c->tr.c[DR_RC_DEVICE] &&
      !retention_matches(c, 0) && retention_matches(c, 1))
    c->summary_mode_is_device = 1;

  size_t nm = 0; /* trials with a finite mode key */
  for (size_t i = 0; i < n; i++) nm += isfinite(mode_key(c, i)) != 0;
  int rc = compute_tables(c, nm);
  if (derive_hbins(c) != 0) return -1;
  derive_cells(c);
  c->allow_arm_moment = dr_rconfig_num(c->config_resolved, "loads.allowable_arm_moment");
  c->upright_tilt = dr_rconfig_num(c->config_resolved, "metrics.upright_tilt");
  char fe[16] = "", ge[16] = "";
  dr_rconfig_str(c->config_resolved, "flight.enabled", fe, sizeof fe);
  dr_rconfig_str(c->config_resolved, "ground.enabled", ge, sizeof ge);
  c->flight = !strcmp(fe, "true");
  long contact = 0, okn = 0;
  for (size_t i = 0; i < n; i++) {
    if (c->grp[i] < 0) continue;
    okn++;
    double fp = tv(c, DR_RC_FIRST_PART, i);
    contact += isfinite(fp) && fp >= 0 && fp < DR_NPART; /* a class, not "none" */
  }
  c->no_ground = !strcmp(ge, "false") || (c->tr.c[DR_RC_FIRST_PART] && okn > 0 && contact == 0);
  char gm[32];
  c->gear_model_cfg = dr_rconfig_str(c->config_resolved, "gear.model", gm, sizeof gm) != 0 ? -1
                      : !strcmp(gm, "compliant")                                            ? 1
                                                                                            : 0;
  return rc ? -1 : 0;
}

int dr_rpooled_retention(const dr_rcampaign *c, int device, long *n, long *retained) {
  const dr_rtable *t = &c->retention;
  int cm = dr_rtable_col(t, "mode"), cn = dr_rtable_col(t, "n"), ck = dr_rtable_col(t, "retained");
  *n = *retained = 0;
  int found = 0;
  if (cm < 0 || cn < 0 || ck < 0) return -1;
  for (size_t r = 0; r < t->nrows; r++) {
    if (dr_rmode_device(c, dr_rtable_get(t, r, cm)) != device) continue;
    *n += (long)dr_rtable_get(t, r, cn);
    *retained += (long)dr_rtable_get(t, r, ck);
    found = 1;
  }
  return found ? 0 : -1;
}

long dr_rpooled_orientation(const dr_rcampaign *c, int device, long counts[DR_NORIENT]) {
  static const char *const cols[DR_NORIENT] = {"none", "upright", "side", "inverted"};
  const dr_rtable *t = &c->orientation;
  long total = 0;
  for (int k = 0; k < DR_NORIENT; k++) counts[k] = 0;
  int cm = dr_rtable_col(t, "mode");
  if (cm < 0) return 0;
  for (size_t r = 0; r < t->nrows; r++) {
    if (dr_rmode_device(c, dr_rtable_get(t, r, cm)) != device) continue;
    for (int k = 0; k < DR_NORIENT; k++) {
      double v = dr_rtable_get(t, r, dr_rtable_col(t, cols[k]));
      if (isfinite(v)) {
        counts[k] += (long)v;
        total += (long)v;
      }
    }
  }
  return total;
}
