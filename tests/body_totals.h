/* body_totals.h: the state of the vehicle's three bodies (maximal coordinates) and their
 * totals, for tests: momentum, CoM, angular momentum about the CoM and kinetic energy,
 * computed from the bodies alone (independent of src/coast.c and of the shim). */
#ifndef DR_BODY_TOTALS_H
#define DR_BODY_TOTALS_H
#include <droprig/model.h>

#include "mathx.h"

typedef struct bodies {
  double pos[DR_NBODY][3], quat[DR_NBODY][4], vel[DR_NBODY][3], omega[DR_NBODY][3];
} bodies;

/* total momentum, CoM, angular momentum about the CoM and kinetic energy of three bodies,
 * from the maximal coordinates (independent of coast.c's formulation) */
static void totals(const dr_model *m, const bodies *B, double P[3], double X[3], double L[3], double *T) {
  double M = 0;
  v3_set(P, 0, 0, 0);
  v3_set(X, 0, 0, 0);
  v3_set(L, 0, 0, 0);
  *T = 0;
  for (int b = 0; b < DR_NBODY; b++) {
    M += m->body[b].mass;
    v3_axpy(P, m->body[b].mass, B->vel[b]);
    v3_axpy(X, m->body[b].mass, B->pos[b]);
  }
  v3_scale(X, X, 1 / M);
  for (int b = 0; b < DR_NBODY; b++) {
    double R[9], wb[3], Iw[3], r[3], rxp[3];
    quat_to_m3(R, B->quat[b]);
    m3_apply_t(wb, R, B->omega[b]);
    for (int i = 0; i < 3; i++) wb[i] *= m->body[b].inertia[i];
    m3_apply(Iw, R, wb);
    v3_add(L, L, Iw);
    *T += 0.5 * v3_dot(B->omega[b], Iw) + 0.5 * m->body[b].mass * v3_dot(B->vel[b], B->vel[b]);
    v3_sub(r, B->pos[b], X);
    v3_cross(rxp, r, B->vel[b]);
    v3_axpy(L, m->body[b].mass, rxp);
  }
}

#endif
