/* imu.h: a sampled, noisy, biased and delayed 6-axis IMU on the frame.
 *
 * Gyro: body rate + imu.gyro_bias + white noise of std imu.gyro_noise sqrt(imu.rate) per
 * sample (the key's deg/s/sqrt(Hz) and deg/s, read in rad/s from dr_spec_si). Accelerometer: specific force
 * (acceleration minus gravity, body axes; ~0 in free fall, +g up at rest) + imu.accel_bias
 * + white noise of std imu.accel_noise sqrt(imu.rate). Samples are taken at multiples of
 * 1/imu.rate (at the first call at or after each; a physics step longer than the sample
 * period therefore gives one sample per step) and delivered imu.latency after they were
 * measured. Noise comes from dr_rng stream (seed, trial, DR_RNG_STREAM_IMU), six normals
 * per sample (gyro x y z, accel x y z), so a trial replays alone.
 *
 * Two ways to feed it. dr_imu_sample: instantaneous values at the caller's instants (tests,
 * the reduced model). The simulator (sim.c) uses the windowed pair instead, so that what the
 * IMU reads does not depend on the physics step: dr_imu_integrate, after every physics
 * (sub-)step with the step's constant body rate and mean specific force, measures each sample
 * at its exact instant n / imu.rate as the mean over the sample period ending there (a gyro's
 * delta angle / period and an accelerometer's delta velocity / period: a boxcar anti-alias
 * filter, as integrating MEMS parts and their digital filters give), splitting a step that a
 * sample instant falls inside; dr_imu_deliver hands over what is due. A stepper's carriage
 * jerks the frame at every microstep (the frame's specific force swings by ~1 g within a
 * millisecond): an instantaneous reading of that is aliased by the step, and the estimator's
 * accelerometer gate then opened or stayed shut depending on sim.dt (docs/physics.md 11). */
#ifndef DR_IMU_H
#define DR_IMU_H
#include <stddef.h>
#include <stdint.h>

#include "rng.h"
#include "spec.h"

/* samples in flight: DR_IMU_BUF (spec.h); imu.latency x imu.rate must fit (dr_imu_check_spec) */

typedef struct dr_imu_reading {
  double t;        /* s, time the sample was measured */
  double dt;       /* s, since the previous delivered reading's t (0 for the first) */
  double gyro[3];  /* rad/s, body FLU rates */
  double accel[3]; /* m/s^2, specific force, body FLU */
} dr_imu_reading;

typedef struct dr_imu {
  dr_rng rng;                       /* noise stream */
  long n_taken;                     /* samples measured so far */
  double t_next;                    /* s, nominal time of the next sample */
  int head;                         /* ring index of the oldest sample in flight */
  int count;                        /* samples in flight */
  dr_imu_reading ring[DR_IMU_BUF];  /* measured, not yet delivered */
  int has_delivered;                /* 1 after the first delivered reading */
  double t_delivered;               /* s, measurement time of the last delivered reading */
  double win_t;                     /* s, time the current sample window has been filled up to */
  double win_w[3];                  /* rad, body-rate integral over the current window */
  double win_f[3];                  /* m/s, specific-force integral over the current window */
} dr_imu;

/* DR_OK when imu.latency x imu.rate fits the buffer, else DR_BAD_INPUT with a message in err
 * (dr_spec_check_imu, which dr_spec_validate calls) */
dr_rc dr_imu_check_spec(const dr_spec *sp, char *err, size_t errlen);
/* si: the model's SI spec (dr_model.si); it must pass dr_imu_check_spec (asserted) */
void dr_imu_init(dr_imu *imu, const dr_spec_si *si, uint64_t seed, uint64_t trial);
/* instantaneous sampling (tests, the reduced model; the simulator uses dr_imu_integrate): call at
 * the caller's instants with the true state at time t (s):
 *   omega_body:          rad/s, body rates of the frame
 *   specific_force_body: m/s^2, (a - g) in body axes at the IMU
 * returns 1 and fills *out with the newest reading whose delivery time (t_measured +
 * latency) has come, else 0. No allocation. */
int dr_imu_sample(dr_imu *imu, const dr_spec_si *si, double t, const double omega_body[3],
                  const double specific_force_body[3], dr_imu_reading *out);

/* windowed sampling (see the head of this file). The first call (no sample taken yet) at
 * t0 also measures the sample at t = 0 from the instantaneous values w0_body (rad/s) and
 * f0_body (m/s^2), the state at release. Then over the step [t0, t0 + h] (s) the frame had
 * the constant body rate omega_body (rad/s) and mean specific force f_body (m/s^2, body);
 * every sample instant in (t0, t0 + h] is measured. No allocation. */
void dr_imu_integrate(dr_imu *imu, const dr_spec_si *si, double t0, double h, const double w0_body[3],
                      const double f0_body[3], const double omega_body[3], const double f_body[3]);
/* returns 1 and fills *out with the newest measured reading whose delivery time (t_measured +
 * latency) has come by t (s), else 0 (older due readings are dropped, as dr_imu_sample) */
int dr_imu_deliver(dr_imu *imu, const dr_spec_si *si, double t, dr_imu_reading *out);

#endif
