/* aero.c: per-part quadratic drag, point drag, steady wind and gusts. */
#include "aero.h"

#include <math.h>
#include <string.h>

#include "mathx.h"

#define DR_NPROP DR_NARM

/* the class list says which coefficient a part's area takes (prop discs: none, their drag is
   the disc model below, aero.prop_area) */
static double part_cd(const dr_spec *sp, const dr_part *p) {
  switch (dr_part_classes[p->cls].drag) {
    case DR_DRAG_ARM: return sp->aero_cd_arm;
    case DR_DRAG_CYLINDER: return sp->aero_cd_cylinder;
    case DR_DRAG_NONE: return 0.0;
    default: return sp->aero_cd_box;
  }
}

/* projected area of a drag part across the velocity v (part axes, |v|^2 = speed2), times |v|
 * (m^3/s): with a unit vector it is the projected area along that direction */
static double drag_area_speed(const dr_drag_part *d, const double v[3], double speed2) {
  if (d->shape == DR_SHAPE_BOX) return fabs(v[0]) * d->area[0] + fabs(v[1]) * d->area[1] + fabs(v[2]) * d->area[2];
  double side = sqrt(fmax(0.0, speed2 - v[2] * v[2])) * d->area[0];
  return side + (d->shape == DR_SHAPE_CAPSULE ? sqrt(speed2) : fabs(v[2])) * d->area[1];
}

void dr_aero_wind(const dr_model *m, const dr_state *s, double wind[3]) {
  v3_add(wind, m->spec.aero_wind, s->gust);
}

void dr_aero_gust_step(const dr_model *m, dr_state *s, double h) {
  const dr_spec *sp = &m->spec;
  if (sp->aero_gust != DR_GUST_DRYDEN || sp->aero_gust_sigma <= 0) return;
  /* first-order Dryden-like filter per axis: the gust decorrelates over the distance
     aero_gust_length travelled through the air, so its time constant is L / V */
  double rel[3], wind[3];
  dr_aero_wind(m, s, wind);
  v3_sub(rel, s->com_vel, wind);
  double V = fmax(1.0, v3_norm(rel));
  double a = exp(-V * h / sp->aero_gust_length);
  double q = sp->aero_gust_sigma * sqrt(1.0 - a * a); /* keeps the variance at sigma^2 */
  for (int i = 0; i < 3; i++) s->gust[i] = a * s->gust[i] + q * dr_rng_normal(&s->gust_rng);
}

void dr_aero_table(dr_model *m) {
  const dr_spec *sp = &m->spec;
  m->n_drag = 0;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    if (dr_part_classes[p->cls].drag == DR_DRAG_NONE) continue;
    dr_drag_part *d = &m->drag[m->n_drag++];
    d->body = p->body;
    d->shape = p->shape;
    v3_copy(d->rel, m->part_rel[k]);
    memcpy(d->rot, p->rot, sizeof d->rot);
    d->rotated = 0;
    for (int i = 0; i < 9; i++) d->rotated |= p->rot[i] != (i % 4 == 0 ? 1.0 : 0.0);
    d->cd = part_cd(sp, p);
    d->k = 0.5 * sp->aero_rho * d->cd;
    if (p->shape == DR_SHAPE_BOX) {
      v3_set(d->area, 4.0 * p->half[1] * p->half[2], 4.0 * p->half[0] * p->half[2], 4.0 * p->half[0] * p->half[1]);
    } else {
      double r = p->half[0];
      v3_set(d->area, 2.0 * r * 2.0 * p->half[2], DR_PI * r * r, 0.0);
    }
  }
}

static void drag(double rho, double cda, const double vrel[3], double F[3]) {
  double sp = v3_norm(vrel);
  v3_scale(F, vrel, -0.5 * rho * cda * sp);
}

void dr_aero_forces(const dr_model *m, const dr_state *s, double force_out[DR_NBODY][3],
                    double torque_out[DR_NBODY][3]) {
  const dr_spec *sp = &m->spec;
  memset(force_out, 0, sizeof(double) * DR_NBODY * 3);
  memset(torque_out, 0, sizeof(double) * DR_NBODY * 3);
  if (!sp->aero_enabled) return;
  double wind[3];
  dr_aero_wind(m, s, wind);
  if (sp->aero_model == DR_AERO_POINT) {
    double vrel[3], F[3];
    v3_sub(vrel, s->com_vel, wind);
    drag(sp->aero_rho, sp->aero_point_cda, vrel, F);
    for (int b = 0; b < DR_NBODY; b++) v3_scale(force_out[b], F, m->body[b].mass / m->total_mass);
    return;
  }
  /* in body axes: one rotation per body for the air velocity and the rates, one back for
     the sums (part axes differ from body axes only by a yaw, part->rot) */
  double Rb[DR_NBODY][9], vb[DR_NBODY][3], wb[DR_NBODY][3], Fb[DR_NBODY][3], Tb[DR_NBODY][3];
  for (int b = 0; b < DR_NBODY; b++) {
    double va[3];
    quat_to_m3(Rb[b], s->quat[b]);
    v3_sub(va, s->vel[b], wind);
    m3_apply_t(vb[b], Rb[b], va);
    m3_apply_t(wb[b], Rb[b], s->omega[b]);
    v3_set(Fb[b], 0, 0, 0);
    v3_set(Tb[b], 0, 0, 0);
  }
  for (int k = 0; k < m->n_drag; k++) {
    const dr_drag_part *d = &m->drag[k];
    int b = d->body;
    /* the part centre's velocity through the air (body axes) */
    const double *r = d->rel;
    double vrel[3];
    v3_cross(vrel, wb[b], r);
    v3_add(vrel, vrel, vb[b]);
    double speed2 = v3_dot(vrel, vrel);
    if (speed2 < 1e-18) continue;
    double vp[3], F[3], tq[3];
    if (d->rotated) m3_apply_t(vp, d->rot, vrel);
    else v3_copy(vp, vrel);
    v3_scale(F, vrel, -d->k * drag_area_speed(d, vp, speed2));
    v3_add(Fb[b], Fb[b], F);
    v3_cross(tq, r, F);
    v3_add(Tb[b], Tb[b], tq);
  }
  if (sp->aero_prop_area > 0) {
    /* a disc across the flow along its axis (body z): F = -1/2 rho Cd A |u_z| |v| v, where
       |u_z| |v| = |v_z| (no square root, no division) */
    const double kp = 0.5 * sp->aero_rho * sp->aero_cd_prop * sp->aero_prop_area;
    for (int j = 0; j < DR_NPROP; j++) {
      const double *r = m->prop_rel[j];
      double vrel[3];
      v3_cross(vrel, wb[0], r);
      v3_add(vrel, vrel, vb[0]);
      double F[3], tq[3];
      v3_scale(F, vrel, -kp * fabs(vrel[2]));
      v3_add(Fb[0], Fb[0], F);
      v3_cross(tq, r, F);
      v3_add(Tb[0], Tb[0], tq);
    }
  }
  for (int b = 0; b < DR_NBODY; b++) {
    m3_apply(force_out[b], Rb[b], Fb[b]);
    m3_apply(torque_out[b], Rb[b], Tb[b]);
  }
}

double dr_aero_cda(const dr_model *m, const dr_state *s, const double u[3]) {
  const dr_spec *sp = &m->spec;
  if (sp->aero_model == DR_AERO_POINT) return sp->aero_point_cda;
  double total = 0;
  for (int k = 0; k < m->n_drag; k++) { /* parts without drag add nothing */
    const dr_drag_part *d = &m->drag[k];
    double Rb[9], ub[3], up[3];
    quat_to_m3(Rb, s->quat[d->body]);
    m3_apply_t(ub, Rb, u);
    m3_apply_t(up, d->rot, ub);
    total += d->cd * drag_area_speed(d, up, 1.0);
  }
  double uz = s->R[2] * u[0] + s->R[5] * u[1] + s->R[8] * u[2];
  total += DR_NPROP * sp->aero_cd_prop * sp->aero_prop_area * fabs(uz);
  return total;
}
