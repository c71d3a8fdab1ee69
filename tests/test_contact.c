/* test_contact.c: Bullet's compliant contact (one capsule on the ground, through the
 * physics shim) against the unilateral Kelvin-Voigt model m x'' = -k x - c x' while the
 * force k x + c x' is positive, integrated finely with RK4. */
#include <math.h>
#include <string.h>

#include "dr_test.h"
#include "physics/phys.h"

typedef struct { double peak, duration, v_out, impulse; } kv_result;

static kv_result kelvin_voigt(double m, double k, double c, double v0) {
  kv_result r = {0, 0, 0, 0};
  double x = 0, v = v0, t = 0, h = 1e-7; /* x: penetration, v its rate */
  for (;;) {
    double f = k * x + c * v;
    if (t > 0 && f <= 0) break;
    if (f > r.peak) r.peak = f;
    r.impulse += f * h;
    /* RK4 on x' = v, v' = -(k x + c v) / m */
    double k1x = v, k1v = -(k * x + c * v) / m;
    double k2x = v + 0.5 * h * k1v, k2v = -(k * (x + 0.5 * h * k1x) + c * (v + 0.5 * h * k1v)) / m;
    double k3x = v + 0.5 * h * k2v, k3v = -(k * (x + 0.5 * h * k2x) + c * (v + 0.5 * h * k2v)) / m;
    double k4x = v + h * k3v, k4v = -(k * (x + h * k3x) + c * (v + h * k3v)) / m;
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += h;
  }
  r.duration = t;
  r.v_out = -v;
  return r;
}

static kv_result bullet(double m, double k, double c, double v0, double h) {
  dr_phys_world_def wd = {0.0, 1, 0.0, 0.6, 0.0, k, c, 20};
  dr_phys *p = dr_phys_create(&wd);
  dr_phys_ground_active(p, 1);
  dr_phys_body_def d;
  memset(&d, 0, sizeof d);
  d.mass = m;
  d.inertia[0] = d.inertia[1] = d.inertia[2] = 1e-3;
  d.n_shapes = 1;
  d.shapes[0].shape = 2;
  d.shapes[0].half[0] = d.shapes[0].half[1] = 0.005;
  d.shapes[0].half[2] = 0.02;
  d.shapes[0].rot[0] = d.shapes[0].rot[4] = d.shapes[0].rot[8] = 1;
  d.pos[2] = 0.025 + 1e-6; /* foot just above the ground */
  d.quat[3] = 1;
  d.vel[2] = -v0;
  dr_phys_add_body(p, &d);
  kv_result r = {0, 0, 0, 0};
  double t = 0, t_on = -1;
  dr_phys_contact cs[8];
  for (int i = 0; i < 1000000 && t < 0.2; i++) {
    dr_phys_step(p, h);
    t += h;
    int n = dr_phys_contacts(p, cs, 8);
    double jz = 0;
    for (int q = 0; q < n && q < 8; q++) jz += cs[q].impulse[2];
    if (jz > 0) {
      if (t_on < 0) t_on = t - h;
      if (jz / h > r.peak) r.peak = jz / h;
      r.impulse += jz;
      r.duration = t - t_on;
    } else if (t_on >= 0) {
      break;
    }
  }
  double v[3];
  dr_phys_get_body(p, 0, NULL, NULL, v, NULL);
  r.v_out = v[2];
  dr_phys_destroy(p);
  return r;
}

static void compare(double c) {
  double m = 0.27, k = 5e4, v0 = 17.0;
  kv_result a = kelvin_voigt(m, k, c, v0), b = bullet(m, k, c, v0, 1e-5);
  fprintf(stderr, "   c=%g: peak %.1f N (analytic %.1f, %+.2f%%), duration %.3f ms (%.3f), rebound %.3f m/s (%.3f), impulse %.4f (%.4f)\n",
          c, b.peak, a.peak, 100 * (b.peak / a.peak - 1), 1e3 * b.duration, 1e3 * a.duration, b.v_out, a.v_out, b.impulse,
          a.impulse);
  ENSURE_NEAR(b.peak, a.peak, 0.03 * a.peak);
  ENSURE_NEAR(b.duration, a.duration, 0.03 * a.duration);
  ENSURE_NEAR(b.v_out, a.v_out, 0.03 * v0);
  ENSURE_NEAR(b.impulse, a.impulse, 0.03 * a.impulse);
}

static void spring_only(void) { compare(0.0); }
static void spring_damper(void) { compare(100.0); }
static void default_damping(void) { compare(200.0); }

int main(void) {
  RUN_TEST(spring_only);
  RUN_TEST(spring_damper);
  RUN_TEST(default_damping);
  return TEST_SUMMARY();
}
