/* rig.h: the internal side of the vehicle model. The model itself (parts, bodies, dr_model,
 * dr_model_build) is the public droprig/model.h; here are the geometry helpers the simulation
 * and tests use. */
#ifndef DR_RIG_H
#define DR_RIG_H
#include <droprig/model.h>

#include "spec.h"

/* sub-steps one loads.force_window may span (the sliding window's ring, sim.h) */
#define DR_WIN_CAP_STEPS 256

/* inertia (full 3x3, about the part's own centre, in part axes) */
void dr_part_inertia_local(const dr_part *p, double I[9]);
/* lowest world z of a part with body-to-world rotation R and part centre c (world) */
double dr_part_lowest_z(const dr_part *p, const double R[9], const double c[3]);
/* centre of part k relative to O_B with the carriages at stage offsets off_x, off_y (m) */
void dr_model_part_position(const dr_model *m, int k, double off_x, double off_y, double pos[3]);
/* system inertia about the system CoM for given stage offsets (body axes) */
void dr_model_inertia_at(const dr_model *m, double off_x, double off_y, double com[3], double I[9]);

#endif
