/* report_pairs.c: the device-off / device-on pairs of a paired campaign, from /trials.
 * A pair is the two ok trials of one (design point, dispersion draw): in a sweep file every
 * design point reuses the draws 0..n-1, so pairing by draw alone would pair trials of
 * different design points. Counted per release-height class (c->hb, the class of the
 * device-off trial) and in total, with McNemar's exact p. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "floor.h"
#include "report_impl.h"
#include "stats.h"

typedef struct {
  double design, draw;
  int device;
  size_t row;
} pkey;

static int cmp_pkey(const void *a, const void *b) {
  const pkey *x = a, *y = b;
  if (x->design != y->design) return x->design < y->design ? -1 : 1;
  if (x->draw != y->draw) return x->draw < y->draw ? -1 : 1;
  if (x->device != y->device) return x->device < y->device ? -1 : 1;
  return x->row < y->row ? -1 : x->row > y->row;
}

static void add_pair(dr_rpair_cell *e, int off, int on) {
  e->n++;
  if (off && on) e->both++;
  else if (off) e->off_only++;
  else if (on) e->on_only++;
  else e->neither++;
}

static void finish_cell(dr_rpair_cell *e) {
  e->p = NAN;
  e->delta = NAN;
  if (e->n > 0) {
    dr_mcnemar((int)e->off_only, (int)e->on_only, NULL, &e->p);
    e->delta = (double)(e->on_only - e->off_only) / (double)e->n;
  }
}

int dr_rpairs_compute(const dr_rcampaign *c, dr_rpairs *p) { return dr_rpairs_compute_col(c, DR_RC_RETAINED, p); }

int dr_rpairs_compute_col(const dr_rcampaign *c, int col, dr_rpairs *p) {
  memset(p, 0, sizeof *p);
  const double *draw = c->tr.c[DR_RC_DRAW], *dev = c->tr.c[DR_RC_DEVICE], *ret = c->tr.c[col];
  const double *des = c->tr.c[DR_RC_DESIGN];
  if (!draw || !dev || !ret || !c->grp) return 1;
  size_t n = c->tr.n, m = 0;
  pkey *k = malloc((n ? n : 1) * sizeof *k);
  if (!k) return -1;
  for (size_t i = 0; i < n; i++) {
    if (c->grp[i] < 0 || !isfinite(draw[i]) || draw[i] < 0 || !(dev[i] == 0 || dev[i] == 1)) continue;
    k[m++] = (pkey){des && isfinite(des[i]) ? des[i] : 0.0, draw[i], (int)dev[i], i};
  }
  qsort(k, m, sizeof *k, cmp_pkey);
  for (size_t a = 0; a < m;) {
    size_t b = a;
    while (b < m && k[b].design == k[a].design && k[b].draw == k[a].draw) b++;
    /* one (design, draw): a pair when it holds exactly one off and one on trial */
    /* a negative outcome is undefined (tipped_over -1: did not rest): no pair */
    if (b - a == 2 && k[a].device == 0 && k[a + 1].device == 1 && !(ret[k[a].row] < 0) && !(ret[k[a + 1].row] < 0)) {
      size_t i0 = k[a].row, i1 = k[a + 1].row;
      int off = ret[i0] != 0 && isfinite(ret[i0]), on = ret[i1] != 0 && isfinite(ret[i1]);
      int bin = c->hb.n ? c->hbin[i0] : 0;
      if (bin >= 0 && bin < DR_HBIN_MAX) add_pair(&p->bin[bin], off, on);
      add_pair(&p->all, off, on);
    } else {
      p->unpaired += (long)(b - a);
    }
    a = b;
  }
  free(k);
  for (int b = 0; b < DR_HBIN_MAX; b++) finish_cell(&p->bin[b]);
  finish_cell(&p->all);
  p->by_design = des != NULL;
  return p->all.n > 0 ? 0 : 1;
}

/* ---- the numerical floor (montecarlo/floor.h: /summary/floor) beside the paired effects ---- */

/* indexed by the codes of the /summary/floor outcome column (floor.h, its writer) */
enum { NOUT = DR_FLOOR_N };
static const char *const out_label[NOUT] = {
    [DR_FLOOR_RETAINED] = "retained", [DR_FLOOR_TIPPED] = "tipped over", [DR_FLOOR_ARMS] = "arms over allowable"};
static const int out_col[NOUT] = {
    [DR_FLOOR_RETAINED] = DR_RC_RETAINED, [DR_FLOOR_TIPPED] = DR_RC_TIPPED, [DR_FLOOR_ARMS] = DR_RC_ARMS_DAMAGED};

/* /summary/floor of c's file: flips[outcome][device], n[..]; 0 read, 1 absent, -1 unreadable */
static int read_floor(const dr_rcampaign *c, int flips[NOUT][2], int n[NOUT][2], double *dt, double *dtf) {
  dr_h5r *f = NULL;
  dr_h5r_table *t = NULL;
  char err[256];
  int rc = -1;
  memset(flips, 0, sizeof(int) * NOUT * 2);
  memset(n, 0, sizeof(int) * NOUT * 2);
  if (dr_h5r_open(c->path, &f, err, sizeof err) != DR_OK) return -1;
  if (!dr_h5r_exists(f, "/summary/floor")) {
    rc = 1;
  } else if (dr_h5r_table_open(f, "/summary/floor", &t, err, sizeof err) == DR_OK) {
    size_t m = dr_h5r_table_nrows(t);
    int *v = malloc(4 * (m ? m : 1) * sizeof *v);
    if (v && dr_h5r_column_int(t, "outcome", v, err, sizeof err) == DR_OK &&
        dr_h5r_column_int(t, "device", v + m, err, sizeof err) == DR_OK &&
        dr_h5r_column_int(t, "n", v + 2 * m, err, sizeof err) == DR_OK &&
        dr_h5r_column_int(t, "flips", v + 3 * m, err, sizeof err) == DR_OK &&
        dr_h5r_attr_f64(f, "/summary/floor", "dt", dt, err, sizeof err) == DR_OK &&
        dr_h5r_attr_f64(f, "/summary/floor", "dt_floor", dtf, err, sizeof err) == DR_OK) {
      rc = 0;
      for (size_t i = 0; i < m; i++)
        if (v[i] >= 0 && v[i] < NOUT && (v[m + i] == 0 || v[m + i] == 1)) {
          n[v[i]][v[m + i]] = v[2 * m + i];
          flips[v[i]][v[m + i]] = v[3 * m + i];
        }
    }
    free(v);
  }
  dr_h5r_table_close(t);
  dr_h5r_close(f);
  return rc;
}

void dr_rfloor_section(dr_doc *d, const dr_rcampaign *c) {
  int flips[NOUT][2], n[NOUT][2];
  double dt = NAN, dtf = NAN;
  int rf = read_floor(c, flips, n, &dt, &dtf);
  if (rf != 0) {
    dr_doc_para(d, "Numerical floor: %s, so no paired effect below is judged against it (`droprig campaign "
                "--floor` reruns the trials at sim.dt / 2 and stores it).",
                rf > 0 ? "not measured for this file (no `/summary/floor`)" : "`/summary/floor` is unreadable");
    return;
  }
  dr_doc_para(d, "Numerical floor (`/summary/floor`): the trials run again at sim.dt = %g s instead of %g s (the "
              "impact sub-step halved with it); flips = trials whose outcome differs; b / c = pairs with the outcome "
              "with the device off only / on only. A paired effect of the device is called resolved only when it moves more trials than the floor: |c - b| > flips off + flips on "
              "(each flip can move b or c by one) and the exact McNemar p < 0.05.", dtf, dt);
  const char *hh[8] = {"outcome", "pairs", "off only (b)", "on only (c)", "exact p", "floor off", "floor on",
                       "resolved"};
  dr_doc_table(d, 8, hh, "lrrrrrrl");
  for (int k = 0; k < NOUT; k++) {
    dr_rpairs pr;
    int have = c->tr.c[out_col[k]] && dr_rpairs_compute_col(c, out_col[k], &pr) == 0;
    const dr_rpair_cell *e = have ? &pr.all : NULL;
    char pb[48];
    long eff = e ? labs(e->on_only - e->off_only) : 0, fl = (long)flips[k][0] + flips[k][1];
    dr_doc_cell(d, "%s", out_label[k]);
    if (e) {
      dr_doc_cell(d, "%ld", e->n);
      dr_doc_cell(d, "%ld", e->off_only);
      dr_doc_cell(d, "%ld", e->on_only);
      dr_doc_cell(d, "%s", dr_fmt_g(pb, sizeof pb, e->p));
    } else {
      for (int j = 0; j < 4; j++) dr_doc_cell(d, "-");
    }
    dr_doc_cell(d, "%d of %d", flips[k][0], n[k][0]);
    dr_doc_cell(d, "%d of %d", flips[k][1], n[k][1]);
    if (!e) dr_doc_cell(d, "no pairs");
    else if (eff > fl && e->p < 0.05) dr_doc_cell(d, "yes: |c - b| = %ld > %ld", eff, fl);
    else dr_doc_cell(d, "no: |c - b| = %ld%s %ld%s", eff, eff > fl ? " >" : " <=", fl, eff > fl ? ", p >= 0.05" : "");
  }
}
