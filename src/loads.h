/* loads.h: attribution of ground contact impulses to parts, peak forces over a window,
 * arm-root bending moments.
 *
 * Each contact point carries the child index of the compound shape it touched; the
 * child is a tagged part (hub, arm_i, motor_i, gear_i, stage, carriage, battery).
 * Per-part loads count over the impact: from first contact for loads.impact_window.
 * Impulse per class = |sum of impulse vectors| in that window. Peak force = largest
 * |impulse in one window of loads.force_window| / window, so it does not depend on the
 * (sub-)step size once the impact is resolved. Arm-root moment of arm i = bending part
 * (perpendicular to the arm axis) of sum (p - root_i) x J over contacts on arm_i and
 * motor_i, peak over the same windows. */
#ifndef DR_LOADS_H
#define DR_LOADS_H
#include "sim.h"

/* after one physics step: add the step's contacts; returns the total vertical impulse */
double dr_loads_accumulate(const dr_model *m, dr_state *s);
/* after one sim.dt: close the force window when it is full (or when force != 0) */
void dr_loads_close_window(const dr_model *m, dr_state *s, int force);
/* part index in m->parts of child `child` of body `body`, or -1 */
int dr_part_of_child(const dr_model *m, int body, int child);

#endif
