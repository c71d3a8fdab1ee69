/* fit_model.h: the forward model of `droprig fit`: one trial's force or specific-force
 * history, per physics sub-step, and its mean over a measured sample's interval. Internal to
 * montecarlo/fit*.c (fit.h is the public side). */
#ifndef DR_FIT_MODEL_H
#define DR_FIT_MODEL_H
#include <stddef.h>

#include "dr_rc.h"
#include "sim.h"
#include "trial.h"

/* the signal of one trial, piecewise constant over its sub-steps: the cumulative integral C
 * (3 components) at the sub-step boundaries T (model time since release). force: (0, 0, vertical
 * ground force); accel: the sensor's specific force a - g (m/s^2, world). A sample's mean is the
 * mean vector over its interval: force its z, accel its magnitude / g (an accelerometer filters
 * each axis, then the magnitude is taken; the mean of a magnitude would depend on how the trial
 * splits its sub-steps) */
typedef struct dr_fit_history {
  int n, cap;             /* boundaries */
  double *T;              /* s */
  double *C;              /* 3 per boundary: signal x s */
  double v_first[3], v_last[3]; /* the signal over the first and the last sub-step */
  double g;               /* m/s^2, the trial's gravity (accel: the unit g) */
  int contact;            /* the model touched the ground */
  double t_contact;       /* s, model time of first contact (dr_state.t_first) */
  int status;             /* DR_STATUS_* of the trial */
  /* recording state */
  int kind;               /* dr_trace_kind */
  int part;               /* sensor part index, -1 = system CoM */
  int have_v;
  int oom;                /* a push failed */
  double v_prev[3];       /* m/s, sensor velocity after the previous sub-step */
} dr_fit_history;

void dr_fit_history_free(dr_fit_history *h);
/* runs a trial of the model and records kind's signal (sensor part index or -1) into h,
 * reusing ws's physics world; DR_OK, or DR_FAIL with err */
dr_rc dr_fit_history_run(const dr_model *m, int kind, int part, dr_workspace *ws, dr_fit_history *h, char *err,
                         size_t errlen);
/* mean of the signal over data interval [a, b] when the model's first contact is at data time t0 */
double dr_fit_history_mean(const dr_fit_history *h, double a, double b, double t0);
/* the averaging interval of sample i of t[0..n) */
void dr_fit_sample_interval(const double *t, int n, int i, double *a, double *b);
/* part index of a sensor name in m (-1: "" = CoM); -2 when unknown */
int dr_fit_sensor_part(const dr_model *m, const char *name);

#endif
