/* sim_policy.c: how the next step is taken: fine sub-steps near a fast contact, free flight
 * (coasted or with fewer iterations), the stage lock. Decisions only; sim.c takes the step. */
#include <math.h>

#include "mathx.h"
#include "sim.h"
#include "sim_internal.h"

/* N, slider motor force on carriage a over the last step, along its axis */
double dr_sim_slider_force(const dr_state *s, int a) {
  return s->coasting ? s->coast.motor_force[a] : dr_phys_slider_force(s->phys, a == 0 ? s->joint_x : s->joint_y);
}

/* Event-driven sub-stepping: a step is split into sim.contact_substeps fine sub-steps only
 * while a ground contact loads or unloads fast; everything else takes the base step sim.dt.
 * The threshold comes from the contact law. Each point is an implicit (backward Euler)
 * spring-damper; over a step h backward Euler loses a fraction ~ (w h)^2 / 2 of the amplitude,
 * so over the pi / w of a hit it under-estimates the peak force F = v sqrt(k m_eff) by about
 * (pi / 2) w h, an absolute error of (pi / 2) k h v whatever the effective mass. The base step
 * is good enough where that error stays below the vehicle's weight W = M g (the force it
 * rests on; the impact's peaks are kN): a part may close on, or open from, the ground at the
 * base step while its normal speed is below
 *     v_fine = 2 W / (pi k sim.dt)            (0.135 m/s for the default rig, k = 5e4 N/m)
 * Fine sub-steps run while (a) a part that can reach the ground within the coming base step
 * (plus 1 mm) approaches it faster than v_fine (loading), (b) a part below the ground surface
 * moves along the normal faster than v_fine (loading or unloading; not a part whose contact is
 * slack as it leaves, slack_exit), or (c) the ground force changed by more than W since the
 * last step was scheduled while it is above F_c = 2 W M / (k dt^2)
 * (around the peak of a hit, where the speed passes through zero: there a base step is off by
 * (w dt)^2 / 2 F with w^2 = k / M, which exceeds W only above F_c, 43 W = 460 N for the
 * default rig; the lighter secondary hits of a rocking vehicle stay on the base step). A
 * vehicle that rocks or slides at low speed, or tips over about a resting part, takes base
 * steps; the part that then lands at speed is resolved again. */
static double fine_speed(const dr_model *m) {
  const dr_spec *sp = &m->spec;
  return 2.0 * m->total_mass * sp->sim_gravity / (DR_PI * sp->ground_stiffness * m->dt);
}

/* lowest point of part p (world, m) for frame attitude R and part centre c (world) */
static void part_lowest_point(const dr_part *p, const double R[9], const double c[3], double out[3]) {
  double Rp[9];
  m3_mul(Rp, R, p->rot);
  v3_copy(out, c);
  if (p->shape == DR_SHAPE_BOX) {
    for (int i = 0; i < 3; i++) {
      double sg = Rp[6 + i] > 0 ? -1.0 : 1.0;
      for (int j = 0; j < 3; j++) out[j] += sg * p->half[i] * Rp[3 * j + i];
    }
    return;
  }
  double az = Rp[8], sg = az > 0 ? -1.0 : 1.0, r = p->half[0];
  for (int j = 0; j < 3; j++) out[j] += sg * p->half[2] * Rp[3 * j + 2];
  if (p->shape == DR_SHAPE_CAPSULE) {
    out[2] -= r;
    return;
  }
  /* cylinder: the rim point furthest down, along -z projected onto the disc plane */
  double d[3] = {az * Rp[2], az * Rp[5], az * Rp[8] - 1.0};
  double n = v3_norm(d);
  if (n > 1e-9) v3_axpy(out, r / n, d);
}

/* a part at depth x (m) below the ground whose lowest point moves out of it at vz > 0 (m/s)
 * with a slack contact: the ground's law (Kelvin-Voigt k x - c vz, Hunt-Crossley x (k - l vz))
 * gives no force at that point, nor at its shallower ones, and it stays so until the part is
 * out (the depth only falls, the speed changes by g dt a step): a rebounding foot that leaves
 * the ground faster than its spring recovers carries nothing, which a base step resolves as
 * well as a sub-step. Parts with their own spring (a compliant leg) are not judged here. */
static int slack_exit(const dr_model *m, const dr_state *s, const dr_part *p, double x, double vz) {
  const dr_spec *sp = &m->spec;
  if (vz <= 0 || (p->cls == DR_CLASS_GEAR && s->gear_law[p->arm].stiffness > 0)) return 0;
  double k = sp->ground_stiffness;
  if (sp->ground_model == DR_CONTACT_HUNT_CROSSLEY) return k - sp->ground_hc_damping * vz <= 0;
  return k * x - sp->ground_damping * vz <= 0;
}

/* L1 bounds on the bodies' rates and speeds (w1, v1) and the bound this returns on any point's
 * speed along z (m/s): no point of body b moves along z faster than |v_z| + |w|_1 |d|_inf, d its
 * offset from the CoM (|(w x d)_z| <= |w_x d_y| + |w_y d_x|), |d|_inf <= |d| <= part_reach */
static double speed_bounds(const dr_model *m, const dr_state *s, double w1[DR_NBODY], double v1[DR_NBODY]) {
  double vtop = 0;
  for (int b = 0; b < DR_NBODY; b++) {
    w1[b] = fabs(s->omega[b][0]) + fabs(s->omega[b][1]) + fabs(s->omega[b][2]);
    v1[b] = fabs(s->vel[b][0]) + fabs(s->vel[b][1]) + fabs(s->vel[b][2]);
    vtop = fmax(vtop, fabs(s->vel[b][2]) + w1[b] * m->part_reach[b]);
  }
  return vtop;
}

/* part k's lowest point: its height *z above the ground (m) and the normal speed *vz (m/s) of
 * the material point there; 0 without computing them when its centre is higher above the ground
 * than its size (bound, an L1 radius) plus window (s) times a bound on any of its points' speed
 * (L1 norms: |v| + |w| (|r| + bound)) plus margin (m) */
static int part_low_speed(const dr_model *m, const dr_state *s, int k, const double w1[DR_NBODY],
                          const double v1[DR_NBODY], double window, double margin, double *z, double *vz) {
  const dr_part *p = &m->parts[k];
  int b = p->body;
  double c[3], r[3], low[3], v[3];
  m3_apply(r, s->R, m->part_rel[k]); /* the carriages keep the frame's attitude */
  v3_add(c, s->pos[b], r);
  double bound = p->shape == DR_SHAPE_BOX ? p->half[0] + p->half[1] + p->half[2] : p->half[0] + p->half[2];
  double vbound = v1[b] + w1[b] * (fabs(r[0]) + fabs(r[1]) + fabs(r[2]) + bound);
  if (c[2] - s->ground_z - bound > window * vbound + margin) return 0;
  part_lowest_point(p, s->R, c, low);
  *z = low[2] - s->ground_z;
  v3_sub(r, low, s->pos[b]);
  v3_cross(v, s->omega[b], r);
  *vz = v[2] + s->vel[b][2];
  return 1;
}

/* sub-steps for the next step: 1 (the base step) or, while a contact loads or unloads fast,
 * n = ceil(v / v_fine) up to sim.contact_substeps, v the fastest normal speed found: the
 * peak-force error (pi / 2) k (dt / n) v then stays below the vehicle's weight, the bound the
 * base step meets below v_fine (a slow secondary hit needs fewer sub-steps than the impact).
 * Around a force peak (c) the speed passes through zero, so (c) takes all of them.
 * (gap: lowest bounding-box point above the ground, m; travel3: the farthest any point of the
 * vehicle moves in three base steps, m) */
int dr_sim_want_substeps(const dr_model *m, const dr_state *s, double gap, double travel3) {
  const dr_spec *sp = &m->spec;
  int nmax = sp->sim_contact_substeps;
  if (!sp->ground_enabled || nmax <= 1) return 1;
  if (sp->sim_fine_always) return nmax;
  if (gap > travel3 + 0.005) return 1; /* nothing can touch within three steps */
  double W = m->total_mass * sp->sim_gravity;
  /* (c) around a force peak a base step is off by (w dt)^2 / 2 F (w^2 = k / M): more than W
     only above F_c = 2 W M / (k dt^2) (43 W for the default rig) */
  double Fc = 2.0 * W * m->total_mass / (sp->ground_stiffness * m->dt * m->dt);
  if (fabs(s->ground_force - s->force_decided) > W && fmax(s->ground_force, s->force_decided) > Fc) return nmax;
  /* look-ahead of (a): the decision holds for the coming base step, so a part within one step
     of the ground (plus 1 mm: the shapes' 0.5 mm collision margin, and the micrometres a
     turning vehicle's point gains in a step) can touch in it; a longer look-ahead only
     sub-stepped slow approaches before their contact (2 steps + 2 mm: a foot at 0.4 m/s was
     sub-stepped 7 ms before it touched) */
  double vf = fine_speed(m), reach = m->dt, margin = 0.001, vmax = 0;
  /* a part that can meet neither (a) nor (b) is skipped without its lowest point (part_low_speed:
     the same decisions) */
  double w1[DR_NBODY], v1[DR_NBODY], vtop = speed_bounds(m, s, w1, v1);
  /* then neither (a) nor (b) can find a normal speed above v_fine: the same decision without the
     parts (1e-9 to spare for the rounding of the speeds the loop would compute) */
  if (vtop * (1 + 1e-9) <= vf) return 1;
  for (int k = 0; k < m->n_parts; k++) {
    double z, vz;
    if (!part_low_speed(m, s, k, w1, v1, reach, margin, &z, &vz)) continue;
    if (z < 0 && fabs(vz) > vf && fabs(vz) > vmax && !slack_exit(m, s, &m->parts[k], -z, vz)) vmax = fabs(vz); /* (b) */
    if (-vz > vf && z < -vz * reach + margin && -vz > vmax) vmax = -vz;    /* (a) */
  }
  if (vmax <= vf) return 1;
  double n = ceil(vmax / vf);
  return n >= nmax ? nmax : (int)n;
}

/* free flight for the next step: no part can reach the ground in three steps, no carriage
 * is within 2 mm of an end stop (or gets there in three steps), no pivot fixture. Then only
 * the two slider constraints and their motors act: Bullet solves them with
 * sim.flight_iterations, or (sim.coast) the reduced integrator takes the step */
int dr_sim_free_flight(const dr_model *m, const dr_state *s, double gap, double travel3, int fine) {
  const dr_spec *sp = &m->spec;
  if (fine || sp->sim_fine_always || s->n_contacts > 0 || s->joint_pivot >= 0) return 0;
  if (sp->ground_enabled && gap < travel3 + 0.005) return 0;
  for (int a = 0; a < 2; a++) {
    double rate = s->coasting ? s->coast.sd[a] : 0.0;
    if (fabs(s->stage_pos[a]) + 3.0 * m->dt * fabs(rate) > sp->stage_travel - 0.002) return 0;
  }
  return 1;
}

/* Stage lock (sim.stage_lock). A slider motor below its force limit holds its carriage's rate
 * at the commanded one; where both carriages are still (rates under DR_LOCK_RATE) with their
 * commands within DR_LOCK_OFFSET of where they are (command rate / stage.hold_gain), away from
 * the stops, and both motors carried less than DR_LOCK_FORCE of their limits over the last
 * step, the frame and the carriages move as one rigid body: Bullet solves one body against
 * the ground instead of three on two sliders (their 12 rows are half the solver's rows at
 * rest, and two bodies fewer). A locked step stands only if each slider's load over it (from
 * the momentum balance of its side) is within its motor's limit; otherwise the shim takes the
 * step again unlocked from the same state (phys.h), so a carriage that would slip does: the
 * lock holds through a hit's fine sub-steps while the motors can hold, and lets go at the
 * sub-step where they cannot. It is let go before a step without contact (flight is coasted).
 * Locked, the offset between a carriage and its command is kept, not closed: the CoM
 * may sit up to (m_x + m_y) / M DR_LOCK_OFFSET = 20 um off (default rig), 1e-4 of the gear's
 * footprint. Unlocked, the solver leaves a similar offset: at rest on a 50 deg tilt the slider
 * rows' 10 iterations (sim.joint_iterations) hold the battery 9 um short of its command
 * against 2.6 N (100 iterations on every row: 0.06 um, test_lock; the converged answer is the
 * held carriage, which the lock gives exactly). Locked, the contact solver stops once an iteration changes no
 * row's velocity by more than sim.lock_tolerance (1e-5 m/s: a resting contact's impulse then
 * moves by at most m_eff 1e-5 N s per step, 0.1 % of the weight's; at rest about 8 of the 20
 * iterations). */
#define DR_LOCK_FORCE 0.9
#define DR_LOCK_RATE 1e-4   /* m/s */
#define DR_LOCK_OFFSET 1e-4 /* m */
int dr_sim_want_lock(const dr_model *m, const dr_state *s, int flying) {
  const dr_spec *sp = &m->spec;
  if (!sp->sim_stage_lock || sp->sim_fine_always || s->joint_pivot >= 0) return 0;
  if (flying || !s->contact_seen || s->n_contacts == 0) return 0;
  for (int a = 0; a < 2; a++) {
    double fmax = s->drive_fmax[a];
    if (fmax <= 0 || fabs(s->stage_rate[a]) > DR_LOCK_RATE) return 0;
    if (fabs(s->drive_target[a]) > sp->stage_hold_gain * DR_LOCK_OFFSET) return 0;
    if (fabs(s->stage_pos[a]) > sp->stage_travel - 0.002) return 0;
    if (fabs(dr_sim_slider_force(s, a)) > DR_LOCK_FORCE * fmax) return 0;
  }
  return 1;
}

/* Located touchdowns. Bullet solves a ground point only once it is in the ground at the start
 * of a step (the ground's contact processing threshold is 0), so a part that crosses the
 * surface inside a sub-step is caught at the next boundary with its damper's full c v acting
 * for the whole next sub-step, whatever fraction of the last one it spent in the ground: the
 * contact starts up to one sub-step late or early, which for feet 12 us apart and a 100 us
 * sub-step decided the roll rate after the bounce (-4.8 vs -29 deg/s for 0.8 mm of release
 * height, docs/physics.md). Instead each part's touchdown is placed in time: from its lowest
 * point z above the ground and that material point's normal speed vz (< 0), it crosses at
 * t = (z + DR_TOUCH_DEPTH) / -vz, and a sub-step boundary is put there (gravity's 0.5 g t^2 and
 * the turn's curvature move the point by under 1e-7 m in a 100 us sub-step). Only touchdowns
 * faster than v_fine (fine_speed), the ones the sub-stepping resolves, are located.
 *
 * Short steps are avoided where they can be: a joint's position error e is corrected by Bullet
 * at a speed ERP e / h, so a sub-microsecond step turns round-off in the slider rows into a
 * transient of metres per second (seen: 3.4 J in a 0.9 us step). A touchdown is looked for two
 * sub-steps ahead: one between h and 2 h away is reached in two equal steps, one within h in
 * one; a short step remains where two touchdowns lie closer than that (feet at 0.1 deg of tilt,
 * 12 us apart) or one lies within h / 2 of the base step's end. Bullet skips a step shorter
 * than its float epsilon (1.2e-7 s, btFuzzyZero in stepSimulation): no step is shorter than
 * DR_TOUCH_MIN_S. */
#define DR_TOUCH_DEPTH 2e-6 /* m */
#define DR_TOUCH_MIN_S 2.5e-7 /* s */

double dr_sim_next_substep(double h, double R, double tc) {
  double hk;
  if (tc <= R) {
    if (tc <= h) hk = tc;          /* within this sub-step: the boundary there */
    else hk = 0.5 * tc;            /* within the next: two equal steps to it */
  } else {
    hk = R <= 1.5 * h ? R : R < 2 * h ? 0.5 * R : h; /* no piece under h / 2 at the base step's end */
  }
  if (hk < DR_TOUCH_MIN_S) hk = fmin(DR_TOUCH_MIN_S, R);
  return hk;
}

double dr_sim_touchdown_time(const dr_model *m, const dr_state *s, double window) {
  const dr_spec *sp = &m->spec;
  if (!sp->ground_enabled || s->coasting) return INFINITY;
  double vf = fine_speed(m), margin = 0.001, tc = INFINITY;
  double w1[DR_NBODY], v1[DR_NBODY], vtop = speed_bounds(m, s, w1, v1);
  if (vtop * (1 + 1e-9) <= vf) return INFINITY; /* no point is fast enough (as in dr_sim_want_substeps) */
  for (int k = 0; k < m->n_parts; k++) {
    double z, vz;
    if (!part_low_speed(m, s, k, w1, v1, window, margin, &z, &vz)) continue;
    if (z <= 0) continue; /* in the ground already */
    if (-vz <= vf || z + vz * window >= -DR_TOUCH_DEPTH) continue; /* slow, or stays out */
    double t = (z + DR_TOUCH_DEPTH) / -vz;
    if (t < tc) tc = t;
  }
  return tc;
}
