/* test_device.c: stage drive, IMU, estimator and controller against analytic values. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include <droprig/spec.h>

#include "controller.h"
#include "dr_test.h"
#include "estimator.h"
#include "imu.h"
#include "mathx.h"
#include "stage.h"

/* ---------------------------------------------------------------- helpers */

/* the device modules read the SI copy of a spec (dr_model.si); SI(&sp) converts a test's
   spec at the call, so a test may still change sp between calls */
static dr_spec_si si_of(const dr_spec *sp) {
  dr_spec_si si;
  dr_spec_to_si(sp, &si);
  return si;
}
#define SI(sp) ((const dr_spec_si *)(dr_spec_si[1]){si_of(sp)})

static void q_mul(double o[4], const double a[4], const double b[4]) {
  double x = a[3] * b[0] + b[3] * a[0] + a[1] * b[2] - a[2] * b[1];
  double y = a[3] * b[1] + b[3] * a[1] + a[2] * b[0] - a[0] * b[2];
  double z = a[3] * b[2] + b[3] * a[2] + a[0] * b[1] - a[1] * b[0];
  double w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
  o[0] = x; o[1] = y; o[2] = z; o[3] = w;
}
static void q_exp(double o[4], const double v[3]) {
  double a = v3_norm(v), s = a > 0 ? sin(0.5 * a) / a : 0.5;
  o[0] = v[0] * s; o[1] = v[1] * s; o[2] = v[2] * s; o[3] = cos(0.5 * a);
}
/* rad, angle of the rotation between two unit quaternions */
static double q_angle(const double a[4], const double b[4]) {
  double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return 2.0 * acos(d > 1 ? 1 : d);
}
static double mean_of(const double *x, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += x[i];
  return s / n;
}
static double std_of(const double *x, int n) {
  double m = mean_of(x, n), s = 0;
  for (int i = 0; i < n; i++) s += (x[i] - m) * (x[i] - m);
  return sqrt(s / (n - 1));
}

static dr_spec powered_spec(void) {
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_PITCH;
  return sp;
}

/* ---------------------------------------------------------------- stage */

static void test_stage_resolution(void) {
  dr_spec sp = dr_default_spec();
  double per_mm = dr_stage_usteps_per_m(SI(&sp)) / 1000.0;
  fprintf(stderr, "   microsteps per mm: %.4f, travel limit %ld microsteps\n", per_mm,
          dr_stage_travel_usteps(SI(&sp)));
  ENSURE_NEAR(per_mm, 84.88, 0.1);
  ENSURE(dr_stage_travel_usteps(SI(&sp)) == 1697);
}

typedef struct move_log {
  double t_done;    /* s, first time the axis is at the goal and at rest */
  double t_moving;  /* s */
  double max_rate;  /* microsteps/s */
  double max_accel; /* m/s^2, from rate differences */
  double max_pulse_rate; /* microsteps/s, pulses per step / h */
  int whole;        /* rotor always a whole microstep */
  int within;       /* rotor and counter always within +-travel */
} move_log;

/* x carriage from start to target with a carriage that follows the field exactly */
static move_log run_move(const dr_spec *sp, double h, double start, double target, double T,
                         double t_reverse, double target2) {
  dr_stage s;
  double st[2] = {start, 0.0};
  dr_stage_init(&s, SI(sp), st);
  double k = dr_stage_usteps_per_m(SI(sp));
  long lim = dr_stage_travel_usteps(SI(sp));
  move_log L = {-1, 0, 0, 0, 0, 1, 1};
  double actual[2] = {start, 0.0}, prev_rate = 0.0;
  int n = (int)lround(T / h);
  for (int i = 0; i < n; i++) {
    double t = i * h;
    double tg[2] = {t >= t_reverse ? target2 : target, 0.0}, rp[2], rv[2];
    long c0 = s.axis[0].counter;
    dr_stage_update(&s, SI(sp), h, tg, actual, rp, rv);
    const dr_stage_axis *a = &s.axis[0];
    actual[0] = rp[0] + rv[0] * h; /* ideal carriage: ends the step on the field */
    double r = fabs(a->rate);
    if (r > L.max_rate) L.max_rate = r;
    double acc = fabs(a->rate - prev_rate) / h / k;
    if (acc > L.max_accel) L.max_accel = acc;
    prev_rate = a->rate;
    double pr = labs(a->counter - c0) / h;
    if (pr > L.max_pulse_rate) L.max_pulse_rate = pr;
    double f = a->rotor * k;
    if (fabs(f - round(f)) > 1e-6) L.whole = 0;
    if (labs(a->counter) > lim || labs(a->field) > lim) L.within = 0;
    if (L.t_done < 0 && t + h > t_reverse && !a->moving && a->rate == 0.0 && a->counter == a->goal)
      L.t_done = t; /* start of the first idle step = end of the move */
  }
  L.t_moving = s.axis[0].t_moving;
  return L;
}

static void test_stage_move(void) {
  dr_spec sp = powered_spec();
  double k = dr_stage_usteps_per_m(SI(&sp));
  double tm = dr_stage_move_time(SI(&sp), 0.020);
  const double hs[2] = {1e-3, 1e-4};
  for (int j = 0; j < 2; j++) {
    move_log L = run_move(&sp, hs[j], -0.010, 0.010, 0.5, 0.0, 0.010);
    fprintf(stderr,
            "   20 mm move, h=%g: done at %.5f s, stepping %.5f s, analytic %.5f s; max rate %.1f/s, "
            "max accel %.4f m/s^2, max pulses/h %.0f/s\n",
            hs[j], L.t_done, L.t_moving, tm, L.max_rate, L.max_accel, L.max_pulse_rate);
    /* the acceleration-limited profile (physics.md section 2): n microsteps at amax up to the
       rate limit vmax, cruise, brake: n / vmax + vmax / amax once n >= vmax^2 / amax */
    double n = round(0.020 * k), amax = sp.stage_max_accel * k, vmax = sp.stage_max_step_rate;
    ENSURE(n >= vmax * vmax / amax); /* a 20 mm move reaches the rate limit */
    ENSURE_NEAR(tm, n / vmax + vmax / amax, 1e-12);
    /* done = the start of the first idle step: within one step after the profile ends */
    ENSURE(L.t_done >= tm - 1e-9 && L.t_done < tm + hs[j] + 1e-9);
    ENSURE_NEAR(L.t_moving, tm, 1e-6); /* summed step times: rounding only */
    ENSURE(L.max_rate <= sp.stage_max_step_rate * (1 + 1e-12));
    ENSURE(L.max_accel <= sp.stage_max_accel * (1 + 1e-9));
    ENSURE(L.max_pulse_rate <= sp.stage_max_step_rate + 1.0 / hs[j] + 1e-6);
    ENSURE(L.whole);
    ENSURE(L.within);
  }
  /* short move: triangle profile */
  move_log S = run_move(&sp, 1e-3, 0.0, 0.002, 0.2, 0.0, 0.002);
  ENSURE_NEAR(S.t_moving, dr_stage_move_time(SI(&sp), 0.002), 1e-9);
  ENSURE_NEAR(dr_stage_move_time(SI(&sp), 0.002), 2 * sqrt(round(0.002 * k) / (sp.stage_max_accel * k)), 1e-12);
  /* reversal mid-move: the re-plan keeps the limits */
  move_log R = run_move(&sp, 1e-3, -0.010, 0.010, 0.6, 0.05, -0.015);
  fprintf(stderr, "   reversal at 0.05 s: max accel %.4f m/s^2, max rate %.1f/s\n", R.max_accel,
          R.max_rate);
  ENSURE(R.max_accel <= sp.stage_max_accel * (1 + 1e-9));
  ENSURE(R.max_rate <= sp.stage_max_step_rate * (1 + 1e-12));
  ENSURE(R.t_done > 0.05);
  ENSURE(R.whole && R.within);
}

static void test_stage_end_stop(void) {
  dr_spec sp = powered_spec();
  dr_stage s;
  double z[2] = {0, 0}, act[2] = {0, 0}, rp[2], rv[2];
  dr_stage_init(&s, SI(&sp), z);
  double tg[2] = {0.050, -0.100};
  int ok = 1;
  for (int i = 0; i < 1000; i++) {
    dr_stage_update(&s, SI(&sp), 1e-3, tg, act, rp, rv);
    for (int a = 0; a < 2; a++) {
      act[a] = rp[a] + rv[a] * 1e-3;
      if (fabs(s.axis[a].rotor) > sp.stage_travel) ok = 0;
    }
  }
  long lim = dr_stage_travel_usteps(SI(&sp));
  fprintf(stderr, "   end stops: x at %ld, y at %ld microsteps (limit %ld)\n", s.axis[0].counter,
          s.axis[1].counter, lim);
  ENSURE(ok);
  ENSURE(s.axis[0].counter == lim && s.axis[0].field == lim);
  ENSURE(s.axis[1].counter == -lim && s.axis[1].field == -lim);
  ENSURE(s.axis[0].rate == 0.0 && !s.axis[0].moving);

  /* without homing the counter is off by the start offset: the limit switch (field frame)
   * still stops the carriage at the end although the counter has not reached its goal */
  dr_spec nh = powered_spec();
  nh.stage_homing = 0;
  double st[2] = {0.015, 0.0};
  dr_stage_init(&s, SI(&nh), st);
  ENSURE(s.axis[0].counter == 0);
  ENSURE(s.axis[0].field == lround(0.015 * dr_stage_usteps_per_m(SI(&nh))));
  double a2[2] = {0.015, 0.0}, tc[2] = {0.0, 0.0};
  for (int i = 0; i < 100; i++) dr_stage_update(&s, SI(&nh), 1e-3, tc, a2, rp, rv);
  ENSURE(s.axis[0].counter == 0 && s.axis[0].field == lround(0.015 * dr_stage_usteps_per_m(SI(&nh))));
  double t2[2] = {0.015, 0.0};
  for (int i = 0; i < 500; i++) {
    dr_stage_update(&s, SI(&nh), 1e-3, t2, a2, rp, rv);
    a2[0] = rp[0] + rv[0] * 1e-3;
  }
  fprintf(stderr, "   no homing: counter %ld, field %ld (limit %ld)\n", s.axis[0].counter,
          s.axis[0].field, lim);
  ENSURE(s.axis[0].field == lim);
  ENSURE(s.axis[0].counter < s.axis[0].goal);
  ENSURE(s.axis[0].missed == 0);
}

static void test_stage_pole_slip(void) {
  dr_spec sp = powered_spec();
  dr_stage s;
  double z[2] = {0, 0}, act[2] = {0, 0}, rp[2], rv[2];
  dr_stage_init(&s, SI(&sp), z);
  double tg[2] = {0.010, 0.0};
  double k = dr_stage_usteps_per_m(SI(&sp));
  double max_lag = 0;
  for (int i = 0; i < 300; i++) { /* load stuck at 0 */
    dr_stage_update(&s, SI(&sp), 1e-3, tg, act, rp, rv);
    if (fabs(rp[0] * k) > max_lag) max_lag = fabs(rp[0] * k);
  }
  const dr_stage_axis *a = &s.axis[0];
  fprintf(stderr, "   stuck load: %d slips, %ld microsteps missed, counter %ld, field %ld, max lag %.0f\n",
          a->slips, a->missed, a->counter, a->field, max_lag);
  ENSURE(a->slips > 0);
  ENSURE(a->missed == (long)a->slips * 4 * sp.stage_microsteps);
  ENSURE(a->counter - a->field == a->missed); /* all slips backward here; the counter does not know */
  ENSURE(a->counter == a->goal);
  ENSURE(max_lag <= 2.0 * sp.stage_microsteps + 1e-9);
  ENSURE(s.axis[1].slips == 0 && s.axis[1].missed == 0);
}

static void test_stage_energy(void) {
  dr_spec sp = powered_spec();
  dr_stage s;
  double z[2] = {0, 0}, act[2] = {0, 0}, rp[2], rv[2];
  double h = 1e-3;
  dr_stage_init(&s, SI(&sp), z);
  for (int i = 0; i < 1000; i++) dr_stage_update(&s, SI(&sp), h, z, act, rp, rv);
  double e_hold = sp.stage_supply_voltage * sp.stage_current_hold * 1.0;
  fprintf(stderr, "   1 s hold: %.6f J per axis (V I_hold t = %.6f J)\n", s.axis[0].energy, e_hold);
  ENSURE_NEAR(s.axis[0].energy, e_hold, 1e-9);
  ENSURE_NEAR(s.axis[1].energy, e_hold, 1e-9);

  /* 1 s with a 20 mm move on x: E = V (I_hold (T - t_m) + I_move t_m) */
  double st[2] = {-0.010, 0.0};
  dr_stage_init(&s, SI(&sp), st);
  double tg[2] = {0.010, 0.0}, a2[2] = {-0.010, 0.0};
  for (int i = 0; i < 1000; i++) {
    dr_stage_update(&s, SI(&sp), h, tg, a2, rp, rv);
    a2[0] = rp[0] + rv[0] * h;
  }
  double tm = dr_stage_move_time(SI(&sp), 0.020);
  double e_move = sp.stage_supply_voltage * (sp.stage_current_hold * (1.0 - tm) + sp.stage_current_move * tm);
  fprintf(stderr, "   1 s with a 20 mm move: %.6f J (formula %.6f J; move adds %.6f J over holding)\n",
          s.axis[0].energy, e_move, s.axis[0].energy - e_hold);
  ENSURE_NEAR(s.axis[0].energy, e_move, 1e-8);
  ENSURE_NEAR(s.axis[0].energy - e_hold,
              sp.stage_supply_voltage * (sp.stage_current_move - sp.stage_current_hold) * tm, 1e-8);
  ENSURE_NEAR(s.axis[1].energy, e_hold, 1e-9);
  ENSURE_NEAR(dr_stage_energy(&s), e_move + e_hold, 1e-8);

  /* mode off: locked, unpowered, nothing drawn */
  dr_spec off = dr_default_spec();
  ENSURE(off.controller_mode == DR_MODE_OFF);
  dr_stage_init(&s, SI(&off), z);
  ENSURE(!s.powered);
  for (int i = 0; i < 1000; i++) dr_stage_update(&s, SI(&off), h, tg, act, rp, rv);
  ENSURE(dr_stage_energy(&s) == 0.0);
  ENSURE(s.axis[0].counter == 0 && rv[0] == 0.0 && rp[0] == 0.0);
}

/* ---------------------------------------------------------------- IMU */

static dr_spec quiet_spec(void) {
  dr_spec sp = dr_default_spec();
  sp.imu_gyro_noise = 0;
  sp.imu_accel_noise = 0;
  for (int i = 0; i < 3; i++) sp.imu_gyro_bias[i] = sp.imu_accel_bias[i] = 0;
  sp.imu_latency = 0;
  sp.estimator_calib_time = 0;
  return sp;
}

static void test_imu_noise_and_bias(void) {
  enum { N = 10000 };
  static double gx[N], gz[N], ay[N];
  dr_spec sp = dr_default_spec();
  dr_imu imu;
  dr_imu_init(&imu, SI(&sp), 12345, 3);
  double w[3] = {0.2, -0.1, 0.3}, f[3] = {0, 0, 9.81};
  dr_imu_reading r;
  int n = 0;
  for (long i = 0; n < N; i++) {
    if (dr_imu_sample(&imu, SI(&sp), i * 1e-3, w, f, &r)) {
      gx[n] = r.gyro[0] - w[0];
      gz[n] = r.gyro[2] - w[2];
      ay[n] = r.accel[1] - f[1];
      n++;
    }
  }
  double sg = sp.imu_gyro_noise * DR_DEG * sqrt(sp.imu_rate);
  double sa = sp.imu_accel_noise * sqrt(sp.imu_rate);
  double mg = std_of(gx, N), ma = std_of(ay, N);
  fprintf(stderr, "   gyro noise std %.6e rad/s (expected %.6e, ratio %.4f); accel %.6e m/s^2 (%.6e, %.4f)\n",
          mg, sg, mg / sg, ma, sa, ma / sa);
  ENSURE(fabs(mg / sg - 1) < 0.05);
  ENSURE(fabs(ma / sa - 1) < 0.05);
  double bx = sp.imu_gyro_bias[0] * DR_DEG, bz = sp.imu_gyro_bias[2] * DR_DEG;
  fprintf(stderr, "   gyro mean error x %.6e (bias %.6e), z %.6e (bias %.6e) rad/s\n", mean_of(gx, N), bx,
          mean_of(gz, N), bz);
  ENSURE_NEAR(mean_of(gx, N), bx, 5 * sg / sqrt(N));
  ENSURE_NEAR(mean_of(gz, N), bz, 5 * sg / sqrt(N));
  ENSURE_NEAR(mean_of(ay, N), sp.imu_accel_bias[1], 5 * sa / sqrt(N));

  /* same (seed, trial) replays bit for bit; another trial differs */
  dr_imu a, b, c;
  dr_imu_init(&a, SI(&sp), 9, 1);
  dr_imu_init(&b, SI(&sp), 9, 1);
  dr_imu_init(&c, SI(&sp), 9, 2);
  int same = 1, diff = 0;
  for (int i = 0; i < 100; i++) {
    dr_imu_reading ra, rb, rc;
    int ka = dr_imu_sample(&a, SI(&sp), i * 1e-3, w, f, &ra);
    int kb = dr_imu_sample(&b, SI(&sp), i * 1e-3, w, f, &rb);
    int kc = dr_imu_sample(&c, SI(&sp), i * 1e-3, w, f, &rc);
    if (ka != kb || (ka && memcmp(&ra, &rb, sizeof ra))) same = 0;
    if (ka && kc && ra.gyro[0] != rc.gyro[0]) diff = 1;
  }
  ENSURE(same && diff);
}

static void test_imu_latency_and_rate(void) {
  const double lats[2] = {0.002, 0.0025};
  for (int j = 0; j < 2; j++) {
    dr_spec sp = quiet_spec();
    sp.imu_latency = lats[j];
    dr_imu imu;
    dr_imu_init(&imu, SI(&sp), 1, 0);
    double h = 1e-4, f[3] = {0, 0, 0}, t_seen = -1, t_meas = -1;
    dr_imu_reading r;
    for (long i = 0; i < 3000; i++) {
      double t = i * h, w[3] = {t >= 0.1 - 1e-12 ? 1.0 : 0.0, 0, 0};
      if (dr_imu_sample(&imu, SI(&sp), t, w, f, &r) && r.gyro[0] == 1.0 && t_seen < 0) {
        t_seen = t;
        t_meas = r.t;
      }
    }
    fprintf(stderr, "   rate step at 0.1 s (measured %.6f s) seen at %.6f s, latency %.4f s\n", t_meas, t_seen,
            sp.imu_latency);
    ENSURE_NEAR(t_meas, 0.1, 1e-9);
    ENSURE_NEAR(t_seen - 0.1, sp.imu_latency, 1e-9);
  }
  /* samples at imu.rate with a physics step 10x finer */
  dr_spec sp = quiet_spec();
  sp.imu_latency = 0.002;
  dr_imu imu;
  dr_imu_init(&imu, SI(&sp), 1, 0);
  double w[3] = {0, 0, 0}, f[3] = {0, 0, 0}, h = 1e-4;
  int n = 0, dt_ok = 1;
  dr_imu_reading r;
  for (long i = 0; i < 10000; i++) {
    if (dr_imu_sample(&imu, SI(&sp), i * h, w, f, &r)) {
      if (n > 0 && fabs(r.dt - 1.0 / sp.imu_rate) > 1e-9) dt_ok = 0;
      if (n == 0 && r.dt != 0.0) dt_ok = 0;
      n++;
    }
  }
  fprintf(stderr, "   readings in 1 s at h=1e-4: %d (rate %g Hz, latency 2 samples)\n", n, sp.imu_rate);
  ENSURE(n == 998);
  ENSURE(dt_ok);
  /* spec check for the ring */
  char err[160];
  sp.imu_latency = 1.0;
  ENSURE(dr_imu_check_spec(&sp, err, sizeof err) != 0);
  sp.imu_latency = 0.2;
  ENSURE(dr_imu_check_spec(&sp, err, sizeof err) == 0);
}

/* ---------------------------------------------------------------- estimator */

static void test_estimator_integration(void) {
  dr_spec sp = quiet_spec();
  double q0[4], w[3] = {40 * DR_DEG, -25 * DR_DEG, 60 * DR_DEG}, f[3] = {0, 0, 0};
  quat_from_euler(q0, 10 * DR_DEG, -5 * DR_DEG, 30 * DR_DEG);
  dr_imu imu;
  dr_estimator e;
  dr_imu_init(&imu, SI(&sp), 5, 0);
  dr_estimator_init(&e, SI(&sp), q0, 5, 0);
  dr_imu_reading r;
  for (long i = 0; i <= 1000; i++)
    if (dr_imu_sample(&imu, SI(&sp), i * 1e-3, w, f, &r)) dr_estimator_update(&e, SI(&sp), &r, r.dt);
  double rv[3], dq[4], qt[4];
  v3_scale(rv, w, e.t);
  q_exp(dq, rv);
  q_mul(qt, q0, dq);
  double err = q_angle(e.q, qt) / DR_DEG;
  fprintf(stderr, "   constant rate for %.3f s: error %.3e deg (%ld readings, %ld with accel)\n", e.t, err,
          e.n_updates, e.n_accel);
  ENSURE_NEAR(e.t, 1.0, 1e-9);
  ENSURE(err < 0.01);
  ENSURE(e.n_accel == 0);
  double rates[3];
  dr_estimator_rates(&e, rates);
  ENSURE_NEAR(rates[2], w[2], 1e-12);
}

static void test_estimator_gate(void) {
  dr_spec sp = quiet_spec();
  double q0[4];
  quat_from_euler(q0, 4 * DR_DEG, -3 * DR_DEG, 0);
  dr_estimator e;
  dr_estimator_init(&e, SI(&sp), q0, 1, 0);
  dr_imu_reading r = {0, 1e-3, {0, 0, 0}, {0.5, -0.3, 0.2}}; /* free fall: drag only, nonsense direction */
  for (int i = 0; i < 1000; i++) {
    r.t = i * 1e-3;
    dr_estimator_update(&e, SI(&sp), &r, r.dt);
  }
  double d_ff = q_angle(e.q, q0);
  fprintf(stderr, "   free fall, wrong accel for 1 s: estimate moved %.3e deg, corrections %ld\n",
          d_ff / DR_DEG, e.n_accel);
  ENSURE(d_ff < 1e-10);
  ENSURE(e.n_accel == 0);
  /* the same direction at |a| = g would have been trusted */
  double an = v3_norm(r.accel);
  v3_scale(r.accel, r.accel, sp.sim_gravity / an);
  dr_estimator_update(&e, SI(&sp), &r, r.dt);
  ENSURE(e.accel_used);
  ENSURE(q_angle(e.q, q0) > 1e-6);
  /* gate edges: 1.05 g trusted, 1.15 g not (gate 0.1) */
  dr_imu_reading r2 = {0, 1e-3, {0, 0, 0}, {0, 0, 1.05 * sp.sim_gravity}};
  dr_estimator_update(&e, SI(&sp), &r2, r2.dt);
  ENSURE(e.accel_used);
  r2.accel[2] = 1.15 * sp.sim_gravity;
  dr_estimator_update(&e, SI(&sp), &r2, r2.dt);
  ENSURE(!e.accel_used);
}

static void test_estimator_convergence(void) {
  dr_spec sp = quiet_spec();
  double q0[4], g = sp.sim_gravity;
  quat_from_euler(q0, 5 * DR_DEG, 0, 0.3);
  dr_estimator e;
  dr_estimator_init(&e, SI(&sp), q0, 1, 0);
  /* truth: level and still, so the accelerometer reads +g up */
  dr_imu_reading r = {0, 1e-3, {0, 0, 0}, {0, 0, g}};
  double roll0, roll1, yaw0, yaw1;
  dr_estimator_angles(&e, &roll0, NULL, &yaw0);
  for (int i = 0; i < 1000; i++) dr_estimator_update(&e, SI(&sp), &r, r.dt);
  dr_estimator_angles(&e, &roll1, NULL, &yaw1);
  double k = log(roll0 / roll1) / 1.0;
  fprintf(stderr, "   tilt 5 deg -> %.4f deg after 1 s: rate %.4f 1/s (accel_gain %.2f); yaw change %.2e rad\n",
          roll1 / DR_DEG, k, sp.estimator_accel_gain, yaw1 - yaw0);
  ENSURE(fabs(k / sp.estimator_accel_gain - 1) < 0.02);
  ENSURE(fabs(yaw1 - yaw0) < 1e-3);
}

static void test_estimator_calibration(void) {
  enum { N = 4000 };
  static double off[3 * N], rl[N], pt[N];
  const double Ts[2] = {1.0, 4.0};
  for (int j = 0; j < 2; j++) {
    dr_spec sp = dr_default_spec();
    sp.estimator_calib_time = Ts[j];
    double q0[4];
    quat_from_euler(q0, 3 * DR_DEG, -2 * DR_DEG, 1.0);
    double r0 = 3 * DR_DEG, p0 = -2 * DR_DEG;
    for (int i = 0; i < N; i++) {
      dr_estimator e;
      dr_estimator_init(&e, SI(&sp), q0, 777, (uint64_t)i);
      for (int a = 0; a < 3; a++) off[3 * i + a] = e.gyro_offset[a] - sp.imu_gyro_bias[a] * DR_DEG;
      double r, p;
      dr_estimator_angles(&e, &r, &p, NULL);
      rl[i] = r - r0;
      pt[i] = p - p0;
    }
    double sg = sp.imu_gyro_noise * DR_DEG / sqrt(Ts[j]);
    double sa = sp.imu_accel_noise / sqrt(Ts[j]) / sp.sim_gravity;
    double so = std_of(off, 3 * N), sr = std_of(rl, N), spp = std_of(pt, N);
    fprintf(stderr,
            "   calib T=%g s: offset error std %.4e rad/s (D/sqrt(T) %.4e, %.4f); roll %.4e, pitch %.4e rad "
            "(expected %.4e: %.4f, %.4f)\n",
            Ts[j], so, sg, so / sg, sr, spp, sa, sr / sa, spp / sa);
    ENSURE(fabs(so / sg - 1) < 0.05);
    ENSURE(fabs(sr / sa - 1) < 0.05);
    ENSURE(fabs(spp / sa - 1) < 0.05);
    ENSURE(fabs(mean_of(off, 3 * N)) < 5 * sg / sqrt(3 * N));
  }
  /* no still period: offset 0, attitude exact */
  dr_spec sp = dr_default_spec();
  sp.estimator_calib_time = 0;
  double q0[4];
  quat_from_euler(q0, 3 * DR_DEG, -2 * DR_DEG, 1.0);
  dr_estimator e;
  dr_estimator_init(&e, SI(&sp), q0, 1, 2);
  ENSURE(e.gyro_offset[0] == 0 && e.gyro_offset[1] == 0 && e.gyro_offset[2] == 0);
  ENSURE(q_angle(e.q, q0) < 1e-12);
}

/* ---------------------------------------------------------------- controller */

/* hold roll/pitch (deg) for T s at a 1 ms physics step; returns the last target */
static void ctl_hold(dr_controller *c, const dr_spec *sp, double *t, double roll_deg, double pitch_deg,
                     const double rates[3], double T, double target[2]) {
  int n = (int)lround(T / 1e-3);
  for (int i = 0; i < n; i++) {
    dr_controller_update(c, SI(sp), *t, roll_deg * DR_DEG, pitch_deg * DR_DEG, rates, target);
    *t += 1e-3;
  }
}

static void ctl_once(const dr_spec *sp, double roll_deg, double pitch_deg, double target[2]) {
  dr_controller c;
  double z[3] = {0, 0, 0};
  dr_controller_init(&c, SI(sp));
  ENSURE(dr_controller_update(&c, SI(sp), 0.0, roll_deg * DR_DEG, pitch_deg * DR_DEG, z, target) == 1);
}

static void test_controller_map(void) {
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_PITCH;
  sp.controller_law = DR_LAW_MAP;
  double tr = sp.stage_travel, th = sp.controller_theta_max;
  const double angles[] = {3, 5, 10, 15, 19.9, 20, 25, 60, -3, -10, -30};
  int lin = 1, sat = 1;
  for (size_t i = 0; i < sizeof angles / sizeof angles[0]; i++) {
    double a = angles[i], ty[2], tx[2];
    ctl_once(&sp, a, 0, ty);
    ctl_once(&sp, 0, a, tx);
    double want = tr * fmax(-1, fmin(1, a / th));
    if (fabs(ty[1] - want) > 1e-12 || fabs(tx[0] + want) > 1e-12) lin = 0;
    if (fabs(ty[1]) > tr || fabs(tx[0]) > tr) sat = 0;
  }
  double a5[2], a10[2], a60[2];
  ctl_once(&sp, 5, 0, a5);
  ctl_once(&sp, 10, 0, a10);
  ctl_once(&sp, 60, 0, a60);
  fprintf(stderr, "   map: roll 5 -> y %.4f mm, 10 -> %.4f mm, 60 -> %.4f mm\n", a5[1] * 1e3, a10[1] * 1e3,
          a60[1] * 1e3);
  ENSURE(lin && sat);
  ENSURE_NEAR(a10[1], 2 * a5[1], 1e-15);
  ENSURE(a60[1] == tr);
}

static void test_controller_latch(void) {
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_ONLY;
  sp.controller_law = DR_LAW_MAP;
  dr_controller c;
  dr_controller_init(&c, SI(&sp));
  double t = 0, tg[2], z[3] = {0, 0, 0};
  const double seq[] = {0.5, 1.5, 2.5, 1.5, 0.8, 1.5, -2.5, -1.5, -0.5};
  const int tracking[] = {0, 0, 1, 1, 0, 0, 1, 1, 0};
  int ok = 1;
  for (size_t i = 0; i < sizeof seq / sizeof seq[0]; i++) {
    ctl_hold(&c, &sp, &t, seq[i], 0, z, 0.3, tg);
    int tr = tg[1] != 0.0;
    if (tr != tracking[i]) ok = 0;
    fprintf(stderr, "   latch: roll %+.1f deg -> y %+.4f mm%s\n", seq[i], tg[1] * 1e3,
            tr == tracking[i] ? "" : "  <- wrong");
  }
  ENSURE(ok);
}

static void test_controller_modes(void) {
  const int laws[2] = {DR_LAW_MAP, DR_LAW_PID};
  for (int l = 0; l < 2; l++) {
    dr_spec sp = dr_default_spec();
    sp.controller_law = laws[l];
    double t, tg[2], z[3] = {0, 0, 0};
    dr_controller c;
    sp.controller_mode = DR_MODE_ROLL_ONLY;
    dr_controller_init(&c, SI(&sp));
    t = 0;
    ctl_hold(&c, &sp, &t, 5, 5, z, 0.5, tg);
    ENSURE(tg[0] == 0.0 && tg[1] > 0.0);
    sp.controller_mode = DR_MODE_OFF;
    dr_controller_init(&c, SI(&sp));
    t = 0;
    ctl_hold(&c, &sp, &t, 10, 10, z, 0.5, tg);
    ENSURE(tg[0] == 0.0 && tg[1] == 0.0);
    sp.controller_mode = DR_MODE_CENTER;
    dr_controller_init(&c, SI(&sp));
    t = 0;
    ctl_hold(&c, &sp, &t, 10, 10, z, 0.5, tg);
    ENSURE(tg[0] == 0.0 && tg[1] == 0.0);
  }
  /* runs at controller.rate, holds the command in between */
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_PITCH;
  dr_controller c;
  dr_controller_init(&c, SI(&sp));
  double z[3] = {0, 0, 0}, tg[2], last[2] = {0, 0};
  int n = 0, held = 1;
  for (int i = 0; i < 1000; i++) {
    double roll = (5 + 0.01 * i) * DR_DEG;
    if (dr_controller_update(&c, SI(&sp), i * 1e-3, roll, 0, z, tg)) {
      n++;
      last[0] = tg[0];
      last[1] = tg[1];
    } else if (tg[0] != last[0] || tg[1] != last[1]) {
      held = 0;
    }
  }
  fprintf(stderr, "   controller updates in 1 s: %d (rate %g Hz)\n", n, sp.controller_rate);
  ENSURE(n == (int)sp.controller_rate);
  ENSURE(held);
}

static void test_controller_pid(void) {
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_PITCH;
  sp.controller_law = DR_LAW_PID;
  dr_controller c;
  dr_controller_init(&c, SI(&sp));
  double z[3] = {0, 0, 0}, tg[2];
  /* step to 5 deg roll: the output low-pass rises toward kp e */
  double want = sp.controller_kp * 5 * DR_DEG, first = -1, prev = 0;
  int mono = 1;
  for (int i = 0; i < 1000; i++) {
    if (dr_controller_update(&c, SI(&sp), i * 1e-3, 5 * DR_DEG, 0, z, tg)) {
      if (first < 0) first = tg[1];
      if (tg[1] < prev - 1e-15) mono = 0;
      prev = tg[1];
    }
  }
  fprintf(stderr, "   pid step 5 deg: first %.4f mm, after 1 s %.4f mm, kp e %.4f mm\n", first * 1e3, tg[1] * 1e3,
          want * 1e3);
  ENSURE(first > 0 && first < 0.5 * want);
  ENSURE(mono);
  ENSURE_NEAR(tg[1], want, 1e-6 * want);
  ENSURE(tg[0] == 0.0);
  /* large angle, rates and an integral term: bounded by travel, integral does not wind up */
  sp.controller_ki = 0.5;
  dr_controller_init(&c, SI(&sp));
  double w[3] = {3.0, -3.0, 0}, maxabs = 0, t = 0;
  for (int i = 0; i < 3000; i++, t += 1e-3) {
    dr_controller_update(&c, SI(&sp), t, 60 * DR_DEG, -60 * DR_DEG, w, tg);
    maxabs = fmax(maxabs, fmax(fabs(tg[0]), fabs(tg[1])));
  }
  fprintf(stderr, "   pid saturated 3 s: max |target| %.4f mm (travel %.1f mm), ki*integral %.4f mm\n", maxabs * 1e3,
          sp.stage_travel * 1e3, sp.controller_ki * c.integ[0] * 1e3);
  ENSURE(maxabs <= sp.stage_travel);
  ENSURE_NEAR(tg[1], sp.stage_travel, 1e-6);
  ENSURE_NEAR(tg[0], sp.stage_travel, 1e-6); /* pitch -60 (nose up): battery forward */
  ENSURE(fabs(sp.controller_ki * c.integ[0]) <= sp.stage_travel);
  /* after saturation the output comes back at once when the angle reverses (no windup) */
  ctl_hold(&c, &sp, &t, -10, 0, z, 0.5, tg);
  ENSURE(tg[1] < 0.0);
}

static void test_controller_sign(void) {
  const int laws[2] = {DR_LAW_MAP, DR_LAW_PID};
  for (int l = 0; l < 2; l++) {
    dr_spec sp = dr_default_spec();
    sp.controller_mode = DR_MODE_ROLL_PITCH;
    sp.controller_law = laws[l];
    dr_controller c;
    double t = 0, z[3] = {0, 0, 0}, tr[2], tp[2];
    dr_controller_init(&c, SI(&sp));
    ctl_hold(&c, &sp, &t, 5, 0, z, 0.5, tr);
    dr_controller_init(&c, SI(&sp));
    t = 0;
    ctl_hold(&c, &sp, &t, 0, 5, z, 0.5, tp);
    fprintf(stderr, "   sign (%s): roll +5 -> y %+.4f mm; pitch +5 -> x %+.4f mm\n", l ? "pid" : "map",
            tr[1] * 1e3, tp[0] * 1e3);
    ENSURE(tr[1] > 0.0 && tr[0] == 0.0);
    ENSURE(tp[0] < 0.0 && tp[1] == 0.0);
  }
}

int main(void) {
  RUN_TEST(test_stage_resolution);
  RUN_TEST(test_stage_move);
  RUN_TEST(test_stage_end_stop);
  RUN_TEST(test_stage_pole_slip);
  RUN_TEST(test_stage_energy);
  RUN_TEST(test_imu_noise_and_bias);
  RUN_TEST(test_imu_latency_and_rate);
  RUN_TEST(test_estimator_integration);
  RUN_TEST(test_estimator_gate);
  RUN_TEST(test_estimator_convergence);
  RUN_TEST(test_estimator_calibration);
  RUN_TEST(test_controller_map);
  RUN_TEST(test_controller_latch);
  RUN_TEST(test_controller_modes);
  RUN_TEST(test_controller_pid);
  RUN_TEST(test_controller_sign);
  return TEST_SUMMARY();
}
