/* test_contact.c: Bullet's compliant contact (one capsule on the ground, through the
 * physics shim) against the unilateral Kelvin-Voigt model m x'' = -k x - c x' and the
 * Hunt-Crossley model m x'' = -k x - lambda x x', while the force is positive, integrated
 * finely with RK4. */
#include <math.h>
#include <string.h>

#include "dr_test.h"
#include "physics/phys.h"

/* duration: time the force exceeds 1 % of its peak (a Hunt-Crossley rebound ends in a long
 * creeping tail of almost no force, which says nothing about the impact) */
typedef struct { double peak, duration, v_out, impulse; } kv_result;
#define DR_FORCE_MAX_SAMPLES 4000000
static double fbuf[DR_FORCE_MAX_SAMPLES];

static double duration_above(const double *f, long n, double h, double frac) {
  double peak = 0;
  for (long i = 0; i < n; i++) peak = fmax(peak, f[i]);
  long c = 0;
  for (long i = 0; i < n; i++) c += f[i] > frac * peak;
  return c * h;
}

/* contact force: Kelvin-Voigt k x + c v (hc = 0) or Hunt-Crossley k x + c x v (hc = 1) */
static double force(double k, double c, int hc, double x, double v) { return k * x + c * (hc ? x : 1.0) * v; }

static kv_result analytic(double m, double k, double c, int hc, double v0) {
  kv_result r = {0, 0, 0, 0};
  double x = 0, v = v0, t = 0, h = 1e-7; /* x: penetration, v its rate */
  long n = 0;
  for (;;) {
    double f = force(k, c, hc, x, v);
    if (t > 0 && f <= 0) break;
    if (n < DR_FORCE_MAX_SAMPLES) fbuf[n++] = f;
    if (f > r.peak) r.peak = f;
    r.impulse += f * h;
    /* RK4 on x' = v, v' = -f(x, v) / m */
    double k1x = v, k1v = -force(k, c, hc, x, v) / m;
    double k2x = v + 0.5 * h * k1v, k2v = -force(k, c, hc, x + 0.5 * h * k1x, v + 0.5 * h * k1v) / m;
    double k3x = v + 0.5 * h * k2v, k3v = -force(k, c, hc, x + 0.5 * h * k2x, v + 0.5 * h * k2v) / m;
    double k4x = v + h * k3v, k4v = -force(k, c, hc, x + h * k3x, v + h * k3v) / m;
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += h;
  }
  r.duration = duration_above(fbuf, n, h, 0.01);
  r.v_out = -v;
  return r;
}

static kv_result bullet(double m, double k, double c, int hc, double v0, double h) {
  dr_phys_world_def wd = {.gravity = 0.0, .ground = 1, .ground_z = 0.0, .friction = 0.6, .restitution = 0.0,
                          .stiffness = k, .damping = hc ? 0.0 : c, .hunt_crossley = hc, .hc_lambda = hc ? c : 0.0,
                          .solver_iterations = 20};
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
  long n = 0;
  dr_phys_contact cs[8];
  for (int i = 0; i < 1000000 && t < 0.2; i++) {
    dr_phys_step(p, h);
    t += h;
    int nc = dr_phys_contacts(p, cs, 8);
    double jz = 0;
    for (int q = 0; q < nc && q < 8; q++) jz += cs[q].impulse[2];
    if (jz > 0) {
      if (t_on < 0) t_on = t - h;
      if (jz / h > r.peak) r.peak = jz / h;
      r.impulse += jz;
      if (n < DR_FORCE_MAX_SAMPLES) fbuf[n++] = jz / h;
    } else if (t_on >= 0) {
      break;
    }
  }
  double v[3];
  dr_phys_get_body(p, 0, NULL, NULL, v, NULL);
  r.v_out = v[2];
  r.duration = duration_above(fbuf, n, h, 0.01);
  dr_phys_destroy(p);
  return r;
}

static void compare_model(double c, int hc) {
  double m = 0.27, k = 5e4, v0 = 17.0;
  kv_result a = analytic(m, k, c, hc, v0), b = bullet(m, k, c, hc, v0, 1e-5);
  fprintf(stderr, "   %s c=%g: peak %.1f N (analytic %.1f, %+.2f%%), duration %.3f ms (%.3f), rebound %.3f m/s (%.3f), impulse %.4f (%.4f)\n",
          hc ? "Hunt-Crossley" : "Kelvin-Voigt", c, b.peak, a.peak, 100 * (b.peak / a.peak - 1), 1e3 * b.duration, 1e3 * a.duration, b.v_out, a.v_out, b.impulse,
          a.impulse);
  ENSURE_NEAR(b.peak, a.peak, 0.03 * a.peak);
  ENSURE_NEAR(b.duration, a.duration, 0.03 * a.duration);
  ENSURE_NEAR(b.v_out, a.v_out, 0.03 * v0);
  ENSURE_NEAR(b.impulse, a.impulse, 0.03 * a.impulse);
}

static void compare(double c) { compare_model(c, 0); }
static void spring_only(void) { compare(0.0); }
static void spring_damper(void) { compare(100.0); }
static void default_damping(void) { compare(200.0); }
/* depth-proportional damping: the force starts at zero, no jump at touchdown */
static void hunt_crossley(void) {
  compare_model(1.0e4, 1);
  compare_model(5.0e4, 1);
}

int main(void) {
  RUN_TEST(spring_only);
  RUN_TEST(spring_damper);
  RUN_TEST(default_damping);
  RUN_TEST(hunt_crossley);
  return TEST_SUMMARY();
}
