/* test_audit.c: the energy audit after first contact can fail and does not cry wolf.
 * An undamped, frictionless 5 m bounce creates no energy: the audit must read well under
 * 0.5 % of the energy at contact; the same bounce with 1 % of that energy injected into the
 * bodies' motion mid-contact must read about 1 %. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dr_test.h"
#include "mathx.h"
#include "sim.h"
#include "trial_util.h"

static const char *const bounce[] = {"release.height=5", "release.roll=0", "release.pitch=0", "ground.damping=0",
                                     "ground.friction=0", "sim.stage_lock=false", "sim.after_contact=0.6"};

/* runs the bounce; inject > 0: at 2 ms after first contact, the bodies' velocities are scaled
 * so that the kinetic energy rises by inject times the energy at contact. Returns the audit's
 * largest gain over the energy at contact; *emax_rel: its largest mechanical energy over it */
static double run_bounce(const char *const *extra, int nextra, double inject, double *emax_rel) {
  const char *sets[16];
  int n = 0;
  for (int i = 0; i < TU_N(bounce); i++) sets[n++] = bounce[i];
  for (int i = 0; i < nextra; i++) sets[n++] = extra[i];
  dr_model *m = tu_model(sets, n);
  dr_state *s = malloc(sizeof *s);
  char err[256];
  if (dr_state_init(m, s, 1, 0, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    exit(3);
  }
  int injected = 0;
  while (!dr_step(m, s)) {
    if (inject > 0 && !injected && s->contact_seen && s->t - s->t_first >= 0.002 && !s->coasting) {
      double ke = 0;
      for (int b = 0; b < DR_NBODY; b++) {
        double Rb[9], wb[3];
        quat_to_m3(Rb, s->quat[b]);
        m3_apply_t(wb, Rb, s->omega[b]);
        const double *I = m->body[b].inertia;
        ke += 0.5 * m->body[b].mass * v3_dot(s->vel[b], s->vel[b]);
        ke += 0.5 * (I[0] * wb[0] * wb[0] + I[1] * wb[1] * wb[1] + I[2] * wb[2] * wb[2]);
      }
      double f = sqrt(1 + inject * s->energy_contact / ke);
      for (int b = 0; b < DR_NBODY; b++) {
        double p[3];
        v3_scale(s->vel[b], s->vel[b], f);
        v3_scale(s->omega[b], s->omega[b], f);
        v3_sub(p, s->pos[b], s->origin);
        dr_phys_set_body(s->phys, b, p, s->quat[b], s->vel[b], s->omega[b]);
      }
      v3_scale(s->com_vel, s->com_vel, f);
      injected = 1;
    }
  }
  ENSURE(s->contact_seen && s->status == DR_STATUS_OK);
  ENSURE(inject <= 0 || injected);
  double rel = s->energy_gain_max / s->energy_contact;
  if (emax_rel) *emax_rel = (s->energy_max_after - s->energy_contact) / s->energy_contact;
  dr_state_free(s);
  free(s);
  free(m);
  return rel;
}

/* the undamped bounce at the default sub-steps and at four times as many, dt 1 and 0.5 ms */
static void undamped_bounce_reads_no_gain(void) {
  const char *v[4][2] = {{"sim.dt=0.001", "sim.contact_substeps=10"},
                         {"sim.dt=0.001", "sim.contact_substeps=40"},
                         {"sim.dt=0.0005", "sim.contact_substeps=10"},
                         {"sim.dt=0.001", "sim.fine_always=true"}};
  for (int i = 0; i < 4; i++) {
    double emax;
    double rel = run_bounce(v[i], 2, 0, &emax);
    fprintf(stderr, "   undamped 5 m bounce, %s %s: gain %.4f %%, max mechanical energy %+.4f %% of that at contact\n",
            v[i][0], v[i][1], 100 * rel, 100 * emax);
    ENSURE(rel < 0.005);
    ENSURE(emax < 0.005);
    ENSURE(emax >= 0); /* the maximum starts at the instant of contact */
  }
}

/* 1 % of the energy at contact injected mid-contact is caught: the gain reads above the 0.5 %
 * the clean bounce is held to, near 1 %: less the one sub-step of backward-Euler dissipation
 * between the audited state before the injection and it (about 0.17 % of the energy at 10
 * sub-steps, (w h)^2 with w^2 = 4 k / M; 16 times less at 40) */
static void injected_error_is_caught(void) {
  for (int i = 0; i < 2; i++) {
    const char *sub[1] = {i ? "sim.contact_substeps=40" : "sim.contact_substeps=10"};
    double emax;
    double rel = run_bounce(sub, 1, 0.01, &emax);
    fprintf(stderr, "   with 1 %% injected (%s): gain %.4f %%\n", sub[0], 100 * rel);
    ENSURE(rel > (i ? 0.009 : 0.007));
    ENSURE(rel < 0.012);
  }
}

int main(void) {
  RUN_TEST(undamped_bounce_reads_no_gain);
  RUN_TEST(injected_error_is_caught);
  return TEST_SUMMARY();
}
