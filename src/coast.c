/* coast.c: flight without contact in reduced coordinates (see coast.h for the scheme). */
#include "coast.h"

#include <math.h>
#include <string.h>

#include "mathx.h"

#define NQ 5 /* generalized speeds about the CoM: w (3), ds/dt (2) */

typedef dr_coast_geom geom; /* coast.h */

static void geom_of(const dr_coast *c, geom *g) {
  quat_to_m3(g->R, c->q);
  v3_set(g->ex, g->R[0], g->R[3], g->R[6]);
  v3_set(g->ey, g->R[1], g->R[4], g->R[7]);
  double cx[3], cy[3];
  v3_copy(cx, c->ax);
  cx[0] += c->s[0];
  v3_add(cy, cx, c->ay);
  cy[1] += c->s[1];
  v3_set(g->r[0], 0, 0, 0);
  m3_apply(g->r[1], g->R, cx);
  m3_apply(g->r[2], g->R, cy);
  double rbar[3] = {0, 0, 0}, Ex[3], Ey[3];
  v3_axpy(rbar, c->mass[1] / c->mtot, g->r[1]);
  v3_axpy(rbar, c->mass[2] / c->mtot, g->r[2]);
  v3_scale(Ex, g->ex, (c->mass[1] + c->mass[2]) / c->mtot);
  v3_scale(Ey, g->ey, c->mass[2] / c->mtot);
  for (int b = 0; b < DR_NBODY; b++) {
    v3_sub(g->rho[b], g->r[b], rbar);
    v3_scale(g->D[b][0], Ex, -1.0);
    v3_scale(g->D[b][1], Ey, -1.0);
    if (b >= DR_BODY_CARRIAGE_X) v3_add(g->D[b][0], g->D[b][0], g->ex);
    if (b >= DR_BODY_CARRIAGE_Y) v3_add(g->D[b][1], g->D[b][1], g->ey);
  }
}

/* kinetic energy about the CoM, 1/2 u^T M u with u = (w, ds/dt):
 *   ww = sum m_b (|rho_b|^2 I - rho_b rho_b^T) + R J R^T,  ws_a = sum m_b rho_b x D_ba,
 *   ss_ab = sum m_b D_ba . D_bb */
static void mass_matrix(const dr_coast *c, const geom *g, double M[NQ][NQ]) {
  memset(M, 0, sizeof(double) * NQ * NQ);
  for (int i = 0; i < 3; i++)
    for (int j = i; j < 3; j++) {
      double I = 0;
      for (int k = 0; k < 3; k++) I += g->R[3 * i + k] * c->J[k] * g->R[3 * j + k];
      M[i][j] = I;
    }
  for (int b = 0; b < DR_NBODY; b++) {
    const double mb = c->mass[b], *p = g->rho[b];
    double p2 = v3_dot(p, p);
    for (int i = 0; i < 3; i++)
      for (int j = i; j < 3; j++) M[i][j] += mb * ((i == j ? p2 : 0.0) - p[i] * p[j]);
    for (int a = 0; a < 2; a++) {
      double x[3];
      v3_cross(x, p, g->D[b][a]);
      for (int i = 0; i < 3; i++) M[i][3 + a] += mb * x[i];
      for (int a2 = a; a2 < 2; a2++) M[3 + a][3 + a2] += mb * v3_dot(g->D[b][a], g->D[b][a2]);
    }
  }
  for (int i = 0; i < NQ; i++)
    for (int j = 0; j < i; j++) M[i][j] = M[j][i];
}

/* M = L D L^T of the (positive definite) mass matrix, in place: L unit lower (below the
 * diagonal), D on the diagonal, 1 / D in dinv. Against a Cholesky factor it takes no square root
 * and one division per column instead of one per element, and its solves none: the
 * factorisation and the solves are chains of dependent operations (each column needs the
 * last), so what leaves them shortens the coasting step (about 40 % of its time was there) */
static void ldl(double A[NQ][NQ], double dinv[NQ]) {
  for (int j = 0; j < NQ; j++) {
    double v[NQ]; /* L_jk D_k */
    double d = A[j][j];
    for (int k = 0; k < j; k++) {
      v[k] = A[j][k] * A[k][k];
      d -= A[j][k] * v[k];
    }
    A[j][j] = d;
    dinv[j] = 1.0 / d;
    for (int i = j + 1; i < NQ; i++) {
      double s = A[i][j];
      for (int k = 0; k < j; k++) s -= A[i][k] * v[k];
      A[i][j] = s * dinv[j];
    }
  }
}

/* solves L D L^T x_r = b_r for n (<= 3) right-hand sides: forward substitution, scaling, back
 * substitution, each right-hand side with the same operations in the same order whatever n is
 * (so the same bits); taken together, their chains overlap */
#define LDL_MAX_RHS 3
static inline void ldl_solve_n(const double A[NQ][NQ], const double dinv[NQ], int n, const double b[][NQ],
                               double x[][NQ]) {
  double y[LDL_MAX_RHS][NQ], v[LDL_MAX_RHS];
  for (int i = 0; i < NQ; i++) {
    for (int r = 0; r < n; r++) v[r] = b[r][i];
    for (int k = 0; k < i; k++)
      for (int r = 0; r < n; r++) v[r] -= A[i][k] * y[r][k];
    for (int r = 0; r < n; r++) y[r][i] = v[r];
  }
  for (int i = 0; i < NQ; i++)
    for (int r = 0; r < n; r++) y[r][i] *= dinv[i];
  for (int i = NQ - 1; i >= 0; i--) {
    for (int r = 0; r < n; r++) v[r] = y[r][i];
    for (int k = i + 1; k < NQ; k++)
      for (int r = 0; r < n; r++) v[r] -= A[k][i] * x[r][k];
    for (int r = 0; r < n; r++) x[r][i] = v[r];
  }
}

static void ldl_solve(const double A[NQ][NQ], const double dinv[NQ], const double b[NQ], double x[NQ]) {
  ldl_solve_n(A, dinv, 1, (const double(*)[NQ])b, (double(*)[NQ])x);
}

/* velocities from the momenta at the current configuration (and the mass matrix's factor there) */
static void update_velocities(dr_coast *c) {
  geom_of(c, &c->g);
  double pi[NQ] = {c->L[0], c->L[1], c->L[2], c->ps[0], c->ps[1]}, u[NQ];
  mass_matrix(c, &c->g, c->ldl);
  ldl(c->ldl, c->dinv);
  ldl_solve((const double(*)[NQ])c->ldl, c->dinv, pi, u);
  v3_copy(c->w, u);
  c->sd[0] = u[3];
  c->sd[1] = u[4];
}

/* body b's CoM velocity relative to the system CoM: w x rho_b + D_b ds/dt */
static void body_rel_velocity(const geom *g, int b, const double w[3], const double sd[2],
                              double out[3]) {
  v3_cross(out, w, g->rho[b]);
  v3_axpy(out, sd[0], g->D[b][0]);
  v3_axpy(out, sd[1], g->D[b][1]);
}

double dr_slider_coordinate(const double pa[3], const double Ra[9], const double pb[3], const double centred[3],
                            int axis) {
  double d[3], db[3];
  v3_sub(d, pb, pa);
  m3_apply_t(db, Ra, d);
  return db[axis] - centred[axis];
}

void dr_coast_enter(dr_coast *c, const dr_model *m, const double (*pos)[3], const double (*quat)[4],
                    const double (*vel)[3], const double (*omega)[3]) {
  memset(c, 0, sizeof *c);
  for (int b = 0; b < DR_NBODY; b++) {
    c->mass[b] = m->body[b].mass;
    c->mtot += c->mass[b];
    v3_add(c->J, c->J, m->body[b].inertia);
  }
  v3_sub(c->ax, m->body[DR_BODY_CARRIAGE_X].com, m->body[DR_BODY_FRAME].com);
  v3_sub(c->ay, m->body[DR_BODY_CARRIAGE_Y].com, m->body[DR_BODY_CARRIAGE_X].com);
  double n = sqrt(quat[0][0] * quat[0][0] + quat[0][1] * quat[0][1] + quat[0][2] * quat[0][2] + quat[0][3] * quat[0][3]);
  for (int i = 0; i < 4; i++) c->q[i] = quat[0][i] / n;
  double R[9];
  quat_to_m3(R, c->q);
  /* slider coordinates, both along the frame's axes (the carriages take its attitude) */
  c->s[0] = dr_slider_coordinate(pos[DR_BODY_FRAME], R, pos[DR_BODY_CARRIAGE_X], c->ax, 0);
  c->s[1] = dr_slider_coordinate(pos[DR_BODY_CARRIAGE_X], R, pos[DR_BODY_CARRIAGE_Y], c->ay, 1);
  /* the CoM and its velocity: the bodies' own (their total momentum is kept) */
  for (int b = 0; b < DR_NBODY; b++) {
    v3_axpy(c->X, c->mass[b] / c->mtot, pos[b]);
    v3_axpy(c->V, c->mass[b] / c->mtot, vel[b]);
  }
  /* momenta about the CoM: the projection of the bodies' momenta onto (w, ds/dt); L is their
     total angular momentum about the CoM */
  geom g;
  geom_of(c, &g);
  for (int b = 0; b < DR_NBODY; b++) {
    double rr[3], vr[3], p[3], Rb[9], wb[3], Iw[3];
    v3_sub(rr, pos[b], c->X);
    v3_sub(vr, vel[b], c->V);
    v3_scale(p, vr, c->mass[b]);
    v3_cross(Iw, rr, p);
    v3_add(c->L, c->L, Iw);
    quat_to_m3(Rb, quat[b]);
    m3_apply_t(wb, Rb, omega[b]);
    for (int i = 0; i < 3; i++) wb[i] *= m->body[b].inertia[i];
    m3_apply(Iw, Rb, wb);
    v3_add(c->L, c->L, Iw);
    c->ps[0] += v3_dot(g.D[b][0], p);
    c->ps[1] += v3_dot(g.D[b][1], p);
  }
  update_velocities(c);
}

void dr_coast_step(dr_coast *c, double h, const double g[3], const double F[DR_NBODY][3],
                   const double T[DR_NBODY][3], const double target[2], const double flim[2]) {
  const geom ge = c->g; /* the configuration now */
  /* impulses of the external forces (gravity: on the CoM only) and of the configuration
     terms dT/ds_a = sum m_b (w x rho_b + D_b ds/dt) . (w x D_ba), at the configuration now */
  double Fsum[3] = {0, 0, 0}, tau[3] = {0, 0, 0}, Q[2] = {0, 0};
  for (int b = 0; b < DR_NBODY; b++) {
    double x[3], vr[3];
    v3_add(Fsum, Fsum, F[b]);
    v3_cross(x, ge.rho[b], F[b]);
    v3_add(tau, tau, x);
    v3_add(tau, tau, T[b]);
    body_rel_velocity(&ge, b, c->w, c->sd, vr);
    for (int a = 0; a < 2; a++) {
      v3_cross(x, c->w, ge.D[b][a]);
      Q[a] += v3_dot(ge.D[b][a], F[b]) + c->mass[b] * v3_dot(vr, x);
    }
  }
  for (int i = 0; i < 3; i++) c->V[i] += h * (Fsum[i] / c->mtot + g[i]);
  v3_axpy(c->L, h, tau);
  c->ps[0] += h * Q[0];
  c->ps[1] += h * Q[1];
  /* velocities without the motors, at the configuration now */
  const double(*M)[NQ] = (const double(*)[NQ])c->ldl; /* factor at the configuration now */
  double pi[NQ] = {c->L[0], c->L[1], c->L[2], c->ps[0], c->ps[1]}, u[NQ], y[2][NQ];
  /* the motors: slider rate -> target with |impulse| <= flim h: a 2-variable box problem on
     the rates ds'/dt = u_s + W lambda (W: the slider block of M^-1, its columns y = M^-1 e),
     solved by projected Gauss-Seidel to convergence */
  double lam[2] = {0, 0};
  if (flim[0] > 0 || flim[1] > 0) {
    const double rhs[3][NQ] = {{pi[0], pi[1], pi[2], pi[3], pi[4]}, {0, 0, 0, 1, 0}, {0, 0, 0, 0, 1}};
    double sol[3][NQ];
    ldl_solve_n(M, c->dinv, LDL_MAX_RHS, rhs, sol);
    memcpy(u, sol[0], sizeof u);
    memcpy(y, sol[1], sizeof y);
    double W[2][2] = {{y[0][3], y[1][3]}, {y[0][4], y[1][4]}}, Winv[2] = {1.0 / W[0][0], 1.0 / W[1][1]};
    /* converged once no impulse moves by 1e-13 of its limit (of 1 N s without one) */
    double lim[2], tol[2];
    for (int a = 0; a < 2; a++) {
      lim[a] = flim[a] > 0 ? flim[a] * h : 0;
      tol[a] = 1e-13 * (lim[a] > 0 ? lim[a] : 1);
    }
    for (int it = 0; it < 100; it++) {
      int moved = 0;
      for (int a = 0; a < 2; a++) {
        double rate = u[3 + a] + W[a][0] * lam[0] + W[a][1] * lam[1];
        double l = lam[a] + (target[a] - rate) * Winv[a];
        l = l > lim[a] ? lim[a] : (l < -lim[a] ? -lim[a] : l);
        moved |= fabs(l - lam[a]) >= tol[a];
        lam[a] = l;
      }
      if (!moved) break;
    }
    for (int i = 0; i < NQ; i++) u[i] += y[0][i] * lam[0] + y[1][i] * lam[1];
    c->ps[0] += lam[0];
    c->ps[1] += lam[1];
  } else {
    ldl_solve(M, c->dinv, pi, u);
  }
  c->motor_force[0] = lam[0] / h;
  c->motor_force[1] = lam[1] / h;
  /* move the configuration with the new velocities */
  v3_axpy(c->X, h, c->V);
  double wn = v3_norm(u), th = h * wn;
  if (th > 0) {
    double k = sin(0.5 * th) / wn, dq[4] = {k * u[0], k * u[1], k * u[2], cos(0.5 * th)}, q[4];
    /* dq (x) q, Hamilton product, (x, y, z, w) */
    q[3] = dq[3] * c->q[3] - (dq[0] * c->q[0] + dq[1] * c->q[1] + dq[2] * c->q[2]);
    q[0] = dq[3] * c->q[0] + c->q[3] * dq[0] + dq[1] * c->q[2] - dq[2] * c->q[1];
    q[1] = dq[3] * c->q[1] + c->q[3] * dq[1] + dq[2] * c->q[0] - dq[0] * c->q[2];
    q[2] = dq[3] * c->q[2] + c->q[3] * dq[2] + dq[0] * c->q[1] - dq[1] * c->q[0];
    double n = 1.0 / sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; i++) c->q[i] = q[i] * n;
  }
  c->s[0] += h * u[3];
  c->s[1] += h * u[4];
  update_velocities(c);
}

void dr_coast_body(const dr_coast *c, int b, double pos[3], double quat[4], double vel[3], double omega[3]) {
  const geom *g = &c->g;
  if (pos) v3_add(pos, c->X, g->rho[b]);
  if (quat) memcpy(quat, c->q, sizeof c->q);
  if (vel) {
    body_rel_velocity(g, b, c->w, c->sd, vel);
    v3_add(vel, vel, c->V);
  }
  if (omega) v3_copy(omega, c->w);
}
