/* aero.h: quadratic drag per part, wind and gusts.
 *
 * Each part (hub, arms, motors, gear legs, stage, carriages, battery, and the four stopped
 * propellers, which have drag but no collision shape) gets
 *     F = -1/2 rho Cd A(u) |v_rel| v_rel,   v_rel = v_part - wind,
 * applied at the part's centre, so the drag torque about the CoM comes from geometry alone.
 * A(u) is the area projected along the relative wind u: a box shows |u.x| A_yz + |u.y| A_xz +
 * |u.z| A_xy, a cylinder |u.z| pi r^2 + sqrt(1 - u.z^2) 2 r L, a propeller disc |u.z| A_blade.
 * No part shields another (stacked parts each see the free stream): an upper bound on drag.
 * aero.model = point instead puts CdA = aero.point_cda at the system CoM (split over the
 * bodies by mass, so it makes no torque): the reference for the analytic fall test. */
#ifndef DR_AERO_H
#define DR_AERO_H
#include "sim.h"

/* the drag table of a model being built (dr_model.drag): its parts with drag, their
 * coefficient rho Cd / 2 and projected areas (called by dr_model_build) */
void dr_aero_table(dr_model *m);
/* wind at the vehicle now (steady + gust), m/s world */
void dr_aero_wind(const dr_model *m, const dr_state *s, double wind[3]);
/* advance the gust state by h (first-order Dryden-like filter driven by the trial's stream) */
void dr_aero_gust_step(const dr_model *m, dr_state *s, double h);
/* drag force on each body and its point of application; force_out[b] sums the forces on body b
 * (world, N) and torque_out[b] their torques about body b's CoM (N m) */
void dr_aero_forces(const dr_model *m, const dr_state *s, double force_out[DR_NBODY][3],
                    double torque_out[DR_NBODY][3]);
/* apply the drag of the current state to the physics bodies for the next step */
/* Cd x A of the vehicle for a relative wind along u (unit, world), at the current attitude */
double dr_aero_cda(const dr_model *m, const dr_state *s, const double u[3]);

#endif
