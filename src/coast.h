/* coast.h: flight without contact in reduced coordinates.
 *
 * While no part can reach the ground and no carriage is near an end stop, the vehicle is one
 * frame with two carriages on sliders (carriage x along body x on the frame, carriage y along
 * body y on carriage x), all three at the frame's attitude: 8 degrees of freedom (frame CoM
 * position and attitude, two slider coordinates). Bullet integrates the same bodies as 18
 * degrees of freedom held together by 10 iterated constraint rows; here the equations are
 * solved exactly, in double precision, at a fraction of the cost (sim.coast; src/sim.c hands the
 * state over in both directions).
 *
 * Coordinates: the system CoM X, the attitude q and the slider coordinates s. Gravity is uniform,
 * so it moves X only (a parabola) and exerts no torque about the CoM and no force on the
 * sliders: the claim of physics.md section 2 holds by construction here, and test_vacuum
 * checks it against Bullet's 18-coordinate solution.
 *
 * Scheme (symplectic Euler in momenta): the stored state is the configuration (X, q, s), the
 * CoM velocity V and the momenta conjugate to (w, ds/dt): the angular momentum L about the
 * CoM and the slider momenta p_s. A step adds the impulses of the external forces and torques
 * (drag, rotors; gravity on V) and of the configuration terms dT/ds (the carriages'
 * centrifugal load), then the slider motors (a velocity target with a force limit, as
 * Bullet's slider motor: a 2-variable box problem solved exactly), then moves the
 * configuration with the new velocities. Without torques about the CoM, L stays constant to
 * rounding (test_coast).
 */
#ifndef DR_COAST_H
#define DR_COAST_H

#include "rig.h"

/* the geometry of a configuration: attitude, slider axes (world), each body's CoM from the
 * frame CoM (r, m) and from the system CoM (rho, m), and D_b: body b's velocity relative to the
 * system CoM per unit slider rate (columns x, y; -) */
typedef struct dr_coast_geom {
  double R[9], ex[3], ey[3], r[DR_NBODY][3], rho[DR_NBODY][3], D[DR_NBODY][2][3];
} dr_coast_geom;

typedef struct dr_coast {
  /* the model (dr_coast_enter) */
  double mass[DR_NBODY];           /* kg */
  double mtot;                     /* kg */
  double J[3];                     /* kg m^2, summed principal inertias of the three bodies (body axes) */
  double ax[3], ay[3];             /* m, body axes: carriage x CoM from the frame CoM, carriage y CoM from carriage x's, stage centred */
  /* configuration */
  double X[3];                     /* m, system CoM (world) */
  double q[4];                     /* frame (and carriage) attitude, body-to-world, (x, y, z, w) */
  double s[2];                     /* m, slider coordinates (0 = centred) */
  /* velocity and momenta */
  double V[3];                     /* m/s, system CoM velocity */
  double L[3];                     /* kg m^2/s, angular momentum about the system CoM */
  double ps[2];                    /* kg m/s, slider momenta */
  /* at the current configuration, from the momenta */
  double w[3];                     /* rad/s, angular velocity (world) */
  double sd[2];                    /* m/s, slider rates */
  dr_coast_geom g;                 /* geometry of the current configuration */
  double ldl[5][5];                /* the 5x5 mass matrix of (w, ds/dt) as L D L^T: L (unit lower) below the diagonal, D on it */
  double dinv[5];                  /* 1 / D */
  double motor_force[2];           /* N, slider motor force on the carriage over the last step (along its axis) */
} dr_coast;

/* takes over the three bodies' state (DR_NBODY rows each: world positions of the CoMs,
 * attitudes (x, y, z, w), velocities, angular velocities): the reduced state keeps their total
 * linear and angular momentum; the carriages take the frame's attitude and angular velocity,
 * their offsets across the slider axes are dropped. (Pointer parameters, not [DR_NBODY][3]:
 * GCC 12 with the sanitizers read the array bound as an access size and warned of an overflow
 * that is not there, which -DDROPRIG_WERROR=ON would have made an error.) */
void dr_coast_enter(dr_coast *c, const dr_model *m, const double (*pos)[3], const double (*quat)[4],
                    const double (*vel)[3], const double (*omega)[3]);

/* one step of h (s): F, T external force (N) and torque about each body's CoM (N m), world,
 * gravity excluded (g: m/s^2, world); the slider motors drive the slider rates towards
 * target (m/s) with at most flim (N) each */
void dr_coast_step(dr_coast *c, double h, const double g[3], const double F[DR_NBODY][3],
                   const double T[DR_NBODY][3], const double target[2], const double flim[2]);

/* slider coordinate (m) of body B on body A along A's axis `axis` (0: x, 1: y): the offset of B's
 * CoM pb from A's CoM pa in A's axes (R_a: A's body-to-world), minus the centred offset (A's
 * axes, m); Bullet's slider depth from the same poses */
double dr_slider_coordinate(const double pa[3], const double Ra[9], const double pb[3], const double centred[3],
                            int axis);

/* body b's CoM (world, m), attitude, velocity (m/s) and angular velocity (rad/s) now */
void dr_coast_body(const dr_coast *c, int b, double pos[3], double quat[4], double vel[3], double omega[3]);

#endif
