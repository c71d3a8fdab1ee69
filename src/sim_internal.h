/* sim_internal.h: what the three parts of the trial stepper share (sim_setup.c, sim_policy.c,
 * sim.c); not for use outside them. */
#ifndef DR_SIM_INTERNAL_H
#define DR_SIM_INTERNAL_H
#include "sim.h"

/* the state's kinematics (poses, velocities, CoM, attitude, stage positions, ground) from the
 * physics world or, while coasting, from the reduced integrator */
void dr_sim_read_kinematics(const dr_model *m, dr_state *s);
/* N, slider motor force on carriage a (0: x, 1: y) over the last step, along its axis */
double dr_sim_slider_force(const dr_state *s, int a);
/* sub-steps for the next step: 1 (the base step) up to sim.contact_substeps
 * (gap: lowest bounding-box point above the ground, m; travel3: the farthest any point of the
 * vehicle moves in three base steps, m) */
int dr_sim_want_substeps(const dr_model *m, const dr_state *s, double gap, double travel3);
/* 1 when the next step is free flight (no contact, stops or fixture can act in it) */
int dr_sim_free_flight(const dr_model *m, const dr_state *s, double gap, double travel3, int fine);
/* 1 when the next step may take frame and carriages as one rigid body (sim.stage_lock) */
int dr_sim_want_lock(const dr_model *m, const dr_state *s, int flying);
/* after a physics step from first contact on: the energy audit of the state the step started
 * from (E: its mechanical energy, J; stage_pos: its slider coordinates, m; work: the drives'
 * positive work after contact up to it, J), with the contacts that step detected (sim_audit.c) */
void dr_sim_audit_energy(const dr_model *m, dr_state *s, double E, const double stage_pos[2], double work);
/* cuts per base step at most for located touchdowns (sim_policy.c) */
#define DR_TOUCH_MAX 8
/* s, the earliest time within `window` at which a part not in the ground crosses its surface
 * fast (INFINITY: none) (located touchdowns, sim_policy.c) */
double dr_sim_touchdown_time(const dr_model *m, const dr_state *s, double window);
/* s, the next sub-step's length for nominal sub-step h, R left of the base step and the next
 * touchdown tc (dr_sim_touchdown_time) */
double dr_sim_next_substep(double h, double R, double tc);

#endif
