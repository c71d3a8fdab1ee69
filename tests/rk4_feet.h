/* rk4_feet.h: an independent reference for landings on the gear: the vehicle as one rigid body
 * (the model's total mass, system inertia and CoM, stage centred and held) on its four feet, each
 * the lower sphere of its leg against the ground plane with the ground's Kelvin-Voigt law
 * F = max(0, k x + c dx/dt) along +z (x the sphere's depth), no friction; gravity along -z.
 * Integrated with classical RK4 at a fixed 1 us step, in double, from just before touchdown.
 * Written for the tests (test_touchdown.c); shares nothing with the simulator but the model. */
#ifndef DR_RK4_FEET_H
#define DR_RK4_FEET_H
#include <math.h>
#include <string.h>

#include <droprig/model.h>

#include "mathx.h"

typedef struct rk4_feet {
  double M, I[9], Iinv[9];      /* kg, kg m^2 about the CoM in body axes, and its inverse */
  double foot[DR_NARM][3];      /* m, foot sphere centres from the CoM, body axes */
  double r, k, c, g;            /* m, N/m, N s/m, m/s^2 */
} rk4_feet;
/* state: CoM position (3), quaternion x y z w (4), velocity (3), angular velocity world (3) */
typedef struct rk4_state { double y[13]; } rk4_state;

static void rk4_m3_inv(double o[9], const double a[9]) {
  double d = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) + a[2] * (a[3] * a[7] - a[4] * a[6]);
  o[0] = (a[4] * a[8] - a[5] * a[7]) / d; o[1] = (a[2] * a[7] - a[1] * a[8]) / d; o[2] = (a[1] * a[5] - a[2] * a[4]) / d;
  o[3] = (a[5] * a[6] - a[3] * a[8]) / d; o[4] = (a[0] * a[8] - a[2] * a[6]) / d; o[5] = (a[2] * a[3] - a[0] * a[5]) / d;
  o[6] = (a[3] * a[7] - a[4] * a[6]) / d; o[7] = (a[1] * a[6] - a[0] * a[7]) / d; o[8] = (a[0] * a[4] - a[1] * a[3]) / d;
}

static inline void rk4_feet_from_model(rk4_feet *f, const dr_model *m) {
  f->M = m->total_mass;
  memcpy(f->I, m->inertia, sizeof f->I);
  rk4_m3_inv(f->Iinv, f->I);
  for (int i = 0; i < DR_NARM; i++) {
    const dr_part *p = &m->parts[m->gear_part[i]];
    double e[3] = {p->rot[2] * p->half[2], p->rot[5] * p->half[2], p->rot[8] * p->half[2]};
    double sg = e[2] > 0 ? -1.0 : 1.0; /* the end further down in body z */
    for (int j = 0; j < 3; j++) f->foot[i][j] = p->pos[j] + sg * e[j] - m->com[j];
    f->r = p->half[0];
  }
  f->k = m->spec.ground_stiffness;
  f->c = m->spec.ground_damping;
  f->g = m->spec.sim_gravity;
}

/* the feet's total ground force (N, z) for state y; dy: its derivative */
static inline double rk4_feet_deriv(const rk4_feet *f, const double y[13], double dy[13]) {
  double q[4] = {y[3], y[4], y[5], y[6]}, R[9], F[3] = {0, 0, -f->M * f->g}, T[3] = {0, 0, 0}, Fz = 0;
  double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; i++) q[i] /= n;
  quat_to_m3(R, q);
  const double *w = y + 10;
  for (int i = 0; i < DR_NARM; i++) {
    double rw[3], pt[3], v[3];
    m3_apply(rw, R, f->foot[i]);
    rw[2] -= f->r; /* the sphere's lowest point */
    v3_add(pt, y, rw);
    double x = -pt[2];
    if (x <= 0) continue;
    v3_cross(v, w, rw);
    double xd = -(y[9] + v[2]);
    double fz = f->k * x + f->c * xd;
    if (fz <= 0) continue;
    double Fi[3] = {0, 0, fz}, t[3];
    v3_cross(t, rw, Fi);
    v3_add(T, T, t);
    F[2] += fz;
    Fz += fz;
  }
  /* rigid body: Iw = R I R^T, dw = Iw^-1 (T - w x Iw w) */
  double Rt[9], tmp[9], Iw[9], Iwinv[9], L[3], wxL[3], rhs[3];
  m3_transpose(Rt, R);
  m3_mul(tmp, R, f->I);
  m3_mul(Iw, tmp, Rt);
  m3_mul(tmp, R, f->Iinv);
  m3_mul(Iwinv, tmp, Rt);
  m3_apply(L, Iw, w);
  v3_cross(wxL, w, L);
  v3_sub(rhs, T, wxL);
  for (int i = 0; i < 3; i++) dy[i] = y[7 + i];
  /* dq/dt = 0.5 (0, w) * q (world angular velocity, x y z w order) */
  dy[3] = 0.5 * (w[0] * q[3] + w[1] * q[2] - w[2] * q[1]);
  dy[4] = 0.5 * (-w[0] * q[2] + w[1] * q[3] + w[2] * q[0]);
  dy[5] = 0.5 * (w[0] * q[1] - w[1] * q[0] + w[2] * q[3]);
  dy[6] = 0.5 * (-w[0] * q[0] - w[1] * q[1] - w[2] * q[2]);
  for (int i = 0; i < 3; i++) dy[7 + i] = F[i] / f->M;
  m3_apply(dy + 10, Iwinv, rhs);
  return Fz;
}

static inline double rk4_feet_step(const rk4_feet *f, double y[13], double h) {
  double k1[13], k2[13], k3[13], k4[13], t[13];
  double Fz = rk4_feet_deriv(f, y, k1);
  for (int i = 0; i < 13; i++) t[i] = y[i] + 0.5 * h * k1[i];
  rk4_feet_deriv(f, t, k2);
  for (int i = 0; i < 13; i++) t[i] = y[i] + 0.5 * h * k2[i];
  rk4_feet_deriv(f, t, k3);
  for (int i = 0; i < 13; i++) t[i] = y[i] + h * k3[i];
  rk4_feet_deriv(f, t, k4);
  for (int i = 0; i < 13; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return Fz;
}

/* a level-ish landing: roll (rad) about world x, the lowest foot 1 mm above the ground, falling
 * at the speed of a drop from height h0 (m) onto it; returns the roll rate (rad/s, world x) when
 * the last foot leaves the ground after the first bounce (NAN if it does not within 0.1 s) */
static inline double rk4_feet_bounce_roll_rate(const rk4_feet *f, double roll, double h0) {
  double y[13] = {0}, q[4], R[9];
  quat_from_euler(q, roll, 0, 0);
  quat_to_m3(R, q);
  double zmin = 1e30;
  for (int i = 0; i < DR_NARM; i++) {
    double rw[3];
    m3_apply(rw, R, f->foot[i]);
    zmin = fmin(zmin, rw[2] - f->r);
  }
  y[2] = 1e-3 - zmin;
  memcpy(y + 3, q, sizeof q);
  y[9] = -sqrt(2 * f->g * (h0 - 1e-3));
  int touched = 0;
  for (long n = 0; n < 100000; n++) {
    double Fz = rk4_feet_step(f, y, 1e-6);
    if (Fz > 0) touched = 1;
    else if (touched) return y[10];
  }
  return NAN;
}
#endif
