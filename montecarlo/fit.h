/* fit.h: calibration of scenario parameters to measured drop traces (`droprig fit`).
 *
 * A trace is a CSV of a real drop: `t_s` and exactly one of `force_N` (vertical ground force,
 * a force plate) or `accel_g` (specific-force magnitude of an accelerometer on the CoM or on a
 * named part, gravity included: 1 at rest, about 0 in free fall; g = the scenario's
 * sim.gravity). Any sample rate. The time of first contact is found in the trace (onset of
 * the impact above its baseline) and then fitted as a parameter of its own (t_contact), so
 * neither the release instant nor the sampling grid is assumed.
 *
 * The model of sample i is the simulated signal averaged over the sample's interval
 * [t_i - (t_i - t_{i-1})/2, t_i + (t_{i+1} - t_i)/2] (an integrating sensor): the trial's
 * force (or specific force) is piecewise constant over its physics sub-steps, so the mean is
 * exact, from a cumulative integral, whatever the sample rate.
 *
 * Method: Levenberg-Marquardt (GSL gsl_multifit_nlinear, trust region, More scaling) on the
 * residuals model - data of every drop's samples in its window; each residual evaluation is
 * one droprig trial per drop. Parameters are scaled: log(value) for keys whose range starts
 * at or above 0 (stiffness, damping: the fit stays positive, steps are relative), value /
 * scale otherwise; values are clipped to the key's range. The Jacobian is a central
 * difference (step 1e-2 in the scaled parameter: 1 % of a stiffness), whose trials also
 * serve the t_contact columns (shifting a trace needs no trial).
 *
 * Uncertainty: covariance = s^2 (J^T J)^-1 in the scaled parameters, s^2 = sum r^2 / (n - p);
 * 95 % interval = x +- t(0.975, n - p) sd(x), mapped back (log keys: exp, so the interval is
 * multiplicative); sd of the value by the delta method. A key is poorly identified when its
 * correlation with another fitted parameter exceeds 0.95 in magnitude, or its interval is
 * unbounded (J^T J singular, non-finite, or reaching past the key's range). */
#ifndef DR_FIT_H
#define DR_FIT_H
#include <stddef.h>
#include <stdio.h>

#include "dr_rc.h"
#include "spec.h"

#define DR_FIT_MAX_KEYS 8
#define DR_FIT_MAX_DROPS 16
#define DR_FIT_MAX_SETS 64
#define DR_FIT_CORR_LIMIT 0.95
#define DR_FIT_MISFIT 2.0

typedef enum { DR_TRACE_FORCE = 0, DR_TRACE_ACCEL = 1 } dr_trace_kind;

/* one measured drop */
typedef struct dr_trace {
  char path[512];
  int kind;              /* dr_trace_kind */
  int n;
  double *t;             /* s, strictly increasing */
  double *y;             /* N (force) or g (accel) */
  int *line;             /* 1-based line of each sample in the file */
  /* found by dr_trace_read */
  double baseline;       /* signal before contact (median of the samples before the peak) */
  double peak;           /* largest sample */
  double t_onset;        /* s, first contact: where the signal first leaves the baseline */
  double noise;          /* robust sd of the baseline samples (0 when fewer than 5) */
} dr_trace;

/* reads and checks a trace: header with t_s and exactly one of force_N / accel_g, numbers
 * finite, t strictly increasing, an impact in the trace; DR_BAD_INPUT naming file:line */
dr_rc dr_trace_read(const char *path, dr_trace *tr, char *err, size_t errlen);
void dr_trace_free(dr_trace *tr);

/* one drop of a fit: its trace, its own --set list (release height, attitude) */
typedef struct dr_fit_drop {
  dr_trace trace;
  int nsets;
  char sets[DR_FIT_MAX_SETS][256];
} dr_fit_drop;

/* a manifest: one drop per line, `TRACE.csv [key=value ...]`, '#' comments, paths relative
 * to the manifest; appends to drops[*ndrops]; DR_BAD_INPUT naming file:line */
dr_rc dr_fit_read_manifest(const char *path, dr_fit_drop *drops, int *ndrops, int maxdrops, char *err,
                           size_t errlen);

/* a fitted parameter: a spec key (F kind, or a V component KEY.x|.y|.z) */
typedef struct dr_fit_param {
  char name[128];
  const dr_spec_key *key;
  int comp;              /* V component, else 0 */
  int log_scale;         /* x = log(value) */
  double scale;          /* linear: x = value / scale */
} dr_fit_param;

/* looks up KEY for fitting: an F key or a V component; DR_BAD_INPUT naming the key */
dr_rc dr_fit_param_lookup(const char *name, dr_fit_param *p, char *err, size_t errlen);

typedef struct dr_fit_options {
  double window;         /* s after the found contact that is fitted (default 0.1) */
  double pre;            /* s before it (default 0.01, at least 3 samples) */
  char sensor[16];       /* accel traces: part name ("" = system CoM) */
  int max_iter;          /* LM iterations (default 40) */
  int verbose;           /* progress on stderr */
} dr_fit_options;
dr_fit_options dr_fit_default_options(void);

/* the outcome; values in the keys' units */
typedef struct dr_fit_result {
  int np;                               /* fitted keys */
  int ndrops;
  dr_fit_param param[DR_FIT_MAX_KEYS];
  double start[DR_FIT_MAX_KEYS];
  double value[DR_FIT_MAX_KEYS];
  double sd[DR_FIT_MAX_KEYS];           /* delta method; INFINITY when unbounded */
  double lo[DR_FIT_MAX_KEYS], hi[DR_FIT_MAX_KEYS]; /* 95 % interval */
  int poor[DR_FIT_MAX_KEYS];            /* poorly identified */
  char why[DR_FIT_MAX_KEYS][192];       /* why poor */
  double corr[DR_FIT_MAX_KEYS][DR_FIT_MAX_KEYS];
  double t_contact[DR_FIT_MAX_DROPS];   /* s, data time of the model's first contact */
  double t_contact_sd[DR_FIT_MAX_DROPS];
  double rms, rms_start;                /* data units (several drops: pooled) */
  double drop_rms[DR_FIT_MAX_DROPS];
  double noise[DR_FIT_MAX_DROPS];       /* the trace's own noise before contact (sd; 0 unknown) */
  int misfit[DR_FIT_MAX_DROPS];         /* drop_rms above DR_FIT_MISFIT x noise: a local minimum or a
                                           model that cannot follow the data */
  int n;                                /* samples fitted */
  int dof;                              /* n - parameters (keys + one t_contact per drop) */
  double tq;                            /* t quantile used */
  int trials;                           /* droprig trials run */
  int iterations;
  int status;                           /* GSL status of the driver (0 converged) */
  char stop[96];                        /* why the iterations stopped (GSL's words) */
  /* per drop, for the figure: samples fitted and the model at start and end */
  int first[DR_FIT_MAX_DROPS], count[DR_FIT_MAX_DROPS];
  double *y_start[DR_FIT_MAX_DROPS], *y_fit[DR_FIT_MAX_DROPS];
} dr_fit_result;

/* fits params (np of them, start values from base and each drop's sets) to the drops.
 * DR_BAD_INPUT: a drop's sets, a model that cannot be built, a model without contact;
 * DR_FAIL: trial failure */
dr_rc dr_fit_run(const dr_spec *base, const dr_fit_drop *drops, int ndrops, const dr_fit_param *params, int np,
                 const dr_fit_options *opt, dr_fit_result *res, char *err, size_t errlen);
void dr_fit_result_free(dr_fit_result *res);

/* outputs */
void dr_fit_write_json(const dr_fit_result *r, FILE *f);
void dr_fit_write_text(const dr_fit_result *r, const dr_fit_drop *drops, FILE *f);
/* fit.yaml: the fitted keys and a dispersions: block (normal with the fitted sd), for a
 * campaign's include:; values_only: the keys alone (a scenario file's include:) */
void dr_fit_write_yaml(const dr_fit_result *r, const dr_fit_drop *drops, int values_only, FILE *f);
/* CSV of drop d: t_s, measured, start, fitted */
void dr_fit_write_trace_csv(const dr_fit_result *r, const dr_fit_drop *drops, int d, FILE *f);

/* the forward model alone (tests, bench): the trace kind's signal of a trial of spec (already
 * validated) averaged over the intervals of samples t[0..n) as in the fit, with the model's
 * first contact placed at data time t_contact; sensor "" = CoM. DR_BAD_INPUT when the model
 * has no contact */
dr_rc dr_fit_simulate(const dr_spec *spec, int kind, const char *sensor, const double *t, int n, double t_contact,
                      double after_contact, double *out, char *err, size_t errlen);

/* droprig bench's fit row: a two-key fit (ground.stiffness, ground.damping) of one synthetic
 * 2 m drop (force plate, 2 kHz, 10 N noise) from 1.5x / 0.7x the truth; *cpu thread CPU seconds,
 * *trials, *iterations; DR_OK or DR_FAIL with err */
dr_rc dr_fit_bench(double *cpu, int *trials, int *iterations, char *err, size_t errlen);

#endif
