/* imu.c: IMU sampling, noise, bias and latency. */
#include "imu.h"

#include "dr_assert.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mathx.h"

dr_rc dr_imu_check_spec(const dr_spec *sp, char *err, size_t errlen) { return dr_spec_check_imu(sp, err, errlen); }

void dr_imu_init(dr_imu *imu, const dr_spec_si *si, uint64_t seed, uint64_t trial) {
  DR_ASSERT(imu && si && si->imu_rate > 0.0);
  DR_ASSERT(dr_spec_imu_in_flight(si->imu_latency, si->imu_rate) <= DR_IMU_BUF);
  (void)si; /* only checked */
  memset(imu, 0, sizeof *imu);
  imu->rng = dr_rng_make(seed, trial, DR_RNG_STREAM_IMU);
  imu->t_next = 0.0;
}

/* measures one sample at time t from the given rate and specific force, noise drawn per sample */
static void imu_take(dr_imu *imu, const dr_spec_si *si, double t, const double w[3], const double f[3]) {
  /* per-sample white noise std from the density: sigma = density sqrt(bandwidth = rate) */
  double sg = si->imu_gyro_noise * sqrt(si->imu_rate);
  double sa = si->imu_accel_noise * sqrt(si->imu_rate);
  if (imu->count == DR_IMU_BUF) { /* a physics step of many sample periods: the oldest is superseded */
    imu->head = (imu->head + 1) % DR_IMU_BUF;
    imu->count--;
  }
  dr_imu_reading *r = &imu->ring[(imu->head + imu->count) % DR_IMU_BUF];
  r->t = t;
  r->dt = 0.0;
  for (int i = 0; i < 3; i++) r->gyro[i] = w[i] + si->imu_gyro_bias[i] + sg * dr_rng_normal(&imu->rng);
  for (int i = 0; i < 3; i++) r->accel[i] = f[i] + si->imu_accel_bias[i] + sa * dr_rng_normal(&imu->rng);
  imu->count++;
  imu->n_taken++;
  imu->t_next = (double)imu->n_taken / si->imu_rate;
}

void dr_imu_integrate(dr_imu *imu, const dr_spec_si *si, double t0, double h, const double w0_body[3],
                      const double f0_body[3], const double omega_body[3], const double f_body[3]) {
  DR_ASSERT(imu && si && w0_body && f0_body && omega_body && f_body && h >= 0.0);
  double period = 1.0 / si->imu_rate;
  double tol = 1e-6 * period; /* absorbs round-off of the caller's accumulated time */
  if (imu->n_taken == 0) { /* the sample at release: the state then (the window before is the still rig) */
    imu_take(imu, si, 0.0, w0_body, f0_body);
    imu->win_t = 0.0;
    for (int i = 0; i < 3; i++) imu->win_w[i] = imu->win_f[i] = 0.0;
  }
  double t1 = t0 + h, t = fmax(t0, imu->win_t);
  while (imu->t_next <= t1 + tol) {
    double ts = imu->t_next, piece = fmax(0.0, ts - t);
    for (int i = 0; i < 3; i++) {
      imu->win_w[i] += omega_body[i] * piece;
      imu->win_f[i] += f_body[i] * piece;
    }
    double span = ts - (double)(imu->n_taken - 1) * period, w[3], f[3];
    for (int i = 0; i < 3; i++) { /* the mean over the sample period ending at ts */
      w[i] = span > 0.0 ? imu->win_w[i] / span : omega_body[i];
      f[i] = span > 0.0 ? imu->win_f[i] / span : f_body[i];
      imu->win_w[i] = imu->win_f[i] = 0.0;
    }
    imu_take(imu, si, ts, w, f);
    t = ts;
  }
  double piece = fmax(0.0, t1 - t);
  for (int i = 0; i < 3; i++) {
    imu->win_w[i] += omega_body[i] * piece;
    imu->win_f[i] += f_body[i] * piece;
  }
  imu->win_t = fmax(t, t1);
}

/* hands over the newest reading whose latency has come by t (s) into *out (older due ones are
   dropped); tol absorbs the caller's round-off */
static int imu_hand_over(dr_imu *imu, const dr_spec_si *si, double t, double tol, dr_imu_reading *out) {
  int found = 0;
  while (imu->count > 0 && imu->ring[imu->head].t + si->imu_latency <= t + tol) {
    *out = imu->ring[imu->head];
    imu->head = (imu->head + 1) % DR_IMU_BUF;
    imu->count--;
    found = 1;
  }
  if (!found) return 0;
  out->dt = imu->has_delivered ? out->t - imu->t_delivered : 0.0;
  imu->has_delivered = 1;
  imu->t_delivered = out->t;
  return 1;
}

int dr_imu_deliver(dr_imu *imu, const dr_spec_si *si, double t, dr_imu_reading *out) {
  DR_ASSERT(imu && si && out);
  return imu_hand_over(imu, si, t, 1e-6 / si->imu_rate, out);
}

int dr_imu_sample(dr_imu *imu, const dr_spec_si *si, double t, const double omega_body[3],
                  const double specific_force_body[3], dr_imu_reading *out) {
  DR_ASSERT(imu && si && omega_body && specific_force_body && out);
  double period = 1.0 / si->imu_rate;
  double tol = 1e-6 * period; /* absorbs round-off of the caller's accumulated time */
  if (t >= imu->t_next - tol) {
    DR_ASSERT(imu->count < DR_IMU_BUF);
    imu_take(imu, si, t, omega_body, specific_force_body);
    imu->t_next = (double)imu->n_taken * period;
    if (imu->t_next <= t + tol) { /* the caller stepped past sample times: resynchronise */
      imu->n_taken = (long)floor(t * si->imu_rate + 1e-6) + 1;
      imu->t_next = (double)imu->n_taken * period;
    }
  }
  return imu_hand_over(imu, si, t, tol, out);
}
