/* fit.c: Levenberg-Marquardt calibration of scenario keys to measured drops (GSL
 * gsl_multifit_nlinear), each residual evaluation one droprig trial per drop. */
#include "fit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "fit_model.h"
#include "rig.h"

#define DR_FIT_MAX_P (DR_FIT_MAX_KEYS + DR_FIT_MAX_DROPS)
/* Jacobian: central-difference step in the scaled parameter (log keys: 1 %), and in t_contact
 * (scaled in ms: 20 us) */
#define DR_FIT_STEP 1e-2
#define DR_FIT_STEP_T 0.02
#define DR_FIT_T_UNIT 1e-3 /* s per unit of a scaled t_contact */

dr_fit_options dr_fit_default_options(void) {
  dr_fit_options o;
  memset(&o, 0, sizeof o);
  o.window = 0.1;
  o.pre = 0.01;
  o.max_iter = 40;
  return o;
}

dr_rc dr_fit_param_lookup(const char *name, dr_fit_param *p, char *err, size_t errlen) {
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", name);
  const dr_spec_key *k = dr_spec_find(name);
  if (!k) { /* a V component KEY.x|.y|.z */
    size_t n = strlen(name);
    if (n > 2 && name[n - 2] == '.' && strchr("xyz", name[n - 1])) {
      char base[128];
      snprintf(base, sizeof base, "%.*s", (int)(n - 2), name);
      k = dr_spec_find(base);
      if (k && k->kind == DR_KIND_V) p->comp = name[n - 1] - 'x';
      else k = NULL;
    }
  }
  if (!k) {
    snprintf(err, errlen, "--fit: unknown key '%s'; `droprig config --keys` lists the keys", name);
    return DR_BAD_INPUT;
  }
  if (k->kind != DR_KIND_F && k->kind != DR_KIND_V) {
    snprintf(err, errlen, "--fit: key '%s' is not a real number (integer, boolean or choice keys cannot be fitted)",
             name);
    return DR_BAD_INPUT;
  }
  if (k->kind == DR_KIND_V && !strcmp(name, k->key)) {
    snprintf(err, errlen, "--fit: key '%s' is a 3-vector: fit one component, %s.x, .y or .z", name, name);
    return DR_BAD_INPUT;
  }
  p->key = k;
  return DR_OK;
}

typedef struct fit_ctx {
  const dr_fit_drop *drops;
  int nd, np, p, n;
  const dr_fit_param *par;
  dr_spec spec[DR_FIT_MAX_DROPS];
  int part[DR_FIT_MAX_DROPS];
  int first[DR_FIT_MAX_DROPS], count[DR_FIT_MAX_DROPS];
  double w[DR_FIT_MAX_DROPS];
  double t0_init[DR_FIT_MAX_DROPS];
  dr_model *model;
  dr_workspace ws;
  dr_fit_history hist[DR_FIT_MAX_DROPS]; /* at xcache */
  dr_fit_history tmp[2];
  double xcache[DR_FIT_MAX_P];
  int have_cache;
  int trials, verbose;
  int fatal;          /* a trial could not be run at all */
  char err[1024];
  double *rp, *rm;    /* scratch residuals, ctx->n each */
} fit_ctx;

static double key_value(const fit_ctx *c, int j, double x) {
  const dr_fit_param *p = &c->par[j];
  double v = p->log_scale ? exp(x) : x * p->scale;
  if (v < p->key->lo) v = p->key->lo;
  if (v > p->key->hi) v = p->key->hi;
  return v;
}
static double key_x(const dr_fit_param *p, double v) { return p->log_scale ? log(v) : v / p->scale; }

/* one trial of drop d with the key values of x into h; 0, 1 when the model is unusable there
 * (no contact, numerical blow-up, a spec refused by a cross-field check), -1 fatal */
static int run_drop(fit_ctx *c, int d, const double *x, dr_fit_history *h) {
  dr_spec s = c->spec[d];
  for (int j = 0; j < c->np; j++) dr_spec_put(&s, c->par[j].key, c->par[j].comp, key_value(c, j, x[j]));
  char err[512];
  if (dr_spec_validate(&s, c->drops[d].trace.path, err, sizeof err) != DR_OK) return 1;
  if (dr_model_build(&s, c->model, err, sizeof err) != DR_OK) return 1;
  c->trials++;
  if (dr_fit_history_run(c->model, c->drops[d].trace.kind, c->part[d], &c->ws, h, err, sizeof err) != DR_OK) {
    snprintf(c->err, sizeof c->err, "%.400s: %.500s", c->drops[d].trace.path, err);
    c->fatal = 1;
    return -1;
  }
  return h->contact && h->status != DR_STATUS_NAN && h->status != DR_STATUS_ERROR ? 0 : 1;
}

/* residuals of drop d from history h (usable: ok) with contact at data time t0, weighted */
static void drop_residuals(const fit_ctx *c, int d, const dr_fit_history *h, int ok, double t0, double *r) {
  const dr_trace *tr = &c->drops[d].trace;
  double rise = tr->peak - tr->baseline;
  for (int k = 0; k < c->count[d]; k++) {
    int i = c->first[d] + k;
    double a, b;
    dr_fit_sample_interval(tr->t, tr->n, i, &a, &b);
    /* an unusable model: large residuals, so the step is refused */
    double m = ok ? dr_fit_history_mean(h, a, b, t0) : tr->y[i] + 10 * fmax(fabs(tr->y[i]), rise);
    r[k] = c->w[d] * (m - tr->y[i]);
  }
}

static double t0_of(const fit_ctx *c, int d, const double *x) { return c->t0_init[d] + x[c->np + d] * DR_FIT_T_UNIT; }

static int eval_f(fit_ctx *c, const double *x, double *f) {
  for (int d = 0; d < c->nd; d++) {
    int st = run_drop(c, d, x, &c->hist[d]);
    if (st < 0) return GSL_EFAILED;
    drop_residuals(c, d, &c->hist[d], st == 0, t0_of(c, d, x), f);
    f += c->count[d];
  }
  memcpy(c->xcache, x, (size_t)c->p * sizeof *x);
  c->have_cache = 1;
  return GSL_SUCCESS;
}

static int cb_f(const gsl_vector *xv, void *user, gsl_vector *fv) {
  fit_ctx *c = user;
  double x[DR_FIT_MAX_P];
  for (int j = 0; j < c->p; j++) x[j] = gsl_vector_get(xv, (size_t)j);
  if (fv->stride != 1) return GSL_EBADLEN; /* GSL's own f vector is contiguous */
  return eval_f(c, x, fv->data);
}

static int cb_df(const gsl_vector *xv, void *user, gsl_matrix *J) {
  fit_ctx *c = user;
  double x[DR_FIT_MAX_P];
  for (int j = 0; j < c->p; j++) x[j] = gsl_vector_get(xv, (size_t)j);
  if (!c->have_cache || memcmp(x, c->xcache, (size_t)c->p * sizeof *x) != 0) {
    if (eval_f(c, x, c->rp) != GSL_SUCCESS) return GSL_EFAILED;
  }
  gsl_matrix_set_zero(J);
  for (int j = 0; j < c->np; j++) {
    double xp[DR_FIT_MAX_P], xm[DR_FIT_MAX_P];
    memcpy(xp, x, sizeof xp);
    memcpy(xm, x, sizeof xm);
    xp[j] += DR_FIT_STEP;
    xm[j] -= DR_FIT_STEP;
    int row = 0;
    for (int d = 0; d < c->nd; d++) {
      int sp = run_drop(c, d, xp, &c->tmp[0]);
      int sm = run_drop(c, d, xm, &c->tmp[1]);
      if (sp < 0 || sm < 0) return GSL_EFAILED;
      drop_residuals(c, d, &c->tmp[0], sp == 0, t0_of(c, d, xp), c->rp);
      drop_residuals(c, d, &c->tmp[1], sm == 0, t0_of(c, d, xm), c->rm);
      for (int k = 0; k < c->count[d]; k++)
        gsl_matrix_set(J, (size_t)(row + k), (size_t)j, (c->rp[k] - c->rm[k]) / (2 * DR_FIT_STEP));
      row += c->count[d];
    }
  }
  /* t_contact columns: the same history shifted, no trial */
  int row = 0;
  for (int d = 0; d < c->nd; d++) {
    double t0 = t0_of(c, d, x), dt = DR_FIT_STEP_T * DR_FIT_T_UNIT;
    drop_residuals(c, d, &c->hist[d], c->hist[d].contact, t0 + dt, c->rp);
    drop_residuals(c, d, &c->hist[d], c->hist[d].contact, t0 - dt, c->rm);
    for (int k = 0; k < c->count[d]; k++)
      gsl_matrix_set(J, (size_t)(row + k), (size_t)(c->np + d), (c->rp[k] - c->rm[k]) / (2 * DR_FIT_STEP_T));
    row += c->count[d];
  }
  return GSL_SUCCESS;
}

static void progress(const size_t iter, void *user, const gsl_multifit_nlinear_workspace *w) {
  fit_ctx *c = user;
  if (!c->verbose) return;
  gsl_vector *f = gsl_multifit_nlinear_residual(w);
  fprintf(stderr, "droprig fit: iteration %zu, |r| %.6g, %d trials\n", iter, gsl_blas_dnrm2(f), c->trials);
}

void dr_fit_result_free(dr_fit_result *res) {
  for (int d = 0; d < DR_FIT_MAX_DROPS; d++) {
    free(res->y_start[d]);
    free(res->y_fit[d]);
    res->y_start[d] = res->y_fit[d] = NULL;
  }
}

/* unweighted model values of every drop at the cached histories */
static int model_values(fit_ctx *c, const double *x, double **out) {
  for (int d = 0; d < c->nd; d++) {
    const dr_trace *tr = &c->drops[d].trace;
    out[d] = malloc((size_t)c->count[d] * sizeof **out);
    if (!out[d]) return -1;
    for (int k = 0; k < c->count[d]; k++) {
      int i = c->first[d] + k;
      double a, b;
      dr_fit_sample_interval(tr->t, tr->n, i, &a, &b);
      out[d][k] = c->hist[d].contact ? dr_fit_history_mean(&c->hist[d], a, b, t0_of(c, d, x)) : NAN;
    }
  }
  return 0;
}

/* covariance, intervals, correlation, identifiability from J and the residuals at x */
static void uncertainty(fit_ctx *c, const double *x, const gsl_matrix *J, double ss, dr_fit_result *res) {
  int p = c->p;
  gsl_matrix *A = gsl_matrix_alloc((size_t)p, (size_t)p);
  gsl_blas_dgemm(CblasTrans, CblasNoTrans, 1.0, J, J, 0.0, A);
  /* a parameter the samples do not depend on (a zero column: gear.stroke in a drop that never
     bottoms) is unbounded alone; the others are inverted without it */
  double dmax = 0;
  for (int j = 0; j < p; j++) dmax = fmax(dmax, gsl_matrix_get(A, (size_t)j, (size_t)j));
  int dead[DR_FIT_MAX_P], live[DR_FIT_MAX_P], nl = 0;
  for (int j = 0; j < p; j++) {
    dead[j] = !(gsl_matrix_get(A, (size_t)j, (size_t)j) > 1e-20 * dmax);
    if (!dead[j]) live[nl++] = j;
  }
  int singular = nl == 0;
  gsl_matrix *B = nl ? gsl_matrix_alloc((size_t)nl, (size_t)nl) : NULL;
  for (int a = 0; a < nl; a++)
    for (int b = 0; b < nl; b++) gsl_matrix_set(B, (size_t)a, (size_t)b, gsl_matrix_get(A, (size_t)live[a], (size_t)live[b]));
  if (!singular && gsl_linalg_cholesky_decomp1(B) != GSL_SUCCESS) singular = 1;
  if (!singular && gsl_linalg_cholesky_invert(B) != GSL_SUCCESS) singular = 1;
  double s2 = res->dof > 0 ? ss / res->dof : NAN;
  res->tq = res->dof > 0 ? gsl_cdf_tdist_Pinv(0.975, res->dof) : NAN;
  double sdx[DR_FIT_MAX_P], corr[DR_FIT_MAX_P][DR_FIT_MAX_P];
  for (int i = 0; i < p; i++) {
    sdx[i] = INFINITY;
    for (int j = 0; j < p; j++) corr[i][j] = i == j ? 1.0 : NAN;
  }
  for (int a = 0; a < nl && !singular; a++) {
    sdx[live[a]] = sqrt(s2 * gsl_matrix_get(B, (size_t)a, (size_t)a));
    for (int b = 0; b < nl; b++)
      corr[live[a]][live[b]] = gsl_matrix_get(B, (size_t)a, (size_t)b) /
                               sqrt(gsl_matrix_get(B, (size_t)a, (size_t)a) * gsl_matrix_get(B, (size_t)b, (size_t)b));
  }
  if (B) gsl_matrix_free(B);
  gsl_matrix_free(A);
  for (int i = 0; i < c->np; i++)
    for (int j = 0; j < c->np; j++) res->corr[i][j] = corr[i][j];
  for (int j = 0; j < c->np; j++) {
    const dr_fit_param *pp = &c->par[j];
    double v = key_value(c, j, x[j]);
    res->value[j] = v;
    res->sd[j] = isfinite(sdx[j]) ? (pp->log_scale ? v : pp->scale) * sdx[j] : INFINITY;
    double lo = pp->log_scale ? exp(x[j] - res->tq * sdx[j]) : (x[j] - res->tq * sdx[j]) * pp->scale;
    double hi = pp->log_scale ? exp(x[j] + res->tq * sdx[j]) : (x[j] + res->tq * sdx[j]) * pp->scale;
    res->poor[j] = 0;
    res->why[j][0] = '\0';
    if (!isfinite(lo) || !isfinite(hi) || !isfinite(sdx[j])) {
      res->poor[j] = 1;
      if (dead[j])
        snprintf(res->why[j], sizeof res->why[j], "interval unbounded: the fitted samples do not depend on it");
      else
        snprintf(res->why[j], sizeof res->why[j], "interval unbounded: J^T J is singular (the data fix fewer "
                 "combinations than there are parameters, the contact times included)");
    } else if (lo < pp->key->lo || hi > pp->key->hi) {
      res->poor[j] = 1;
      snprintf(res->why[j], sizeof res->why[j], "interval reaches past the key's range [%g, %g]", pp->key->lo,
               pp->key->hi);
    }
    res->lo[j] = isfinite(lo) && lo > pp->key->lo ? lo : pp->key->lo;
    res->hi[j] = isfinite(hi) && hi < pp->key->hi ? hi : pp->key->hi;
    if (res->poor[j]) continue;
    for (int k = 0; k < p; k++) {
      if (k == j || !(fabs(corr[j][k]) > DR_FIT_CORR_LIMIT)) continue;
      res->poor[j] = 1;
      if (k < c->np)
        snprintf(res->why[j], sizeof res->why[j], "correlation %.3f with %s", corr[j][k], c->par[k].name);
      else
        snprintf(res->why[j], sizeof res->why[j], "correlation %.3f with t_contact of drop %d", corr[j][k],
                 k - c->np + 1);
      break;
    }
  }
  for (int d = 0; d < c->nd; d++) {
    res->t_contact[d] = t0_of(c, d, x);
    res->t_contact_sd[d] = sdx[c->np + d] * DR_FIT_T_UNIT;
  }
}

/* the contact time of drop d for the start values: the found onset is only good to a sample, and
 * a jump at touch (c v) misplaced by a sample is a local minimum LM would not leave; the shift of
 * the start history that fits best, over +-3 sample intervals in steps of 1/40 of one (no trial),
 * becomes the start (x[np + d]); r is refreshed */
static void align_contact(fit_ctx *c, int d, double *x, double *r) {
  const dr_trace *tr = &c->drops[d].trace;
  double dtm = (tr->t[tr->n - 1] - tr->t[0]) / (tr->n - 1);
  int off = 0;
  for (int e = 0; e < d; e++) off += c->count[e];
  double best = INFINITY, best_x = x[c->np + d];
  for (int k = -120; k <= 120; k++) {
    double xs = (k * dtm / 40) / DR_FIT_T_UNIT, ss = 0;
    drop_residuals(c, d, &c->hist[d], 1, c->t0_init[d] + xs * DR_FIT_T_UNIT, c->rp);
    for (int i = 0; i < c->count[d]; i++) ss += c->rp[i] * c->rp[i];
    if (ss < best) {
      best = ss;
      best_x = xs;
    }
  }
  x[c->np + d] = best_x;
  drop_residuals(c, d, &c->hist[d], 1, t0_of(c, d, x), r + off);
  memcpy(c->xcache, x, (size_t)c->p * sizeof *x);
}

static double rms_of(const double *r, int n, double w) {
  double s = 0;
  for (int i = 0; i < n; i++) s += (r[i] / w) * (r[i] / w);
  return n > 0 ? sqrt(s / n) : NAN;
}

dr_rc dr_fit_run(const dr_spec *base, const dr_fit_drop *drops, int ndrops, const dr_fit_param *params, int np,
                 const dr_fit_options *opt, dr_fit_result *res, char *err, size_t errlen) {
  memset(res, 0, sizeof *res);
  gsl_set_error_handler_off();
  if (np < 1 || np > DR_FIT_MAX_KEYS || ndrops < 1 || ndrops > DR_FIT_MAX_DROPS) {
    snprintf(err, errlen, "fit: 1..%d keys and 1..%d drops", DR_FIT_MAX_KEYS, DR_FIT_MAX_DROPS);
    return DR_BAD_INPUT;
  }
  fit_ctx *c = calloc(1, sizeof *c);
  dr_model *model = malloc(sizeof *model);
  if (!c || !model) {
    free(c);
    free(model);
    snprintf(err, errlen, "fit: out of memory");
    return DR_FAIL;
  }
  c->drops = drops;
  c->nd = ndrops;
  c->np = np;
  c->p = np + ndrops;
  c->model = model;
  c->verbose = opt->verbose;
  dr_fit_param par[DR_FIT_MAX_KEYS];
  memcpy(par, params, (size_t)np * sizeof *par);
  c->par = par;
  dr_rc rc = DR_OK;
  int all_noise = 1;
  for (int d = 0; d < ndrops && rc == DR_OK; d++) {
    const dr_trace *tr = &drops[d].trace;
    dr_spec s = *base;
    for (int k = 0; k < drops[d].nsets && rc == DR_OK; k++) {
      char e2[1024];
      if ((rc = dr_config_apply_set(&s, drops[d].sets[k], e2, sizeof e2)) != DR_OK)
        snprintf(err, errlen, "%s: %s", tr->path, e2);
    }
    if (rc != DR_OK) break;
    /* the model covers the fitted window and a little more, not the default 3 s after contact */
    double need = opt->window + 0.02;
    if (need < s.sim_after_contact) s.sim_after_contact = need;
    if ((rc = dr_spec_validate(&s, tr->path, err, errlen)) != DR_OK) break;
    if ((rc = dr_model_build(&s, model, err, errlen)) != DR_OK) break;
    c->spec[d] = s;
    c->part[d] = dr_fit_sensor_part(model, opt->sensor);
    if (c->part[d] == -2) {
      snprintf(err, errlen, "--sensor: no part '%s' (`droprig rig` lists the parts: hub, arm_0, motor_0, gear_0, "
               "stage, battery, ...)", opt->sensor);
      rc = DR_BAD_INPUT;
      break;
    }
    /* the fitted window: from a little before the found contact to opt->window after it */
    double dtm = (tr->t[tr->n - 1] - tr->t[0]) / (tr->n - 1);
    double pre = fmax(opt->pre, 3 * dtm);
    int i0 = 0, i1 = tr->n;
    while (i0 < tr->n && tr->t[i0] < tr->t_onset - pre) i0++;
    while (i1 > i0 && tr->t[i1 - 1] > tr->t_onset + opt->window) i1--;
    c->first[d] = i0;
    c->count[d] = i1 - i0;
    c->t0_init[d] = tr->t_onset;
    c->n += i1 - i0;
    if (!(tr->noise > 0)) all_noise = 0;
  }
  for (int d = 0; d < ndrops; d++) c->w[d] = ndrops > 1 && all_noise ? 1.0 / drops[d].trace.noise : 1.0;
  for (int j = 0; j < np && rc == DR_OK; j++) { /* scaling from the start value */
    dr_fit_param *pp = &par[j];
    double v = dr_spec_get(&c->spec[0], pp->key, pp->comp);
    pp->log_scale = pp->key->lo >= 0 && v > 0;
    pp->scale = v != 0 ? fabs(v) : fmax(1e-3 * (pp->key->hi - pp->key->lo), 1e-9);
    if (pp->key->lo >= 0 && !(v > 0))
      pp->scale = fmax(1e-3 * fmin(pp->key->hi - pp->key->lo, 1e6), 1e-9);
    res->start[j] = v;
  }
  if (rc == DR_OK && c->n <= c->p) {
    snprintf(err, errlen, "%s: %d samples in the fitted window (%g s before the contact to %g s after) for %d "
             "parameters (the keys and one contact time per drop); use a longer --window or a faster sample rate",
             drops[0].trace.path, c->n, opt->pre, opt->window, c->p);
    rc = DR_BAD_INPUT;
  }
  gsl_multifit_nlinear_workspace *w = NULL;
  gsl_vector *x0 = NULL;
  c->rp = rc == DR_OK ? malloc((size_t)c->n * sizeof *c->rp) : NULL;
  c->rm = rc == DR_OK ? malloc((size_t)c->n * sizeof *c->rm) : NULL;
  double *r0 = rc == DR_OK ? malloc((size_t)c->n * sizeof *r0) : NULL;
  if (rc == DR_OK && (!c->rp || !c->rm || !r0)) {
    snprintf(err, errlen, "fit: out of memory");
    rc = DR_FAIL;
  }
  double x[DR_FIT_MAX_P] = {0};
  if (rc == DR_OK) {
    for (int j = 0; j < np; j++) x[j] = key_x(&par[j], res->start[j] > 0 || !par[j].log_scale ? res->start[j] : 1);
    if (eval_f(c, x, r0) != GSL_SUCCESS) {
      snprintf(err, errlen, "%s", c->err);
      rc = DR_FAIL;
    }
  }
  for (int d = 0; d < ndrops && rc == DR_OK; d++)
    if (c->hist[d].contact) align_contact(c, d, x, r0);
  for (int d = 0; d < ndrops && rc == DR_OK; d++)
    if (!c->hist[d].contact) {
      snprintf(err, errlen, "%s: the model at the start values does not touch the ground within sim.duration "
               "(%g s): check release.height and the drop's --set", drops[d].trace.path, c->spec[d].sim_duration);
      rc = DR_BAD_INPUT;
    }
  if (rc == DR_OK) {
    res->n = c->n;
    res->dof = c->n - c->p;
    if (model_values(c, x, res->y_start) != 0) rc = DR_FAIL;
    int off = 0;
    double s0 = 0;
    for (int d = 0; d < ndrops; d++) {
      for (int k = 0; k < c->count[d]; k++) s0 += (r0[off + k] / c->w[d]) * (r0[off + k] / c->w[d]);
      off += c->count[d];
    }
    res->rms_start = sqrt(s0 / c->n);
  }
  if (rc == DR_OK) {
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    fp.trs = gsl_multifit_nlinear_trs_lm;
    fp.scale = gsl_multifit_nlinear_scale_more;
    fp.solver = gsl_multifit_nlinear_solver_qr;
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, (size_t)c->n, (size_t)c->p);
    x0 = gsl_vector_alloc((size_t)c->p);
    if (!w || !x0) {
      snprintf(err, errlen, "fit: out of memory");
      rc = DR_FAIL;
    }
  }
  if (rc == DR_OK) {
    for (int j = 0; j < c->p; j++) gsl_vector_set(x0, (size_t)j, x[j]);
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = cb_f;
    fdf.df = cb_df;
    fdf.n = (size_t)c->n;
    fdf.p = (size_t)c->p;
    fdf.params = c;
    int info = 0;
    int st = gsl_multifit_nlinear_init(x0, &fdf, w);
    if (st == GSL_SUCCESS) st = gsl_multifit_nlinear_driver((size_t)opt->max_iter, 1e-5, 1e-8, 1e-10, progress, c,
                                                          &info, w);
    if (c->fatal) {
      snprintf(err, errlen, "%s", c->err);
      rc = DR_FAIL;
    } else {
      res->status = st;
      snprintf(res->stop, sizeof res->stop, "%s", st == GSL_SUCCESS ? "converged" : gsl_strerror(st));
      res->iterations = (int)gsl_multifit_nlinear_niter(w);
      gsl_vector *xf = gsl_multifit_nlinear_position(w);
      for (int j = 0; j < c->p; j++) x[j] = gsl_vector_get(xf, (size_t)j);
      for (int j = 0; j < np; j++) x[j] = key_x(&par[j], key_value(c, j, x[j])); /* onto the range */
      /* residuals and Jacobian at the answer, from trials of their own */
      gsl_vector *fv = gsl_vector_alloc((size_t)c->n);
      gsl_matrix *J = gsl_matrix_alloc((size_t)c->n, (size_t)c->p);
      gsl_vector_const_view xview = gsl_vector_const_view_array(x, (size_t)c->p);
      c->have_cache = 0;
      if (!fv || !J) {
        snprintf(err, errlen, "fit: out of memory");
        rc = DR_FAIL;
      } else if (eval_f(c, x, fv->data) != GSL_SUCCESS || cb_df(&xview.vector, c, J) != GSL_SUCCESS) {
        snprintf(err, errlen, "%s", c->err);
        rc = DR_FAIL;
      } else {
        double ss = 0, su = 0;
        int off = 0;
        for (int d = 0; d < ndrops; d++) {
          res->drop_rms[d] = rms_of(fv->data + off, c->count[d], c->w[d]);
          for (int k = 0; k < c->count[d]; k++) {
            double r = fv->data[off + k];
            ss += r * r;
            su += (r / c->w[d]) * (r / c->w[d]);
          }
          off += c->count[d];
        }
        res->rms = sqrt(su / c->n);
        uncertainty(c, x, J, ss, res);
        if (model_values(c, x, res->y_fit) != 0) rc = DR_FAIL;
      }
      gsl_vector_free(fv);
      gsl_matrix_free(J);
    }
  }
  if (rc == DR_OK) {
    res->np = np;
    res->ndrops = ndrops;
    memcpy(res->param, par, (size_t)np * sizeof *par);
    for (int d = 0; d < ndrops; d++) {
      res->first[d] = c->first[d];
      res->count[d] = c->count[d];
    }
    res->trials = c->trials;
    for (int d = 0; d < ndrops; d++) {
      res->noise[d] = drops[d].trace.noise;
      res->misfit[d] = res->noise[d] > 0 && res->drop_rms[d] > DR_FIT_MISFIT * res->noise[d];
    }
  } else {
    dr_fit_result_free(res);
  }
  if (w) gsl_multifit_nlinear_free(w);
  if (x0) gsl_vector_free(x0);
  free(r0);
  free(c->rp);
  free(c->rm);
  for (int d = 0; d < DR_FIT_MAX_DROPS; d++) dr_fit_history_free(&c->hist[d]);
  dr_fit_history_free(&c->tmp[0]);
  dr_fit_history_free(&c->tmp[1]);
  dr_workspace_free(&c->ws);
  free(model);
  free(c);
  return rc;
}

dr_rc dr_fit_simulate(const dr_spec *spec, int kind, const char *sensor, const double *t, int n, double t_contact,
                      double after_contact, double *out, char *err, size_t errlen) {
  dr_model *m = malloc(sizeof *m);
  if (!m) {
    snprintf(err, errlen, "fit: out of memory");
    return DR_FAIL;
  }
  dr_spec s = *spec;
  if (after_contact > 0) s.sim_after_contact = after_contact;
  dr_rc rc = dr_model_build(&s, m, err, errlen);
  int part = rc == DR_OK ? dr_fit_sensor_part(m, sensor) : -1;
  if (rc == DR_OK && part == -2) {
    snprintf(err, errlen, "--sensor: no part '%s'", sensor);
    rc = DR_BAD_INPUT;
  }
  dr_fit_history h;
  memset(&h, 0, sizeof h);
  dr_workspace ws = {0};
  if (rc == DR_OK) rc = dr_fit_history_run(m, kind, part, &ws, &h, err, errlen);
  if (rc == DR_OK && !h.contact) {
    snprintf(err, errlen, "the model does not touch the ground");
    rc = DR_BAD_INPUT;
  }
  for (int i = 0; rc == DR_OK && i < n; i++) {
    double a, b;
    dr_fit_sample_interval(t, n, i, &a, &b);
    out[i] = dr_fit_history_mean(&h, a, b, t_contact);
  }
  dr_fit_history_free(&h);
  dr_workspace_free(&ws);
  free(m);
  return rc;
}
