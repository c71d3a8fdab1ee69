/* summary.c: the /summary tables (retention, orientation, tip-over, loads, paired): one pure
 * computation (dr_summary_compute) and the writer that lays its result out in HDF5. */
#include "summary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_assert.h"
#include "outcomes.h"
#include "result.h"

#define Z95 1.959963984540054

/* value of a scalar column as double (I32 or F64); NAN when the column is missing */
static double colv(const dr_schema *s, const void *rows, size_t i, int col) {
  if (col < 0) return NAN;
  if (s->cols[col].type == DR_COL_I32) return *dr_row_i32(s, (void *)rows, i, col);
  return *dr_row_f64(s, (void *)rows, i, col);
}

static double at(const double *col, size_t i, double dflt) { return col ? col[i] : dflt; }

/* the retention rule of summary.h: the `retained` value when the column exists, else the
 * max_tilt fallback (NaN: not retained) */
static int retained_rule(int has_retained, double retained, double max_tilt) {
  if (has_retained) return retained == retained && retained != 0;
  return max_tilt < DR_SUMMARY_FALLBACK_TILT;
}

int dr_summary_input_retained(const dr_summary_input *in, size_t i) {
  return retained_rule(in->retained != NULL, at(in->retained, i, NAN), at(in->max_tilt, i, NAN));
}

int dr_summary_retained(const dr_schema *s, const void *rows, size_t i) {
  int c = dr_schema_find(s, "retained");
  return retained_rule(c >= 0, colv(s, rows, i, c), c >= 0 ? NAN : colv(s, rows, i, dr_schema_find(s, "max_tilt")));
}

const char *dr_summary_criterion(const dr_schema *s) {
  if (dr_schema_find(s, "retained") >= 0) return "result field 'retained' is true";
  return "max_tilt < 30 deg (fallback: the results have no 'retained' field)";
}

/* ------------------------------------------------------------ the computation */

/* a total order on group keys: numbers ascending, NaN last and equal to itself */
static int cmp_key(double a, double b) {
  int na = a != a, nb = b != b;
  if (na || nb) return na - nb;
  return (a > b) - (a < b);
}

static int cmp_double(const void *pa, const void *pb) {
  return cmp_key(*(const double *)pa, *(const double *)pb);
}

typedef struct group_key {
  double height, mode;
} group_key;

static int cmp_group(const void *pa, const void *pb) {
  const group_key *a = pa, *b = pb;
  int c = cmp_key(a->height, b->height);
  return c ? c : cmp_key(a->mode, b->mode);
}

static int is_ok(const dr_summary_input *in, size_t i) { return in->status[i] == DR_STATUS_OK; }

/* distinct sorted values of col (dflt when NULL) into out (room for n); returns the count */
static size_t distinct(const double *col, double dflt, size_t n, double *out) {
  for (size_t i = 0; i < n; i++) out[i] = at(col, i, dflt);
  qsort(out, n, sizeof *out, cmp_double);
  size_t k = 0;
  for (size_t i = 0; i < n; i++)
    if (k == 0 || cmp_key(out[k - 1], out[i]) != 0) out[k++] = out[i];
  return k;
}

static void wilson95(int k, int n, double *rate, double *lo, double *hi) {
  *rate = n ? (double)k / n : NAN;
  dr_wilson_interval(k, n, Z95, lo, hi);
}

static int compute_groups(const dr_summary_input *in, dr_summary *out) {
  size_t n = in->n;
  group_key *g = malloc((n ? n : 1) * sizeof *g);
  if (!g) return -1;
  for (size_t i = 0; i < n; i++) g[i] = (group_key){at(in->height, i, NAN), at(in->mode, i, 0.0)};
  qsort(g, n, sizeof *g, cmp_group);
  size_t k = 0;
  for (size_t i = 0; i < n; i++)
    if (k == 0 || cmp_group(&g[k - 1], &g[i]) != 0) g[k++] = g[i];
  out->group = calloc(k ? k : 1, sizeof *out->group);
  if (!out->group) {
    free(g);
    return -1;
  }
  out->ngroups = k;
  for (size_t j = 0; j < k; j++) {
    out->group[j].height = g[j].height;
    out->group[j].mode = g[j].mode;
  }
  for (size_t i = 0; i < n; i++) {
    group_key key = {at(in->height, i, NAN), at(in->mode, i, 0.0)};
    group_key *hit = bsearch(&key, g, k, sizeof *g, cmp_group);
    dr_summary_group *e = &out->group[hit - g];
    if (!is_ok(in, i)) {
      e->n_failed++;
      continue;
    }
    e->n++;
    e->retained += dr_summary_input_retained(in, i);
    double ov = at(in->orientation, i, DR_ORIENT_NONE);
    int o = ov >= 0 && ov < DR_SUMMARY_NORIENT ? (int)ov : DR_ORIENT_NONE;
    e->orient[o]++;
    if (in->tipped_over && in->orientation && o == DR_ORIENT_UPRIGHT) {
      dr_tip_state ts = dr_tip_state_of(in->tipped_over[i]);
      if (ts == DR_TIP_UNDETERMINED) e->tip_not_rested++;
      else {
        e->tip_n++;
        e->tipped += ts == DR_TIP_TIPPED;
      }
    }
  }
  for (size_t j = 0; j < k; j++) {
    dr_summary_group *e = &out->group[j];
    wilson95(e->retained, e->n, &e->rate, &e->wilson_lo, &e->wilson_hi);
    wilson95(e->tipped, e->tip_n, &e->tip_rate, &e->tip_lo, &e->tip_hi);
  }
  free(g);
  return 0;
}

static int compute_loads(const dr_summary_input *in, dr_summary *out) {
  size_t n = in->n;
  double *modes = malloc((n ? n : 1) * sizeof *modes), *v = malloc((n ? n : 1) * sizeof *v);
  if (!modes || !v) goto oom;
  size_t nm = distinct(in->mode, 0.0, n, modes);
  out->loads = calloc(nm ? nm * DR_NCLASS : 1, sizeof *out->loads);
  if (!out->loads) goto oom;
  size_t r = 0;
  for (size_t a = 0; a < nm; a++)
    for (int c = 0; c < DR_NCLASS; c++, r++) {
      dr_summary_loads *e = &out->loads[r];
      e->mode = modes[a];
      e->part_class = c;
      for (int which = 0; which < 2; which++) {
        const double *col = which ? in->peak_force[c] : in->impulse[c];
        size_t m = 0;
        int nok = 0;
        for (size_t i = 0; i < n; i++) {
          if (!is_ok(in, i) || cmp_key(at(in->mode, i, 0.0), modes[a]) != 0) continue;
          nok++;
          double x = at(col, i, NAN);
          if (x == x) v[m++] = x;
        }
        e->n = nok;
        *(which ? &e->peak_force : &e->impulse) = dr_sample_stats_of(v, m);
      }
    }
  out->nloads = r;
  free(modes);
  free(v);
  return 0;
oom:
  free(modes);
  free(v);
  return -1;
}

/* the pair slot of trial i: (design, draw) -> design * (maxdraw + 1) + draw; -1 without a draw */
static long pair_slot(const dr_summary_input *in, size_t i, long maxdraw) {
  double dv = at(in->draw, i, -1.0), k = at(in->design, i, 0.0);
  if (!(dv >= 0 && dv < 2147483647.0) || !(k >= 0 && k < 2147483647.0)) return -1;
  return (long)k * (maxdraw + 1) + (long)dv;
}

static int compute_pairs(const dr_summary_input *in, dr_summary *out) {
  size_t n = in->n;
  long maxdraw = -1, maxdes = 0;
  for (size_t i = 0; i < n; i++) {
    double d = at(in->draw, i, -1.0), k = at(in->design, i, 0.0);
    if (d >= 0 && d < 2147483647.0 && (long)d > maxdraw) maxdraw = (long)d;
    if (k >= 0 && k < 2147483647.0 && (long)k > maxdes) maxdes = (long)k;
  }
  size_t nd = (size_t)(maxdraw + 1) * (size_t)(maxdes + 1);
  long *off = malloc((nd ? nd : 1) * sizeof *off), *on = malloc((nd ? nd : 1) * sizeof *on);
  double *hs = malloc((nd ? nd : 1) * sizeof *hs);
  if (!off || !on || !hs) goto oom;
  for (size_t d = 0; d < nd; d++) off[d] = on[d] = -1;
  for (size_t i = 0; i < n; i++) {
    long slot = pair_slot(in, i, maxdraw);
    if (slot < 0) continue;
    size_t d = (size_t)slot;
    double dev = at(in->device, i, 0.0);
    if (dev != 0 && dev == dev) on[d] = (long)i;
    else off[d] = (long)i;
  }
  /* heights with at least one draw, ascending */
  size_t nh = 0;
  for (size_t d = 0; d < nd; d++) {
    long i = off[d] >= 0 ? off[d] : on[d];
    if (i >= 0) hs[nh++] = at(in->height, (size_t)i, NAN);
  }
  qsort(hs, nh, sizeof *hs, cmp_double);
  size_t k = 0;
  for (size_t i = 0; i < nh; i++)
    if (k == 0 || cmp_key(hs[k - 1], hs[i]) != 0) hs[k++] = hs[i];
  nh = k;
  out->pair = calloc(nh ? nh : 1, sizeof *out->pair);
  if (!out->pair) goto oom;
  out->npairs = nh;
  for (size_t r = 0; r < nh; r++) {
    dr_summary_pair *e = &out->pair[r];
    int cnt[4] = {0, 0, 0, 0}; /* both, off_only, on_only, neither */
    for (size_t d = 0; d < nd; d++) {
      long a = off[d], b = on[d], any = a >= 0 ? a : b;
      if (any < 0 || cmp_key(at(in->height, (size_t)any, NAN), hs[r]) != 0) continue;
      if (a < 0 || b < 0 || !is_ok(in, (size_t)a) || !is_ok(in, (size_t)b)) {
        e->n_unpaired++;
        continue;
      }
      int ra = dr_summary_input_retained(in, (size_t)a), rb = dr_summary_input_retained(in, (size_t)b);
      cnt[ra && rb ? 0 : ra ? 1 : rb ? 2 : 3]++;
    }
    e->height = hs[r];
    e->both = cnt[0];
    e->off_only = cnt[1];
    e->on_only = cnt[2];
    e->neither = cnt[3];
    e->n_pairs = cnt[0] + cnt[1] + cnt[2] + cnt[3];
    dr_mcnemar(cnt[1], cnt[2], &e->mcnemar_chi2, &e->mcnemar_p);
    e->delta_rate = e->n_pairs ? (double)(cnt[2] - cnt[1]) / e->n_pairs : NAN;
  }
  free(off);
  free(on);
  free(hs);
  return 0;
oom:
  free(off);
  free(on);
  free(hs);
  return -1;
}

dr_rc dr_summary_compute(const dr_summary_input *in, int paired, dr_summary *out) {
  DR_ASSERT(in && out && (in->n == 0 || in->status));
  memset(out, 0, sizeof *out);
  out->has_tipover = in->tipped_over && in->orientation;
  out->retained_fallback = !in->retained;
  if (compute_groups(in, out) || compute_loads(in, out) || (paired && compute_pairs(in, out))) {
    dr_summary_free(out);
    return DR_FAIL;
  }
  return DR_OK;
}

void dr_summary_free(dr_summary *s) {
  if (!s) return;
  free(s->group);
  free(s->loads);
  free(s->pair);
  memset(s, 0, sizeof *s);
}

/* the input's columns, in the order of this list (slot, /trials name) */
enum { IN_STATUS, IN_HEIGHT, IN_MODE, IN_RETAINED, IN_MAX_TILT, IN_ORIENT, IN_TIPPED, IN_DRAW, IN_DEVICE,
       IN_DESIGN, IN_IMPULSE, IN_PEAK = IN_IMPULSE + DR_NCLASS, IN_N = IN_PEAK + DR_NCLASS };

_Static_assert(IN_N == DR_SUMMARY_NCOLS, "summary.h's DR_SUMMARY_NCOLS counts the input slots");

dr_rc dr_summary_cols_init(dr_summary_cols *sc, const dr_schema *s, size_t n) {
  static const char *const names[IN_IMPULSE] = {"status", "cfg_release_height", "cfg_controller_mode",
                                                "retained", "max_tilt", "orientation_at_impact",
                                                "tipped_over", "draw", "device", "design"};
  size_t used = 0;
  memset(sc, 0, sizeof *sc);
  for (int k = 0; k < IN_N; k++) {
    char buf[64];
    const char *name = names[k < IN_IMPULSE ? k : 0];
    if (k >= IN_IMPULSE) {
      int c = (k - IN_IMPULSE) % DR_NCLASS;
      snprintf(buf, sizeof buf, "loads_%s_%s", dr_class_names[c], k >= IN_PEAK ? "peak_force" : "impulse");
      name = buf;
    }
    sc->col[k] = dr_schema_find(s, name);
    if (sc->col[k] >= 0 && s->cols[sc->col[k]].count != 1) sc->col[k] = -1; /* scalars only */
    used += sc->col[k] >= 0;
  }
  sc->in.n = n;
  sc->block = malloc((used && n ? used * n : 1) * sizeof *sc->block);
  if (!sc->block) return DR_FAIL;
  size_t b = 0;
  for (int k = 0; k < IN_N; k++) sc->dst[k] = sc->col[k] < 0 ? NULL : sc->block + b++ * n;
  dr_summary_input *in = &sc->in;
  double *const *slot = sc->dst;
  in->status = slot[IN_STATUS];
  in->height = slot[IN_HEIGHT];
  in->mode = slot[IN_MODE];
  in->retained = slot[IN_RETAINED];
  in->max_tilt = slot[IN_MAX_TILT];
  in->orientation = slot[IN_ORIENT];
  in->tipped_over = slot[IN_TIPPED];
  in->draw = slot[IN_DRAW];
  in->device = slot[IN_DEVICE];
  in->design = slot[IN_DESIGN];
  for (int c = 0; c < DR_NCLASS; c++) {
    in->impulse[c] = slot[IN_IMPULSE + c];
    in->peak_force[c] = slot[IN_PEAK + c];
  }
  return DR_OK;
}

void dr_summary_cols_put(dr_summary_cols *sc, const dr_schema *s, const void *rows, size_t start, size_t count) {
  DR_ASSERT(sc && start + count <= sc->in.n);
  for (int k = 0; k < IN_N; k++) {
    if (!sc->dst[k]) continue;
    double *col = sc->dst[k] + start;
    for (size_t i = 0; i < count; i++) col[i] = colv(s, rows, i, sc->col[k]);
  }
}

void dr_summary_cols_free(dr_summary_cols *sc) {
  if (!sc) return;
  free(sc->block);
  memset(sc, 0, sizeof *sc);
}

dr_rc dr_summary_input_from_rows(const dr_schema *s, const void *rows, size_t n, dr_summary_input *in,
                                 double **cols) {
  dr_summary_cols sc;
  dr_rc rc = dr_summary_cols_init(&sc, s, n);
  *cols = sc.block;
  if (rc != DR_OK) {
    memset(in, 0, sizeof *in);
    return rc;
  }
  dr_summary_cols_put(&sc, s, rows, 0, n);
  *in = sc.in;
  return DR_OK;
}

/* ------------------------------------------------------------ the writer */

static int add(dr_schema *t, const char *name, int type, const char *unit, const char *doc) {
  return dr_schema_add(t, name, type, 1, unit, doc);
}

/* the values of one table row, in the order of its columns */
typedef struct row_vals {
  int nc;
  double v[16];
} row_vals;

static void put(row_vals *r, double v) { r->v[r->nc++] = v; }

/* the rows of one /summary table: row(k) fills the values of row k */
typedef void (*row_fn)(const dr_summary *sm, size_t k, row_vals *r);

/* builds /summary/<name> of nrows rows with the columns already in t, and writes it */
static int write_rows(dr_h5 *h, const char *name, dr_schema *t, const dr_summary *sm, size_t nrows, row_fn row,
                      char *err, size_t errlen) {
  dr_schema_finish(t);
  void *out = calloc(nrows ? nrows : 1, t->row_size);
  if (!out) {
    snprintf(err, errlen, "%s: out of memory computing /summary/%s", dr_h5_path(h), name);
    return -1;
  }
  for (size_t k = 0; k < nrows; k++) {
    row_vals r = {0, {0}};
    row(sm, k, &r);
    DR_ASSERT(r.nc == t->ncols);
    for (int c = 0; c < t->ncols; c++) {
      if (t->cols[c].type == DR_COL_I32) *dr_row_i32(t, out, k, c) = (int)r.v[c];
      else *dr_row_f64(t, out, k, c) = r.v[c];
    }
  }
  int rc = dr_h5_write_summary_table(h, name, t, out, nrows, err, errlen);
  free(out);
  return rc;
}

static void row_retention(const dr_summary *sm, size_t k, row_vals *r) {
  const dr_summary_group *g = &sm->group[k];
  double v[8] = {g->height, g->mode, g->n, g->retained, g->rate, g->wilson_lo, g->wilson_hi, g->n_failed};
  for (int c = 0; c < 8; c++) put(r, v[c]);
}

static void row_orientation(const dr_summary *sm, size_t k, row_vals *r) {
  const dr_summary_group *g = &sm->group[k];
  double v[8] = {g->height, g->mode, g->n, g->orient[DR_ORIENT_UPRIGHT], g->orient[DR_ORIENT_SIDE],
                 g->orient[DR_ORIENT_INVERTED], g->orient[DR_ORIENT_NONE], g->n_failed};
  for (int c = 0; c < 8; c++) put(r, v[c]);
}

static void row_tipover(const dr_summary *sm, size_t k, row_vals *r) {
  const dr_summary_group *g = &sm->group[k];
  double v[8] = {g->height, g->mode, g->tip_n, g->tipped, g->tip_rate, g->tip_lo, g->tip_hi, g->tip_not_rested};
  for (int c = 0; c < 8; c++) put(r, v[c]);
}

static void row_loads(const dr_summary *sm, size_t k, row_vals *r) {
  const dr_summary_loads *e = &sm->loads[k];
  const dr_sample_stats *st[2] = {&e->impulse, &e->peak_force};
  put(r, e->mode);
  put(r, e->part_class);
  for (int w = 0; w < 2; w++) {
    put(r, st[w]->mean);
    put(r, st[w]->p50);
    put(r, st[w]->p95);
    put(r, st[w]->max);
  }
  put(r, e->n);
}

static void row_paired(const dr_summary *sm, size_t k, row_vals *r) {
  const dr_summary_pair *e = &sm->pair[k];
  double v[10] = {e->height, e->n_pairs, e->both, e->off_only, e->on_only, e->neither,
                  e->mcnemar_chi2, e->mcnemar_p, e->delta_rate, e->n_unpaired};
  for (int c = 0; c < 10; c++) put(r, v[c]);
}

/* release_height, mode, n, <k_name>, rate, Wilson interval, <other_name> */
static void rate_columns(dr_schema *t, const char *doc_n, const char *k_name, const char *doc_k,
                         const char *doc_rate, const char *other_name, const char *doc_other) {
  dr_schema_init(t);
  add(t, "release_height", DR_COL_F64, "m", "release height of the group (cfg_release_height)");
  add(t, "mode", DR_COL_I32, "-", "controller.mode of the group (DR_MODE_*: 0 off .. 3 roll_pitch)");
  add(t, "n", DR_COL_I32, "-", doc_n);
  add(t, k_name, DR_COL_I32, "-", doc_k);
  add(t, "rate", DR_COL_F64, "-", doc_rate);
  add(t, "wilson_lo", DR_COL_F64, "-", "95 % Wilson score interval, lower end");
  add(t, "wilson_hi", DR_COL_F64, "-", "95 % Wilson score interval, upper end");
  add(t, other_name, DR_COL_I32, "-", doc_other);
}

static int write_tables(dr_h5 *h, const dr_summary *sm, dr_schema *t, char *err, size_t errlen) {
  rate_columns(t, "trials with status ok", "retained", "of which retained (see /summary retention_criterion)",
               "retained / n (NaN when n = 0)", "n_failed", "trials of the group with status != ok (not counted)");
  if (write_rows(h, "retention", t, sm, sm->ngroups, row_retention, err, errlen)) return -1;

  dr_schema_init(t);
  add(t, "release_height", DR_COL_F64, "m", "release height of the group");
  add(t, "mode", DR_COL_I32, "-", "controller.mode of the group (DR_MODE_*)");
  add(t, "n", DR_COL_I32, "-", "trials with status ok");
  add(t, "upright", DR_COL_I32, "-", "orientation_at_impact = upright");
  add(t, "side", DR_COL_I32, "-", "orientation_at_impact = side");
  add(t, "inverted", DR_COL_I32, "-", "orientation_at_impact = inverted");
  add(t, "none", DR_COL_I32, "-", "orientation_at_impact = none (no contact)");
  add(t, "n_failed", DR_COL_I32, "-", "trials of the group with status != ok (not counted)");
  if (write_rows(h, "orientation", t, sm, sm->ngroups, row_orientation, err, errlen)) return -1;

  if (sm->has_tipover) { /* a file from before rest detection has none */
    rate_columns(t, "trials with status ok, upright at first contact, that came to rest", "tipped",
                 "of which tipped over (tilt at rest above metrics.upright_tilt)", "tipped / n (NaN when n = 0)",
                 "n_not_rested", "upright at first contact but still moving at sim.after_contact (not counted)");
    if (write_rows(h, "tipover", t, sm, sm->ngroups, row_tipover, err, errlen)) return -1;
  }

  dr_schema_init(t);
  add(t, "mode", DR_COL_I32, "-", "controller.mode (DR_MODE_*)");
  add(t, "class", DR_COL_I32, "-", "part class 0 hub, 1 arm, 2 motor, 3 gear, 4 stage");
  add(t, "impulse_mean", DR_COL_F64, "N s", "mean ground impulse on the class (loads.<class>.impulse)");
  add(t, "impulse_p50", DR_COL_F64, "N s", "median impulse");
  add(t, "impulse_p95", DR_COL_F64, "N s", "95th percentile impulse");
  add(t, "impulse_max", DR_COL_F64, "N s", "largest impulse");
  add(t, "peak_force_mean", DR_COL_F64, "N", "mean peak force (loads.<class>.peak_force)");
  add(t, "peak_force_p50", DR_COL_F64, "N", "median peak force");
  add(t, "peak_force_p95", DR_COL_F64, "N", "95th percentile peak force");
  add(t, "peak_force_max", DR_COL_F64, "N", "largest peak force");
  add(t, "n", DR_COL_I32, "-", "trials with status ok in this mode");
  if (write_rows(h, "loads", t, sm, sm->nloads, row_loads, err, errlen)) return -1;

  if (!sm->pair) return 0;
  dr_schema_init(t);
  add(t, "release_height", DR_COL_F64, "m", "release height");
  add(t, "n_pairs", DR_COL_I32, "-", "draws with both the device-off and device-on trial ok");
  add(t, "both", DR_COL_I32, "-", "retained with the device off and on");
  add(t, "off_only", DR_COL_I32, "-", "b: retained off, lost on");
  add(t, "on_only", DR_COL_I32, "-", "c: lost off, retained on");
  add(t, "neither", DR_COL_I32, "-", "lost off and on");
  add(t, "mcnemar_chi2", DR_COL_F64, "-", "McNemar chi-square with continuity correction");
  add(t, "mcnemar_p", DR_COL_F64, "-", "exact two-sided McNemar (binomial) p-value");
  add(t, "delta_rate", DR_COL_F64, "-", "retention rate on - off over the pairs, (c - b) / n_pairs");
  add(t, "n_unpaired", DR_COL_I32, "-", "draws of this height without two ok trials");
  return write_rows(h, "paired", t, sm, sm->npairs, row_paired, err, errlen);
}

dr_rc dr_summary_write_input(dr_h5 *h, const dr_schema *s, const dr_summary_input *in, int paired, char *err,
                             size_t errlen) {
  dr_summary sm;
  dr_schema *t = malloc(sizeof *t);
  int rc = -1;
  if (!t || dr_summary_compute(in, paired, &sm) != 0) {
    snprintf(err, errlen, "%s: out of memory computing /summary", dr_h5_path(h));
    goto done;
  }
  rc = write_tables(h, &sm, t, err, errlen);
  dr_summary_free(&sm);
  if (rc == 0 &&
      (dr_h5_write_attr_str(h, "/summary", "retention_criterion", dr_summary_criterion(s), err, errlen) ||
       dr_h5_write_attr_f64(h, "/summary", "confidence", 0.95, err, errlen) ||
       dr_h5_write_attr_str(h, "/summary", "counted", "rows with status ok only (n); others in n_failed",
                            err, errlen)))
    rc = -1;
done:
  free(t);
  return rc == 0 ? DR_OK : DR_FAIL;
}

dr_rc dr_summary_write(dr_h5 *h, const dr_schema *s, const void *rows, size_t n, int paired,
                       char *err, size_t errlen) {
  dr_summary_input in;
  double *cols = NULL;
  if (dr_summary_input_from_rows(s, rows, n, &in, &cols) != 0) {
    free(cols);
    snprintf(err, errlen, "%s: out of memory computing /summary", dr_h5_path(h));
    return DR_FAIL;
  }
  dr_rc rc = dr_summary_write_input(h, s, &in, paired, err, errlen);
  free(cols);
  return rc;
}
