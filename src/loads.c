/* loads.c: per-part contact impulses, windowed peak forces, arm-root moments. */
#include "loads.h"

#include <math.h>
#include <string.h>

#include "mathx.h"

int dr_part_of_child(const dr_model *m, int body, int child) {
  if (body < 0 || body >= DR_NBODY || child < 0 || child >= DR_MAX_PARTS) return -1;
  return m->child_part[body][child];
}

/* m/s, world velocity of the battery's centre */
static void battery_velocity(const dr_model *m, const dr_state *s, double v[3]) {
  int k = m->battery_part, b = m->parts[k].body;
  double Rb[9], r[3], wxr[3];
  quat_to_m3(Rb, s->quat[b]);
  m3_apply(r, Rb, m->part_rel[k]);
  v3_cross(wxr, s->omega[b], r);
  v3_add(v, s->vel[b], wxr);
}

/* sum of the window's steps, newest first: full steps from index `from` (0 = newest) on
 * until `span` seconds are covered, the last one in part; out: J and M sums */
static void window_sum(const dr_load_window *w, int from, double span, double J[DR_LOAD_NCH][3],
                       double M[DR_NARM][3], double first_fraction) {
  memset(J, 0, sizeof(double) * DR_LOAD_NCH * 3);
  memset(M, 0, sizeof(double) * DR_NARM * 3);
  double left = span;
  for (int i = from; i < w->n && left > 0; i++) {
    const dr_load_step *e = &w->step[(w->head - 1 - i + DR_WIN_CAP) % DR_WIN_CAP];
    double hh = i == from ? e->h * first_fraction : e->h;
    double f = (i == from ? first_fraction : 1.0) * (hh <= left ? 1.0 : left / hh);
    for (int c = 0; c < DR_LOAD_NCH; c++) v3_axpy(J[c], f, e->J[c]);
    for (int a = 0; a < DR_NARM; a++) v3_axpy(M[a], f, e->M[a]);
    left -= fmin(hh, left);
  }
}

static void window_peak(dr_state *s, double J[DR_LOAD_NCH][3], double M[DR_NARM][3], double w) {
  for (int c = 0; c < DR_LOAD_NCH; c++) {
    double f = v3_norm(J[c]) / w;
    if (f > s->peak_force[c]) s->peak_force[c] = f;
  }
  for (int a = 0; a < DR_NARM; a++) {
    double mm = v3_norm(M[a]) / w;
    if (mm > s->peak_moment[a]) s->peak_moment[a] = mm;
  }
}

/* push the step and evaluate every window with an edge on a boundary of it */
static void window_update(const dr_model *m, dr_state *s, const dr_load_step *st, double leg_now[DR_NARM],
                          double prop_now[DR_NARM]) {
  dr_load_window *w = &s->win;
  double wl = m->spec.loads_force_window;
  w->step[w->head] = *st;
  w->head = (w->head + 1) % DR_WIN_CAP;
  if (w->n < DR_WIN_CAP) w->n++;
  double J[DR_LOAD_NCH][3], M[DR_NARM][3];
  /* the window ending now (history before the first contact is zero force) */
  window_sum(w, 0, wl, J, M, 1.0);
  window_peak(s, J, M, wl);
  for (int i = 0; i < DR_NARM; i++) leg_now[i] = v3_norm(J[DR_CH_LEG0 + i]) / wl;
  for (int i = 0; i < DR_NARM; i++) prop_now[i] = v3_norm(J[DR_CH_PROP0 + i]) / wl;
  /* windows starting at an older boundary and ending inside this step: the boundary at the
     start of entry i lies D_i before now, D_i = sum of h over entries 0..i */
  double D = 0;
  for (int i = 0; i < w->n; i++) {
    D += w->step[(w->head - 1 - i + DR_WIN_CAP) % DR_WIN_CAP].h;
    if (i == 0) continue;
    if (D - st->h >= wl) break; /* this and older windows end before this step */
    if (D < wl) continue;       /* ends after now: evaluated in a later step */
    /* window [now - D, now - D + wl]: all of entries i..1 and the first (wl - (D - h)) of entry 0 */
    double frac = (wl - (D - st->h)) / st->h;
    double J0[DR_LOAD_NCH][3], M0[DR_NARM][3];
    window_sum(w, 1, D - st->h, J, M, 1.0);
    for (int c = 0; c < DR_LOAD_NCH; c++) { v3_copy(J0[c], J[c]); v3_axpy(J0[c], frac, st->J[c]); }
    for (int a = 0; a < DR_NARM; a++) { v3_copy(M0[a], M[a]); v3_axpy(M0[a], frac, st->M[a]); }
    window_peak(s, J0, M0, wl);
  }
}

void dr_loads_init(const dr_model *m, dr_state *s) {
  const dr_spec *sp = &m->spec;
  s->gear_fail_time = NAN;
  s->prop_fail_time = NAN;
  v3_copy(s->vel_load[0], s->com_vel);
  battery_velocity(m, s, s->vel_load[1]);
  for (int i = 0; i < DR_NARM; i++) {
    /* the prop discs' laws (rigid until they break) are given now, so that a break in a step
       allocates nothing in the physics */
    memset(&s->prop_law[i], 0, sizeof s->prop_law[i]);
    if (m->prop_child[i] >= 0) dr_phys_set_part_law(s->phys, DR_BODY_FRAME, m->prop_child[i], &s->prop_law[i]);
  }
  for (int i = 0; i < DR_NARM; i++) {
    dr_phys_part_law *l = &s->gear_law[i];
    memset(l, 0, sizeof *l);
    if (sp->gear_model != DR_GEAR_COMPLIANT) continue;
    l->stiffness = sp->gear_stiffness;
    l->damping = sp->gear_damping;
    l->stroke = sp->gear_stroke;
    dr_phys_set_part_law(s->phys, DR_BODY_FRAME, m->gear_child[i], l);
  }
}

/* the velocity changes of the CoM and the battery over the last step, m/s (the channels
 * DR_CH_DV_COM and DR_CH_DV_BATTERY: their window peaks are the accelerations); the velocities
 * become the next step's reference */
static void velocity_changes(const dr_model *m, dr_state *s, double dv_com[3], double dv_battery[3]) {
  double vb[3];
  battery_velocity(m, s, vb);
  v3_sub(dv_com, s->com_vel, s->vel_load[0]);
  v3_sub(dv_battery, vb, s->vel_load[1]);
  v3_copy(s->vel_load[0], s->com_vel);
  v3_copy(s->vel_load[1], vb);
}

/* the step of a fall before any contact: only the velocity channels change (the impulse sums
 * would add zeros, and the windows start at the first contact) */
static void fall_step(const dr_model *m, dr_state *s) {
  double dv_com[3], dv_battery[3];
  velocity_changes(m, s, dv_com, dv_battery);
  v3_add(s->J_chan[DR_CH_DV_COM], s->J_chan[DR_CH_DV_COM], dv_com);
  v3_add(s->J_chan[DR_CH_DV_BATTERY], s->J_chan[DR_CH_DV_BATTERY], dv_battery);
  memset(s->step_J, 0, sizeof s->step_J);
}

double dr_loads_accumulate(const dr_model *m, dr_state *s, double h) {
  if (s->n_contacts == 0 && !s->contact_seen) {
    fall_step(m, s);
    return 0;
  }
  double Jz = 0, best = 0;
  int best_class = -1;
  double ob[3], rel[3];
  m3_apply(rel, s->R, m->body[0].com);
  v3_sub(ob, s->pos[0], rel);
  int deep = 0;
  /* per-part loads belong to the impact: after loads.impact_window the vehicle tumbles or
     rests and the loads no longer converge trajectory by trajectory (see docs/physics.md) */
  int in_window = !s->contact_seen || s->t - s->t_first <= m->spec.loads_impact_window;
  dr_load_step st;
  memset(&st, 0, sizeof st);
  st.h = h;
  for (int i = 0; i < s->n_contacts; i++) {
    const dr_phys_contact *c = &s->contacts[i];
    int k = dr_part_of_child(m, c->body, c->child);
    const dr_part *p = k >= 0 ? &m->parts[k] : NULL;
    double depth = -c->distance;
    if (p && p->cls == DR_CLASS_GEAR && s->gear_law[p->arm].stiffness > 0) {
      /* a stroking leg: the shape's depth (detected before the step) is the leg's compression
         then + the ground's own depth; the leg's node (phys.h dr_phys_part_stroke) */
      double d, d_before, dn_before;
      dr_phys_part_stroke(s->phys, c->body, c->child, &d, &d_before, &dn_before);
      depth -= dn_before;
      if (d > s->gear_max_stroke) s->gear_max_stroke = d;
      if (d >= s->gear_law[p->arm].stroke - 1e-12 && c->normal_impulse > 0) s->gear_bottomed |= 1 << p->arm;
    }
    if (depth > s->max_penetration) s->max_penetration = depth;
    if (depth > 0.05) deep = 1;
    if (c->normal_impulse <= 0) continue;
    if (k < 0) continue; /* cannot happen for a flat compound; counted nowhere rather than guessed */
    v3_add(s->J_total, s->J_total, c->impulse);
    v3_add(st.J[p->cls], st.J[p->cls], c->impulse);
    v3_add(st.J[DR_CH_TOTAL], st.J[DR_CH_TOTAL], c->impulse);
    if (p->cls == DR_CLASS_GEAR && p->arm >= 0) v3_add(st.J[DR_CH_LEG0 + p->arm], st.J[DR_CH_LEG0 + p->arm], c->impulse);
    if ((p->cls == DR_CLASS_ARM || p->cls == DR_CLASS_MOTOR || p->cls == DR_CLASS_PROP) && p->arm >= 0)
      v3_add(st.J[DR_CH_ARMSET0 + p->arm], st.J[DR_CH_ARMSET0 + p->arm], c->impulse);
    if (p->cls == DR_CLASS_PROP && p->arm >= 0) v3_add(st.J[DR_CH_PROP0 + p->arm], st.J[DR_CH_PROP0 + p->arm], c->impulse);
    Jz += c->impulse[2];
    if (c->normal_impulse > best) {
      best = c->normal_impulse;
      best_class = p->cls;
    }
    if ((p->cls == DR_CLASS_ARM || p->cls == DR_CLASS_MOTOR || p->cls == DR_CLASS_PROP) && p->arm >= 0) {
      double root[3], a[3], r[3], pt[3], Mv[3];
      m3_apply(root, s->R, m->arm_root[p->arm]);
      v3_add(root, root, ob);
      m3_apply(a, s->R, m->arm_dir[p->arm]);
      v3_add(pt, c->point, s->origin);
      v3_sub(r, pt, root);
      v3_cross(Mv, r, c->impulse);
      v3_axpy(Mv, -v3_dot(Mv, a), a); /* bending only: drop torsion about the arm axis */
      v3_add(st.M[p->arm], st.M[p->arm], Mv);
    }
  }
  velocity_changes(m, s, st.J[DR_CH_DV_COM], st.J[DR_CH_DV_BATTERY]);
  memcpy(s->step_J, st.J, sizeof s->step_J);
  if (in_window) {
    for (int c = 0; c < DR_NCLASS; c++) v3_add(s->J_class[c], s->J_class[c], st.J[c]);
    for (int c = 0; c < DR_LOAD_NCH; c++) v3_add(s->J_chan[c], s->J_chan[c], st.J[c]);
    if (Jz != 0 || s->contact_seen) {
      double leg_now[DR_NARM], prop_now[DR_NARM];
      window_update(m, s, &st, leg_now, prop_now);
      /* a leg breaks when its force over the window ending now passes gear.fail_force; from the
         next step on its contacts are dropped and the next part in line takes the load */
      for (int i = 0; i < DR_NARM; i++) {
        dr_phys_part_law *l = &s->gear_law[i];
        if (l->stiffness <= 0 || l->broken || m->spec.gear_fail_force <= 0 || leg_now[i] <= m->spec.gear_fail_force)
          continue;
        l->broken = 1;
        dr_phys_set_part_law(s->phys, DR_BODY_FRAME, m->gear_child[i], l);
        s->gear_broken |= 1 << i;
        if (s->gear_failed++ == 0) s->gear_fail_time = s->t + h;
      }
      /* a prop disc breaks the same way at rig.prop_fail_force: a blade snaps and the disc carries
         nothing more (the motor and arm under it take the strike) */
      for (int i = 0; i < DR_NARM; i++) {
        dr_phys_part_law *l = &s->prop_law[i];
        if (m->prop_child[i] < 0 || l->broken || m->spec.rig_prop_fail_force <= 0 || prop_now[i] <= m->spec.rig_prop_fail_force)
          continue;
        l->broken = 1;
        dr_phys_set_part_law(s->phys, DR_BODY_FRAME, m->prop_child[i], l);
        s->prop_broken |= 1 << i;
        if (s->prop_failed++ == 0) s->prop_fail_time = s->t + h;
      }
    }
  }
  if (deep) s->warn_penetration++;
  if (!s->contact_seen && best_class >= 0) s->first_class = best_class;
  return Jz;
}
