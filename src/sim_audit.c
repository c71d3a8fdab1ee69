/* sim_audit.c: the energy audit after first contact.
 *
 * Nothing may create mechanical energy after the first contact: kinetic + gravity potential +
 * the energy stored in the contact springs and the end stops may rise only by the carriage
 * drives' positive work. All terms come from one state: the state a physics step starts from,
 * whose contact depths that step's collision detection measured (Bullet detects contacts at
 * the poses the step starts from, then solves and integrates). Spring energy from those depths
 * with kinetic energy from after the step read a gain of 2.7 % in an undamped, frictionless
 * 5 m bounce that creates none. The first state audited is the one the first contact's step
 * starts from, so the maximum and the running minimum include the energy at contact. */
#include <math.h>

#include "loads.h"
#include "mathx.h"
#include "sim.h"
#include "sim_internal.h"

/* J, energy stored in the ground contact springs (each part's law, shared by depth as in the
 * shim) at the depths of s->contacts, and in the end stops at slider coordinates stage_pos */
static double spring_energy(const dr_model *m, const dr_state *s, const double stage_pos[2]) {
  const dr_spec *sp = &m->spec;
  double E = 0;
  for (int i = 0; i < s->n_contacts; i++) {
    const dr_phys_contact *a = &s->contacts[i];
    if (a->distance >= 0) continue;
    double sum = 0;
    for (int j = 0; j < s->n_contacts; j++) {
      const dr_phys_contact *b = &s->contacts[j];
      if (b->body == a->body && b->child == a->child) sum += fmax(-b->distance, DR_PHYS_SHARE_EPS);
    }
    double x = -a->distance;
    int k = dr_part_of_child(m, a->body, a->child);
    const dr_part *p = k >= 0 ? &m->parts[k] : NULL;
    if (p && p->cls == DR_CLASS_GEAR && s->gear_law[p->arm].stiffness > 0) {
      /* a stroking leg: its spring and the ground's under it, at the leg's compression before
         the step (its massless node, phys.h dr_phys_part_stroke) */
      double d, d_before, dn_before;
      dr_phys_part_stroke(s->phys, a->body, a->child, &d, &d_before, &dn_before);
      double xg = fmax(x - dn_before, 0.0);
      E += (x / sum) * (0.5 * s->gear_law[p->arm].stiffness * d_before * d_before + 0.5 * sp->ground_stiffness * xg * xg);
    } else {
      E += 0.5 * sp->ground_stiffness * (x / sum) * x * x;
    }
  }
  for (int ax = 0; ax < 2; ax++) {
    double d = fabs(stage_pos[ax]) - sp->stage_travel;
    if (d > 0) E += 0.5 * sp->stage_stop_stiffness * d * d;
  }
  return E;
}

void dr_sim_audit_energy(const dr_model *m, dr_state *s, double E, const double stage_pos[2], double work) {
  double G = E + spring_energy(m, s, stage_pos) - work;
  if (!s->audit_on) {
    s->audit_on = 1;
    s->energy_contact = E;
    s->energy_max_after = E;
    s->energy_g_min = G;
  }
  if (E > s->energy_max_after) s->energy_max_after = E;
  if (G < s->energy_g_min) s->energy_g_min = G;
  if (G - s->energy_g_min > s->energy_gain_max) s->energy_gain_max = G - s->energy_g_min;
}
