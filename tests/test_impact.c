/* test_impact.c: impact numerics against analytic solutions: the windowed peak force of an
 * upright drop against the damped Kelvin-Voigt drop, convergence in dt (upright and
 * inverted), the per-part contact law (face against edge landing), the energy audit after
 * first contact, and trials that end at rest. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dr_test.h"
#include "mathx.h"
#include "physics/phys.h"
#include "trial_util.h"

/* largest 1 ms sliding-window average of n (k x + c v) for a mass M hitting at v (RK4, 1 us) */
static double kv_window_peak(double M, double v, double k, double c, double n, double g, double w) {
  enum { MAXN = 200000 };
  static double F[MAXN];
  double h = 1e-6, x = 0, u = v;
  int N = 0;
  for (; N < MAXN; N++) {
    double f = n * (k * x + c * u);
    if (f < 0 && N > 0) break;
    F[N] = f > 0 ? f : 0;
#define ACC(xx, uu) (g - fmax(0.0, n * (k * (xx) + c * (uu))) / M)
    double k1x = u, k1u = ACC(x, u);
    double k2x = u + 0.5 * h * k1u, k2u = ACC(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    double k3x = u + 0.5 * h * k2u, k3u = ACC(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    double k4x = u + h * k3u, k4u = ACC(x + h * k3x, u + h * k3u);
#undef ACC
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
  }
  int W = (int)lround(w / h);
  double s = 0, best = 0;
  for (int i = 0; i < N; i++) {
    s += F[i] - (i >= W ? F[i - W] : 0);
    if (s > best) best = s;
  }
  return best / W;
}

/* upright drop onto four rounded legs (one point each): the 1 ms window peak against the
 * analytic damped drop at the measured impact speed, converging at first order in the step
 * (the implicit spring-damper's damping): within 2.5 / 1.25 / 0.65 % at dt 1 / 0.5 / 0.25 ms
 * (measured -2.08 / -1.07 / -0.56 % with located touchdowns; before them the contact started up
 * to one sub-step's travel deep and read -1.6 % at 1 ms by that head start), the three within
 * 3 % of each other */
static void upright_peak_matches_kelvin_voigt(void) {
  const char *dts[3] = {"sim.dt=0.001", "sim.dt=0.0005", "sim.dt=0.00025"};
  double pk[3];
  for (int i = 0; i < 3; i++) {
    const char *sets[] = {dts[i], "sim.after_contact=0.2"};
    dr_result r = tu_run(sets, TU_N(sets), NULL);
    double ref = kv_window_peak(r.total_mass, r.impact_speed, 5e4, 200, 4, 9.81, 1e-3);
    pk[i] = r.loads_peak_total_force;
    fprintf(stderr, "   %s: impact %.3f m/s, peak %.0f N (gear %.0f), analytic %.0f N (%+.2f %%)\n", dts[i],
            r.impact_speed, pk[i], r.loads_gear_peak_force, ref, 100 * (pk[i] / ref - 1));
    ENSURE(fabs(pk[i] / ref - 1) < 0.025 / (1 << i) + 0.0003);
    ENSURE(fabs(r.loads_gear_peak_force / pk[i] - 1) < 1e-9); /* all on the gear */
  }
  ENSURE(fabs(pk[1] / pk[0] - 1) < 0.03 && fabs(pk[2] / pk[0] - 1) < 0.03);
}

/* inverted drop (roll 177.5 deg): motors take the impact; peak converges within 3 % in dt,
 * the largest arm-root moment within 5 % */
static void inverted_peak_converges(void) {
  const char *dts[3] = {"sim.dt=0.001", "sim.dt=0.0005", "sim.dt=0.00025"};
  double pk[3], mm[3];
  for (int i = 0; i < 3; i++) {
    /* the motors' numerics: without the prop discs, which strike first otherwise (tests/test_gear.c) */
    const char *sets[] = {dts[i], "release.roll=177.5", "sim.after_contact=0.2", "rig.prop_radius=0"};
    dr_result r = tu_run(sets, TU_N(sets), NULL);
    pk[i] = r.loads_peak_total_force;
    mm[i] = 0;
    for (int a = 0; a < 4; a++) mm[i] = fmax(mm[i], r.loads_arm_root_moment_max[a]);
    fprintf(stderr, "   %s: peak %.0f N (motor %.0f), largest arm-root moment %.1f N m\n", dts[i], pk[i],
            r.loads_motor_peak_force, mm[i]);
    ENSURE(r.loads_motor_impulse > 0.9 * (r.loads_motor_impulse + r.loads_gear_impulse + r.loads_hub_impulse +
                                          r.loads_arm_impulse + r.loads_stage_impulse));
  }
  for (int i = 1; i < 3; i++) {
    ENSURE(fabs(pk[i] / pk[0] - 1) < 0.03);
    ENSURE(fabs(mm[i] / mm[0] - 1) < 0.05);
  }
}

/* one box (0.1 x 0.1 x 0.04 m, 1 kg) dropped on a face (4 points) or on an edge (rotated
 * 45 deg about x: 2 points, the edge 21 mm beside the CoM, effective mass 1 / (1/m + r^2/I)):
 * the per-part law predicts each peak from one k x + c v with that mass, so the face/edge
 * ratio is the ratio of the two analytic peaks (within 5 %); a spring per point would make the
 * face about twice as stiff as the edge */
static double box_peak(int edge, double h) {
  dr_phys_world_def wd = {9.81, 1, 0.0, 0.0, 0.0, 5e4, 200, 0, 0, 20};
  dr_phys *p = dr_phys_create(&wd);
  dr_phys_ground_active(p, 1);
  dr_phys_body_def d;
  memset(&d, 0, sizeof d);
  d.mass = 1.0;
  d.inertia[0] = d.inertia[1] = d.inertia[2] = 1.0 / 12 * (0.1 * 0.1 + 0.04 * 0.04);
  d.n_shapes = 1;
  d.shapes[0].shape = 0;
  d.shapes[0].half[0] = 0.05;
  d.shapes[0].half[1] = 0.05;
  d.shapes[0].half[2] = 0.02;
  d.shapes[0].rot[0] = d.shapes[0].rot[4] = d.shapes[0].rot[8] = 1;
  double a = edge ? DR_PI / 4 : 0;
  d.quat[0] = sin(a / 2);
  d.quat[3] = cos(a / 2);
  double reach = 0.05 * sin(a) + 0.02 * cos(a); /* lowest edge (or face) below the CoM */
  d.pos[2] = reach + 0.0005;
  d.vel[2] = -5.0;
  dr_phys_add_body(p, &d);
  dr_phys_contact c[16];
  double best = 0, win = 0, span = 0;
  enum { W = 4096 };
  static double Jh[W];
  int nJ = 0;
  for (int i = 0; i < (int)(0.03 / h); i++) {
    dr_phys_step(p, h);
    int n = dr_phys_contacts(p, c, 16);
    double Jz = 0;
    for (int k = 0; k < n && k < 16; k++) Jz += c[k].impulse[2];
    Jh[nJ % W] = Jz;
    nJ++;
    win += Jz;
    span += h;
    if (span > 1e-3 + 1e-12) {
      win -= Jh[(nJ - (int)lround(1e-3 / h) - 1) % W];
      span -= h;
    }
    if (win / 1e-3 > best) best = win / 1e-3;
  }
  dr_phys_destroy(p);
  return best;
}

static void face_and_edge_feel_one_part_law(void) {
  double h = 1e-4;
  double face = box_peak(0, h), edge = box_peak(1, h);
  double I = 1.0 / 12 * (0.1 * 0.1 + 0.04 * 0.04), r = 0.05 * sin(DR_PI / 4) - 0.02 * cos(DR_PI / 4);
  double m_edge = 1.0 / (1.0 + r * r / I);
  double ref = kv_window_peak(1.0, 5.0, 5e4, 200, 1, 9.81, 1e-3);
  double ref_edge = kv_window_peak(m_edge, 5.0, 5e4, 200, 1, 9.81, 1e-3);
  fprintf(stderr, "   box at 5 m/s: face %.0f N (law %.0f), edge %.0f N (law %.0f, m_eff %.3f kg); ratio %.3f, law %.3f\n",
          face, ref, edge, ref_edge, m_edge, face / edge, ref / ref_edge);
  ENSURE(fabs((face / edge) / (ref / ref_edge) - 1) < 0.05);
  ENSURE(fabs(face / ref - 1) < 0.03);
}

/* after first contact the vehicle's mechanical + spring energy never rises by more than the
 * drives' positive work plus 1 % of the energy at contact, over any interval: upright, 3.5 deg
 * and 177.5 deg drops from 15 and 25 m, dt 1 and 0.5 ms, device off and on */
static void energy_not_created_after_contact(void) {
  const char *att[3][2] = {{"release.roll=0", "release.pitch=0"},
                           {"release.roll=2.5", "release.pitch=-2.5"},
                           {"release.roll=177.5", "release.pitch=0"}};
  const char *hs[2] = {"release.height=15", "release.height=25"};
  const char *dts[2] = {"sim.dt=0.001", "sim.dt=0.0005"};
  const char *dev[2] = {"controller.mode=off", "controller.mode=roll_pitch"};
  double worst = 0;
  for (int a = 0; a < 3; a++)
    for (int hh = 0; hh < 2; hh++)
      for (int d = 0; d < 2; d++)
        for (int v = 0; v < 2; v++) {
          const char *sets[] = {att[a][0], att[a][1], hs[hh], dts[d], dev[v], "aero.enabled=true", "sim.after_contact=1.5"};
          dr_result r = tu_run(sets, TU_N(sets), NULL);
          double rel = r.energy_gain_max / r.energy_at_contact;
          if (rel > worst) worst = rel;
          ENSURE(r.energy_max_after_contact <= r.energy_at_contact * 1.01 + r.stage_work_after_contact);
          ENSURE(rel < 0.01);
          if (rel >= 0.01)
            fprintf(stderr, "   %s %s %s %s: gain %.3f J of %.1f J\n", att[a][0], hs[hh], dts[d], dev[v],
                    r.energy_gain_max, r.energy_at_contact);
        }
  fprintf(stderr, "   24 drops: largest energy rise after contact %.3f %% of the energy at contact\n", 100 * worst);
}

/* an upright drop rests on its gear: the run ends at rest, the resting force is the weight,
 * and a run cut short says it did not rest (final_tilt and rest_force NaN) */
static void trial_ends_at_rest(void) {
  const char *sets[] = {"release.height=2"};
  dr_result r = tu_run(sets, TU_N(sets), NULL);
  fprintf(stderr, "   2 m upright: rested %d after %.3f s, final tilt %.3f deg, rest force %.3f N (weight %.3f N)\n",
          r.rested, r.sim_time - r.fall_time, r.final_tilt, r.rest_force, r.total_mass * 9.81);
  ENSURE(r.rested == 1 && r.tipped_over == 0);
  ENSURE(r.sim_time - r.fall_time < 2.0);
  ENSURE_NEAR(r.rest_force, r.total_mass * 9.81, 0.01 * r.total_mass * 9.81);
  const char *cut[] = {"release.height=2", "sim.after_contact=0.05"};
  dr_result c = tu_run(cut, TU_N(cut), NULL);
  ENSURE(c.rested == 0 && c.tipped_over == -1 && isnan(c.final_tilt) && isnan(c.rest_force));
  ENSURE(isfinite(c.final_tilt_end));
}

/* a blown-up trial keeps no garbage: its measured fields are NaN, retained 0, tipped_over -1 */
static void blown_up_trial_is_nan(void) {
  const char *sets[] = {"release.height=2"};
  dr_model *m = tu_model(sets, TU_N(sets));
  dr_state st;
  char err[256];
  ENSURE(dr_state_init(m, &st, 1, 0, err, sizeof err) == 0);
  while (!dr_step(m, &st)) {
  }
  st.status = DR_STATUS_NAN; /* as the step sets it when the state turns non-finite */
  st.peak_force[DR_NCLASS] = 5e24;
  dr_result r;
  dr_trial_collect(m, &st, &r);
  ENSURE(r.status == DR_STATUS_NAN && isnan(r.loads_peak_total_force) && isnan(r.fall_time) && isnan(r.final_tilt));
  ENSURE(isnan(r.loads_arm_root_moment_max[0]) && isnan(r.rest_force) && r.retained == 0 && r.tipped_over == -1);
  ENSURE(r.total_mass > 1.0); /* the model's own values stay */
  dr_state_free(&st);
  free(m);
}

int main(void) {
  RUN_TEST(blown_up_trial_is_nan);
  RUN_TEST(upright_peak_matches_kelvin_voigt);
  RUN_TEST(inverted_peak_converges);
  RUN_TEST(face_and_edge_feel_one_part_law);
  RUN_TEST(energy_not_created_after_contact);
  RUN_TEST(trial_ends_at_rest);
  return TEST_SUMMARY();
}
