/* loads.c: per-part contact impulses, windowed peak forces, arm-root moments. */
#include "loads.h"

#include <math.h>

#include "mathx.h"

int dr_part_of_child(const dr_model *m, int body, int child) {
  int seen = 0;
  for (int k = 0; k < m->n_parts; k++) {
    if (m->parts[k].body != body) continue;
    if (seen == child) return k;
    seen++;
  }
  return -1;
}

double dr_loads_accumulate(const dr_model *m, dr_state *s) {
  double Jz = 0, best = 0;
  int best_class = -1;
  double ob[3], rel[3];
  m3_apply(rel, s->R, m->body[0].com);
  v3_sub(ob, s->pos[0], rel);
  int deep = 0;
  /* per-part loads belong to the impact: after loads.impact_window the vehicle tumbles or
     rests and the loads no longer converge trajectory by trajectory (see docs/physics.md) */
  int in_window = !s->contact_seen || s->t - s->t_first <= m->spec.loads_impact_window;
  for (int c = 0; c <= DR_NCLASS; c++) v3_set(s->step_J[c], 0, 0, 0);
  for (int i = 0; i < s->n_contacts; i++) {
    const dr_phys_contact *c = &s->contacts[i];
    if (-c->distance > s->max_penetration) s->max_penetration = -c->distance;
    if (c->distance < -0.05) deep = 1;
    if (c->normal_impulse <= 0) continue;
    int k = dr_part_of_child(m, c->body, c->child);
    if (k < 0) continue; /* cannot happen for a flat compound; counted nowhere rather than guessed */
    const dr_part *p = &m->parts[k];
    v3_add(s->J_total, s->J_total, c->impulse);
    v3_add(s->step_J[p->cls], s->step_J[p->cls], c->impulse);
    v3_add(s->step_J[DR_NCLASS], s->step_J[DR_NCLASS], c->impulse);
    if (in_window) {
      v3_add(s->J_class[p->cls], s->J_class[p->cls], c->impulse);
      v3_add(s->bin_J[p->cls], s->bin_J[p->cls], c->impulse);
      v3_add(s->bin_J[DR_NCLASS], s->bin_J[DR_NCLASS], c->impulse);
    }
    Jz += c->impulse[2];
    if (c->normal_impulse > best) {
      best = c->normal_impulse;
      best_class = p->cls;
    }
    if (in_window && (p->cls == DR_CLASS_ARM || p->cls == DR_CLASS_MOTOR) && p->arm >= 0) {
      double root[3], a[3], r[3], pt[3], M[3];
      m3_apply(root, s->R, m->arm_root[p->arm]);
      v3_add(root, root, ob);
      m3_apply(a, s->R, m->arm_dir[p->arm]);
      v3_add(pt, c->point, s->origin);
      v3_sub(r, pt, root);
      v3_cross(M, r, c->impulse);
      v3_axpy(M, -v3_dot(M, a), a); /* bending only: drop torsion about the arm axis */
      v3_add(s->bin_M[p->arm], s->bin_M[p->arm], M);
    }
  }
  if (deep) s->warn_penetration++;
  if (!s->contact_seen && best_class >= 0) s->first_class = best_class;
  return Jz;
}

void dr_loads_close_window(const dr_model *m, dr_state *s, int force) {
  s->bin_fill++;
  if (!force && s->bin_fill < m->window_steps) return;
  double w = s->bin_fill * m->dt;
  for (int c = 0; c <= DR_NCLASS; c++) {
    double f = v3_norm(s->bin_J[c]) / w;
    if (f > s->peak_force[c]) s->peak_force[c] = f;
    v3_set(s->bin_J[c], 0, 0, 0);
  }
  for (int a = 0; a < DR_NARM; a++) {
    double mm = v3_norm(s->bin_M[a]) / w;
    if (mm > s->peak_moment[a]) s->peak_moment[a] = mm;
    v3_set(s->bin_M[a], 0, 0, 0);
  }
  s->bin_fill = 0;
}
