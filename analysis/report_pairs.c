/* report_pairs.c: the device-off / device-on pairs of a paired campaign, from /trials.
 * A pair is the two ok trials of one (design point, dispersion draw): in a sweep file every
 * design point reuses the draws 0..n-1, so pairing by draw alone would pair trials of
 * different design points. Counted per release-height class (c->hb, the class of the
 * device-off trial) and in total, with McNemar's exact p. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

int dr_rpairs_compute(const dr_rcampaign *c, dr_rpairs *p) {
  memset(p, 0, sizeof *p);
  const double *draw = c->tr.c[DR_RC_DRAW], *dev = c->tr.c[DR_RC_DEVICE], *ret = c->tr.c[DR_RC_RETAINED];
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
    if (b - a == 2 && k[a].device == 0 && k[a + 1].device == 1) {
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
