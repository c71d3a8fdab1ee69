/* test_gear.c: structure that takes the impact. Compliant gear legs against the two-stage
 * analytic drop (leg spring in series with the ground spring, then bottoming on the stroke),
 * legs that break at gear.fail_force with the impulse balance kept, a prop-first inverted
 * drop, per-leg and per-arm bookkeeping, and the energy audit with the leg springs. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dr_test.h"
#include "loads.h"
#include "mathx.h"
#include "physics/phys.h"
#include "trial_util.h"

/* the four-leg two-stage law on total depth x (all legs equally deep): n legs, each
 * ks = kg kl / (kg + kl) up to x* = s (1 + kl / kg), then kg (x - s) */
static double legs_force(double x, double n, double kg, double kl, double s) {
  if (x <= 0) return 0;
  double ks = kg * kl / (kg + kl), xs = s * (1 + kl / kg);
  return n * (x <= xs ? ks * x : kg * (x - s));
}

/* closed form: the largest force of an undamped drop (mass M at speed v under gravity g) on
 * the two-stage law, from the energy balance 1/2 M v^2 + M g x = integral of F */
static double two_stage_peak(double M, double v, double g, double n, double kg, double kl, double s) {
  double ks = n * kg * kl / (kg + kl), xs = s * (1 + kl / kg), K = n * kg;
  double E0 = 0.5 * M * v * v;
  /* stage 1: 1/2 ks x^2 - M g x - E0 = 0 */
  double x1 = (M * g + sqrt(M * g * M * g + 2 * ks * E0)) / ks;
  if (x1 <= xs) return ks * x1;
  /* stage 2: 1/2 ks xs^2 + 1/2 K ((x-s)^2 - (xs-s)^2) = E0 + M g x; in u = x - s:
     1/2 K u^2 - M g u - (E0 + M g s - 1/2 ks xs^2 + 1/2 K (xs-s)^2) = 0 */
  double C = E0 + M * g * s - 0.5 * ks * xs * xs + 0.5 * K * (xs - s) * (xs - s);
  double u = (M * g + sqrt(M * g * M * g + 2 * K * C)) / K;
  return K * u;
}

/* the same drop integrated (RK4, 1 us): the largest sliding-window mean force over width w,
 * and the instantaneous peak */
static double two_stage_window_peak(double M, double v, double g, double n, double kg, double kl, double s,
                                    double w, double *inst) {
  enum { MAXN = 400000 };
  static double F[MAXN];
  double h = 1e-6, x = 0, u = v;
  int N = 0;
  *inst = 0;
  for (; N < MAXN; N++) {
    double f = legs_force(x, n, kg, kl, s);
    if (x < 0 && N > 0) break;
    F[N] = f;
    if (f > *inst) *inst = f;
#define ACC(xx) (g - legs_force((xx), n, kg, kl, s) / M)
    double k1x = u, k1u = ACC(x);
    double k2x = u + 0.5 * h * k1u, k2u = ACC(x + 0.5 * h * k1x);
    double k3x = u + 0.5 * h * k2u, k3u = ACC(x + 0.5 * h * k2x);
    double k4x = u + h * k3u, k4u = ACC(x + h * k3x);
#undef ACC
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
  }
  int W = (int)lround(w / h);
  double sum = 0, best = 0;
  for (int i = 0; i < N; i++) {
    sum += F[i] - (i >= W ? F[i - W] : 0);
    if (sum > best) best = sum;
  }
  return best / W;
}

/* the law the shim uses: continuous at x*, energy the integral of the force */
static void part_law_is_the_two_stage_spring(void) {
  dr_phys_part_law l = {2e4, 0, 0.015, 0};
  double kg = 5e4, xs = 0.015 * (1 + 2e4 / 5e4);
  double k, xe, d, e0, e1, prev = 0;
  for (int i = 1; i <= 400; i++) {
    double x = 1e-4 * i;
    dr_phys_part_law_eval(&l, kg, x, &k, &xe, &d, &e1);
    ENSURE_NEAR(k * xe, legs_force(x, 1, kg, 2e4, 0.015), 1e-9 * kg);
    /* dE/dx = F (midpoint rule on the piecewise quadratic) */
    dr_phys_part_law_eval(&l, kg, x - 1e-4, &k, &xe, &d, &e0);
    ENSURE_NEAR(e1 - e0, 1e-4 * legs_force(x - 0.5e-4, 1, kg, 2e4, 0.015), 1e-6);
    ENSURE(d >= prev - 1e-15 && d <= 0.015 + 1e-15);
    prev = d;
  }
  dr_phys_part_law_eval(&l, kg, xs, &k, &xe, &d, &e0);
  ENSURE_NEAR(d, 0.015, 1e-12);
}

/* upright drops onto four compliant legs, undamped (leg and ground), below and above the
 * height where the legs bottom: the windowed peak within 3 % of the two-stage solution at
 * sim.contact_substeps = 20 (at the default 10 the stiff second stage loses 3-4 % to the
 * implicit spring's numerical damping: -4.3 % at 1.5 m, -2.2 % at 20, -1.2 % at 40) */
static void upright_drop_on_compliant_legs(void) {
  const char *hs[3] = {"release.height=0.3", "release.height=1.5", "release.height=5"};
  for (int i = 0; i < 3; i++) {
    const char *sets[] = {hs[i], "gear.model=compliant", "gear.damping=0", "ground.damping=0", "gear.fail_force=0",
                          "sim.after_contact=0.1", "sim.contact_substeps=20"};
    dr_result r = tu_run(sets, TU_N(sets), NULL);
    double inst, M = r.total_mass, v = r.impact_speed;
    double ref = two_stage_window_peak(M, v, 9.81, 4, 5e4, 2e4, 0.015, 1e-3, &inst);
    double closed = two_stage_peak(M, v, 9.81, 4, 5e4, 2e4, 0.015);
    double legs = r.loads_gear_leg_peak_force[0] + r.loads_gear_leg_peak_force[1] + r.loads_gear_leg_peak_force[2] +
                  r.loads_gear_leg_peak_force[3];
    fprintf(stderr, "   %s: v %.3f m/s, peak %.1f N (legs %.1f), two-stage window %.1f N (%+.2f %%), instant %.1f N "
                    "(closed form %.1f), bottomed %d, stroke %.2f mm\n",
            hs[i], v, r.loads_peak_total_force, legs, ref, 100 * (r.loads_peak_total_force / ref - 1), inst, closed,
            r.gear_bottomed, 1e3 * r.gear_max_stroke);
    ENSURE_NEAR(inst, closed, 1e-3 * closed); /* the reference integrates the closed form's law */
    ENSURE(fabs(r.loads_peak_total_force / ref - 1) < 0.03);
    ENSURE(fabs(legs / r.loads_peak_total_force - 1) < 0.01); /* symmetric: the four legs carry it all */
    ENSURE(r.gear_bottomed == (i == 0 ? 0 : 4));
    ENSURE(r.gear_failed == 0 && isnan(r.gear_fail_time));
    ENSURE(r.gear_max_stroke <= 0.015 + 1e-9);
    /* per-leg impulses add up to the class's (vertical and aligned when upright) */
    double sj = r.loads_gear_leg_impulse[0] + r.loads_gear_leg_impulse[1] + r.loads_gear_leg_impulse[2] +
                r.loads_gear_leg_impulse[3];
    ENSURE_NEAR(sj, r.loads_gear_impulse, 1e-3 * r.loads_gear_impulse);
  }
}

/* rigid gear: the per-leg peaks are the class peak's quarter, nothing strokes or breaks */
static void rigid_gear_keeps_its_loads(void) {
  const char *sets[] = {"release.height=15"};
  dr_result r = tu_run(sets, TU_N(sets), NULL);
  for (int a = 0; a < 4; a++) ENSURE_NEAR(r.loads_gear_leg_peak_force[a], 0.25 * r.loads_gear_peak_force, 0.01 * r.loads_gear_peak_force);
  ENSURE(r.gear_bottomed == 0 && r.gear_failed == 0 && r.gear_max_stroke == 0);
  /* peak CoM acceleration ~ peak force / M (the window's mean, gravity included) */
  double a_ref = (r.loads_peak_total_force / r.total_mass - 9.81) / 9.81;
  fprintf(stderr, "   rigid 15 m: gear peak %.0f N, peak accel %.1f g (force / M: %.1f g), battery %.1f g\n",
          r.loads_gear_peak_force, r.peak_accel_g, a_ref, r.peak_accel_g_battery);
  ENSURE_NEAR(r.peak_accel_g, a_ref, 0.02 * a_ref);
  /* upright and level, nothing turns: the sliders carry the battery with the frame along z, so
     its centre's acceleration is the CoM's (analytic ratio 1) */
  fprintf(stderr, "   battery / CoM peak acceleration %.6f\n", r.peak_accel_g_battery / r.peak_accel_g);
  ENSURE_NEAR(r.peak_accel_g_battery / r.peak_accel_g, 1.0, 1e-3);
}

/* a leg at gear.fail_force breaks: it carries no more, the next part in line (the under-slung
 * stage) takes the rest, and ground impulse = M dv + M g t still holds to 0.1 % */
static void leg_breaks_and_the_next_part_takes_the_load(void) {
  const char *sets[] = {"release.height=5", "gear.model=compliant", "gear.fail_force=800", "release.roll=3"};
  dr_model *m = tu_model(sets, TU_N(sets));
  dr_state s;
  char err[256];
  ENSURE(dr_state_init(m, &s, 1, 0, err, sizeof err) == 0);
  double v_first[3] = {0, 0, 0}, t_first = 0, leg_after = 0;
  int seen = 0;
  int broken_before = 0;
  while (!dr_step(m, &s)) {
    if (s.contact_seen && !seen) {
      seen = 1;
      t_first = s.t_first;
      memcpy(v_first, s.v_impact, sizeof v_first);
    }
    /* a broken leg's contacts carry nothing from the step after it broke */
    for (int i = 0; i < s.n_contacts; i++) {
      int k = dr_part_of_child(m, s.contacts[i].body, s.contacts[i].child);
      if (k >= 0 && m->parts[k].cls == DR_CLASS_GEAR && ((broken_before >> m->parts[k].arm) & 1))
        leg_after += fabs(s.contacts[i].normal_impulse);
    }
    broken_before = s.gear_broken;
  }
  double M = m->total_mass;
  double expect_z = M * (s.com_vel[2] - v_first[2]) + M * 9.81 * (s.t - t_first);
  dr_result r;
  ENSURE(dr_trial_run(m, 1, 0, &r, NULL, err, sizeof err) == 0);
  fprintf(stderr, "   5 m, fail 800 N: %d legs broke (mask %d) at %.4f s (contact %.4f s), leg peaks %.0f %.0f %.0f %.0f N, "
                  "stage %.3f N s, hub %.3f N s; ground impulse z %.5f vs M dv + M g t %.5f (%+.4f %%)\n",
          r.gear_failed, r.gear_failed_legs, r.gear_fail_time, r.fall_time, r.loads_gear_leg_peak_force[0],
          r.loads_gear_leg_peak_force[1], r.loads_gear_leg_peak_force[2], r.loads_gear_leg_peak_force[3],
          r.loads_stage_impulse, r.loads_hub_impulse, s.J_total[2], expect_z, 100 * (s.J_total[2] / expect_z - 1));
  ENSURE(r.gear_failed >= 1 && r.gear_failed_legs != 0);
  ENSURE(r.gear_fail_time > r.fall_time && r.gear_fail_time < r.fall_time + 0.05);
  for (int a = 0; a < 4; a++)
    if ((r.gear_failed_legs >> a) & 1) {
      ENSURE(r.loads_gear_leg_peak_force[a] > 800);
      ENSURE(r.loads_gear_leg_peak_force[a] < 800 * 1.15); /* broke within a sub-step of reaching it */
    }
  ENSURE(leg_after == 0);
  ENSURE(r.loads_stage_impulse + r.loads_hub_impulse > 0.2 * r.loads_gear_impulse);
  ENSURE_NEAR(s.J_total[2], expect_z, 1e-3 * fabs(expect_z));
  dr_state_free(&s);
  free(m);
}

/* inverted drop: the prop discs strike first; prop + motor + arm take > 90 % of the impulse
 * and every arm set carries a peak */
static void prop_first_inverted_drop(void) {
  const char *sets[] = {"release.height=15", "release.roll=180", "sim.after_contact=0.3"};
  dr_result r = tu_run(sets, TU_N(sets), NULL);
  double sum = r.loads_hub_impulse + r.loads_arm_impulse + r.loads_motor_impulse + r.loads_gear_impulse +
               r.loads_stage_impulse + r.loads_prop_impulse;
  double top = r.loads_prop_impulse + r.loads_motor_impulse + r.loads_arm_impulse;
  fprintf(stderr, "   inverted 15 m: first %s, prop %.3f motor %.3f arm %.3f hub %.3f N s: prop+motor+arm %.1f %%; "
                  "arm sets %.0f %.0f %.0f %.0f N\n",
          dr_contact_part_names[r.first_contact_part], r.loads_prop_impulse, r.loads_motor_impulse, r.loads_arm_impulse,
          r.loads_hub_impulse, 100 * top / sum, r.loads_per_arm_peak_force[0], r.loads_per_arm_peak_force[1],
          r.loads_per_arm_peak_force[2], r.loads_per_arm_peak_force[3]);
  ENSURE(r.first_contact_part == DR_CLASS_PROP);
  ENSURE(top > 0.9 * sum);
  ENSURE(r.loads_prop_impulse > 0);
  for (int a = 0; a < 4; a++) {
    ENSURE(r.loads_per_arm_peak_force[a] > 0);
    ENSURE(r.loads_per_arm_peak_force[a] <= r.loads_prop_peak_force + r.loads_motor_peak_force + r.loads_arm_peak_force + 1e-6);
  }
  /* without the discs the same drop lands on the motors */
  const char *sets0[] = {"release.height=15", "release.roll=180", "sim.after_contact=0.3", "rig.prop_radius=0"};
  dr_result r0 = tu_run(sets0, TU_N(sets0), NULL);
  ENSURE(r0.first_contact_part != DR_CLASS_PROP && r0.loads_prop_impulse == 0);
}

/* the energy audit holds with stroking legs: nothing creates energy after contact */
static void energy_audit_with_compliant_legs(void) {
  const char *hs[3] = {"release.height=1", "release.height=5", "release.height=15"};
  const char *tilt[2] = {"release.roll=0", "release.roll=20"};
  double worst = 0;
  for (int i = 0; i < 3; i++)
    for (int t = 0; t < 2; t++) {
      const char *sets[] = {hs[i], tilt[t], "gear.model=compliant", "sim.after_contact=1.5"};
      dr_result r = tu_run(sets, TU_N(sets), NULL);
      double rel = r.energy_gain_max / r.energy_at_contact;
      if (rel > worst) worst = rel;
      if (rel >= 0.01) fprintf(stderr, "   %s %s: gain %.3f J of %.1f J\n", hs[i], tilt[t], r.energy_gain_max, r.energy_at_contact);
      ENSURE(rel < 0.01);
      ENSURE(r.energy_max_after_contact <= r.energy_at_contact * 1.01);
    }
  fprintf(stderr, "   6 compliant drops: largest energy rise after contact %.3f %% of the energy at contact\n", 100 * worst);
}

/* the exact series model of one of four legs (level drop): mass M/4 on the leg's spring-damper
 * (kl, cl) in series with the ground's (kg, cg) through a massless node, RK4 at 1 us from
 * touchdown at speed v; out: the largest leg compression (m) and the 1 ms window peak of the
 * four legs' force (N) */
static void series_reference(double M, double v, double kg, double cg, double kl, double cl, double s, double *stroke,
                             double *peak) {
  double m = M / 4, g = 9.81, dt = 1e-6, x = 0, xd = v, d = 0, best = 0, sum = 0;
  enum { W = 1000, N = 40000 };
  static double F[N];
  *stroke = 0;
  int n = 0;
  for (; n < N; n++) {
    double y[3] = {x, xd, d}, k[4][3], f0 = 0;
    for (int st = 0; st < 4; st++) {
      double a = st == 0 ? 0 : st == 3 ? 1 : 0.5, yy[3];
      for (int j = 0; j < 3; j++) yy[j] = y[j] + (st ? a * dt * k[st - 1][j] : 0);
      double dd = (kg * yy[0] + cg * yy[1] - (kl + kg) * yy[2]) / (cl + cg), f;
      if (yy[2] >= s && dd > 0) {
        dd = 0;
        f = kg * (yy[0] - s) + cg * yy[1];
      } else {
        f = kl * yy[2] + cl * dd;
      }
      if (f < 0) f = 0;
      if (st == 0) f0 = f;
      k[st][0] = yy[1];
      k[st][1] = g - f / m;
      k[st][2] = dd;
    }
    F[n] = 4 * f0;
    x += dt / 6 * (k[0][0] + 2 * k[1][0] + 2 * k[2][0] + k[3][0]);
    xd += dt / 6 * (k[0][1] + 2 * k[1][1] + 2 * k[2][1] + k[3][1]);
    d += dt / 6 * (k[0][2] + 2 * k[1][2] + 2 * k[2][2] + k[3][2]);
    d = fmin(fmax(d, 0), s);
    if (d > *stroke) *stroke = d;
    if (n > 4000 && f0 <= 0) break;
  }
  for (int i = 0; i < n; i++) {
    sum += F[i] - (i >= W ? F[i - W] : 0);
    if (sum > best) best = sum;
  }
  *peak = best / W;
}

/* the leg is a massless node between its spring-damper and the ground's, solved exactly (both
 * dampers at their defaults, cl / kl = 0.002 s against cg / kg = 0.004 s, where the former
 * scaled rule stroked 11.42 mm for 12.33): 1.5 m (no bottoming) and 5 m (bottoms) level drops
 * against the exact series model, stroke and peak within 1 % at 40 sub-steps and converging at
 * first order (within 3 % at the default 10) */
static void compliant_leg_is_the_exact_series_model(void) {
  const char *hs[2] = {"release.height=1.5", "release.height=5"};
  const char *subs[3] = {"sim.contact_substeps=10", "sim.contact_substeps=20", "sim.contact_substeps=40"};
  for (int i = 0; i < 2; i++) {
    double err_prev = 0;
    for (int k = 0; k < 3; k++) {
      const char *sets[] = {hs[i], "gear.model=compliant", "gear.fail_force=0", "release.roll=0", "release.pitch=0",
                            "sim.after_contact=0.1", subs[k]};
      dr_result r = tu_run(sets, TU_N(sets), NULL);
      double stroke, peak;
      series_reference(r.total_mass, r.impact_speed, 5e4, 200, 2e4, 40, 0.015, &stroke, &peak);
      double es = r.gear_max_stroke / stroke - 1, ep = r.loads_peak_total_force / peak - 1;
      fprintf(stderr, "   %s %s: stroke %.3f mm (exact %.3f, %+.2f %%), peak %.1f N (exact %.1f, %+.2f %%)\n", hs[i], subs[k],
              1e3 * r.gear_max_stroke, 1e3 * stroke, 100 * es, r.loads_peak_total_force, peak, 100 * ep);
      ENSURE(fabs(es) < (k == 2 ? 0.01 : 0.03));
      ENSURE(fabs(ep) < (k == 2 ? 0.01 : 0.03));
      if (k > 0) ENSURE(fabs(ep) < 0.7 * fabs(err_prev) + 1e-3); /* first order: halves with the sub-step */
      err_prev = ep;
    }
  }
}

/* a prop strike breaks the disc at rig.prop_fail_force (35 N: a 7-inch blade's root): inverted
 * from 15 m all four break at touchdown and stop carrying, the motors and arms take the strike
 * (their arm-set peaks drop from the rigid discs' 2949 N); with the key at 0 nothing breaks */
static void prop_strike_breaks_the_props(void) {
  const char *sets[] = {"release.height=15", "release.roll=180", "sim.after_contact=0.3"};
  const char *never[] = {"release.height=15", "release.roll=180", "sim.after_contact=0.3", "rig.prop_fail_force=0"};
  dr_result r = tu_run(sets, TU_N(sets), NULL), r0 = tu_run(never, TU_N(never), NULL);
  fprintf(stderr, "   inverted 15 m: %d props broke (mask %d) %.4f s after contact; prop %.3f motor %.3f N s, arm set peak %.0f N"
                  " (unbreakable: %d broke, prop %.3f N s, arm set peak %.0f N)\n",
          r.prop_failed, r.prop_failed_props, r.prop_fail_time - r.fall_time, r.loads_prop_impulse, r.loads_motor_impulse,
          r.loads_per_arm_peak_force[0], r0.prop_failed, r0.loads_prop_impulse, r0.loads_per_arm_peak_force[0]);
  ENSURE(r.first_contact_part == DR_CLASS_PROP);
  ENSURE(r.prop_failed == 4 && r.prop_failed_props == 15);
  ENSURE(r.prop_fail_time - r.fall_time < 1e-3);
  ENSURE(r.loads_prop_impulse < 0.1 * r.loads_motor_impulse);
  ENSURE(r0.prop_failed == 0 && isnan(r0.prop_fail_time) && r0.loads_prop_impulse > r0.loads_motor_impulse);
  /* upright on the gear nothing touches a prop */
  const char *up[] = {"release.height=15"};
  dr_result ru = tu_run(up, TU_N(up), NULL);
  ENSURE(ru.prop_failed == 0 && isnan(ru.prop_fail_time));
}

/* one leg (capsule, r 5 mm, half length 50 mm) with the default leg law on a 0.27 kg body that
 * cannot turn, tilted by `deg` about x, touching down at 5 m/s with friction 0.6 (the foot
 * sticks): the largest compression along the leg's axis (m) and the largest normal force (N),
 * stepped through phys.h at h */
static void tilted_leg(double deg, double h, double *stroke, double *fpeak) {
  dr_phys_world_def wd = {9.81, 1, 0.0, 0.6, 0.0, 5e4, 200, 0, 0, 20};
  dr_phys *p = dr_phys_create(&wd);
  dr_phys_ground_active(p, 1);
  dr_phys_body_def d;
  memset(&d, 0, sizeof d);
  d.mass = 0.27;
  d.inertia[0] = d.inertia[1] = d.inertia[2] = 1e6; /* no turning: the leg keeps its angle */
  d.n_shapes = 1;
  dr_phys_shape *s = &d.shapes[0];
  s->shape = 2;
  s->half[0] = s->half[1] = 0.005;
  s->half[2] = 0.05;
  double a = deg * DR_PI / 180;
  double rot[9] = {1, 0, 0, 0, cos(a), -sin(a), 0, sin(a), cos(a)};
  memcpy(s->rot, rot, sizeof rot);
  d.quat[3] = 1;
  d.pos[2] = 0.05 * cos(a) + 0.005 - 1e-6; /* the foot just in the ground */
  d.vel[2] = -5.0;
  dr_phys_add_body(p, &d);
  dr_phys_part_law law = {2e4, 40, 0.015, 0};
  dr_phys_set_part_law(p, 0, 0, &law);
  *stroke = *fpeak = 0;
  for (int i = 0; i < (int)(0.03 / h); i++) {
    dr_phys_step(p, h);
    dr_phys_contact c[8];
    int n = dr_phys_contacts(p, c, 8);
    double Fz = 0;
    for (int k = 0; k < n && k < 8; k++) Fz += c[k].impulse[2] / h;
    double dn, db, dnb;
    dr_phys_part_stroke(p, 0, 0, &dn, &db, &dnb);
    *stroke = fmax(*stroke, dn);
    *fpeak = fmax(*fpeak, Fz);
  }
  dr_phys_destroy(p);
}

/* the exact leg's stroke along its axis: the series model with the leg's spring and damper
 * projected on the normal (kl cos^2, cl cos^2, stroke s / cos), RK4 at 1 us; out as tilted_leg */
static void tilted_leg_reference(double deg, double *stroke, double *fpeak) {
  double c = cos(deg * DR_PI / 180), m = 0.27, g = 9.81, kg = 5e4, cg = 200, kl = 2e4 * c * c, cl = 40 * c * c, sn = 0.015 / c;
  double x = 1e-6, xd = 5.0, dd = 0, dt = 1e-6;
  *stroke = *fpeak = 0;
  for (int i = 0; i < 30000; i++) {
    double y[3] = {x, xd, dd}, k[4][3];
    for (int st = 0; st < 4; st++) {
      double w = st == 0 ? 0 : st == 3 ? 1 : 0.5, yy[3], f;
      for (int j = 0; j < 3; j++) yy[j] = y[j] + (st ? w * dt * k[st - 1][j] : 0);
      double ddot = (kg * yy[0] + cg * yy[1] - (kl + kg) * yy[2]) / (cl + cg);
      if (yy[2] >= sn && ddot > 0) {
        ddot = 0;
        f = kg * (yy[0] - sn) + cg * yy[1];
      } else {
        f = kl * yy[2] + cl * ddot;
      }
      if (f < 0 || yy[0] - yy[2] < 0) f = 0, ddot = yy[2] > 0 ? -kl * yy[2] / cl : 0;
      if (st == 0) *fpeak = fmax(*fpeak, f);
      k[st][0] = yy[1];
      k[st][1] = g - f / m;
      k[st][2] = ddot;
    }
    x += dt / 6 * (k[0][0] + 2 * k[1][0] + 2 * k[2][0] + k[3][0]);
    xd += dt / 6 * (k[0][1] + 2 * k[1][1] + 2 * k[2][1] + k[3][1]);
    dd += dt / 6 * (k[0][2] + 2 * k[1][2] + 2 * k[2][2] + k[3][2]);
    dd = fmin(fmax(dd, 0), sn);
    *stroke = fmax(*stroke, c * dd);
  }
}

/* a 20 deg landing strokes along the leg: at 0 and 20 deg the largest compression along the
 * axis and the largest normal force agree with the projected series model within 2 % (at a
 * 25 us step), and the tilted leg is the softer one along the normal */
static void tilted_leg_strokes_along_its_axis(void) {
  double s0, f0, s20, f20, r0, g0, r20, g20;
  tilted_leg(0, 2.5e-5, &s0, &f0);
  tilted_leg(20, 2.5e-5, &s20, &f20);
  tilted_leg_reference(0, &r0, &g0);
  tilted_leg_reference(20, &r20, &g20);
  fprintf(stderr, "   leg upright: stroke %.3f mm (exact %.3f), force %.1f N (exact %.1f); at 20 deg: stroke %.3f mm "
                  "(exact %.3f), force %.1f N (exact %.1f)\n", 1e3 * s0, 1e3 * r0, f0, g0, 1e3 * s20, 1e3 * r20, f20, g20);
  ENSURE(fabs(s0 / r0 - 1) < 0.02 && fabs(f0 / g0 - 1) < 0.02);
  ENSURE(fabs(s20 / r20 - 1) < 0.02 && fabs(f20 / g20 - 1) < 0.02);
  ENSURE(f20 < f0); /* softer along the normal when tilted */
}

int main(void) {
  RUN_TEST(part_law_is_the_two_stage_spring);
  RUN_TEST(upright_drop_on_compliant_legs);
  RUN_TEST(rigid_gear_keeps_its_loads);
  RUN_TEST(leg_breaks_and_the_next_part_takes_the_load);
  RUN_TEST(prop_first_inverted_drop);
  RUN_TEST(energy_audit_with_compliant_legs);
  RUN_TEST(compliant_leg_is_the_exact_series_model);
  RUN_TEST(prop_strike_breaks_the_props);
  RUN_TEST(tilted_leg_strokes_along_its_axis);
  return TEST_SUMMARY();
}
