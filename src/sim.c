/* sim.c: one step of a trial (devices and drives, drag, the physics step or the coasting one,
 * loads, the energy audit, metrics, re-centring). Set-up: sim_setup.c; stepping policy:
 * sim_policy.c. */
#include "sim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aero.h"
#include "loads.h"
#include "mathx.h"
#include "sim_internal.h"

/* re-centre once the vehicle is this far from the physics origin */
#define DR_RECENTER_DIST 1.0

/* slider motor a (0: x, 1: y): target rate (m/s) and force limit (N) for the next step */
static void slider_drive(dr_state *s, int a, double v, double fmax) {
  s->drive_target[a] = v;
  s->drive_fmax[a] = fmax;
  dr_phys_slider_drive(s->phys, a == 0 ? s->joint_x : s->joint_y, v, fmax);
}


/* the step [t, t + h] just taken, as the IMU sees it: Bullet (and the coasting integrator) turn the
 * frame at its end-of-step rate over the step, and its velocity change over h is the mean
 * acceleration; each sample is the mean over its own period (src/imu.h), whatever sim.dt */
static void imu_window(const dr_model *m, dr_state *s, double h) {
  double wb[3], f[3], fb[3];
  double g_vec[3] = {0, 0, -m->spec.sim_gravity};
  m3_apply_t(wb, s->R, s->omega[0]);
  v3_sub(f, s->accel_prev, g_vec); /* specific force: what an accelerometer measures */
  m3_apply_t(fb, s->R, f);
  dr_imu_integrate(&s->imu, &m->si, s->t, h, wb, fb, wb, fb);
}

/* device on: IMU -> estimator -> controller -> stepper -> slider motors, every physics step */
static void drive_device(const dr_model *m, dr_state *s, double h) {
  const dr_spec *sp = &m->spec;
  dr_imu_reading rd;
  /* the sample at release from the state now (an empty window); the later ones from the steps'
     means (imu_window after each step) */
  if (s->imu.n_taken == 0) imu_window(m, s, 0.0);
  if (dr_imu_deliver(&s->imu, &m->si, s->t, &rd)) {
    dr_estimator_update(&s->est, &m->si, &rd, rd.dt);
    /* touchdown as the firmware sees it: a specific-force spike (free fall reads ~0, rest 1 g) */
    if (!s->landed && sp->controller_landing_accel > 0 &&
        v3_norm(rd.accel) > m->si.controller_landing_accel) {
      s->landed = 1;
      s->t_landed = rd.t;
      if (sp->controller_on_landing == DR_ON_LANDING_OFF) s->stage.powered = 0;
    }
  }
  double rates[3], target[2], rp[2], rv[2];
  dr_estimator_angles(&s->est, &s->est_roll, &s->est_pitch, NULL);
  dr_estimator_rates(&s->est, rates);
  if (!s->landed) {
    dr_controller_update(&s->ctl, &m->si, s->t, s->est_roll, s->est_pitch, rates, target);
    dr_flight_stage_target(m, s, target); /* flight.alloc joint: the flight controller's target */
  } else {
    /* after touchdown the attitude law has nothing to correct: hold what the counter believes,
       or go to centre */
    double k = dr_stage_usteps_per_m(&m->si);
    for (int a = 0; a < 2; a++)
      target[a] = sp->controller_on_landing == DR_ON_LANDING_CENTER ? 0.0 : (double)s->stage.axis[a].counter / k;
  }
  dr_stage_update(&s->stage, &m->si, h, target, s->stage_pos, rp, rv);
  double fmax = s->landed && sp->controller_on_landing == DR_ON_LANDING_OFF ? 0.0 : sp->stage_force_limit;
  for (int a = 0; a < 2; a++) {
    s->stage_target[a] = target[a];
    slider_drive(s, a, rv[a] + sp->stage_hold_gain * (rp[a] - s->stage_pos[a]), fmax);
  }
}

/* a carriage that meets an end stop where the step counter does not expect it: the steps the
 * counter is off are lost (counted); after touchdown the limit switch re-homes the counter there
 * (stage.rehome_on_landing), as firmware homing against a switch does */
static void check_stops(const dr_model *m, dr_state *s) {
  const dr_spec *sp = &m->spec;
  double k = dr_stage_usteps_per_m(&m->si);
  long lim = dr_stage_travel_usteps(&m->si);
  for (int a = 0; a < 2; a++) {
    int at = fabs(s->stage_pos[a]) >= sp->stage_travel - 2e-4;
    if (at && !s->at_stop[a]) {
      dr_stage_axis *ax = &s->stage.axis[a];
      long actual = s->stage_pos[a] > 0 ? lim : -lim;
      long off = labs(ax->counter - actual);
      if (off > 2L * sp->stage_microsteps) { /* beyond the slip band: unexpected */
        s->stage_lost += off;
        if (s->landed && sp->stage_rehome_on_landing) {
          ax->counter = ax->field = ax->goal = actual;
          ax->sched = (double)actual;
          ax->rate = 0.0;
          ax->rotor = (double)actual / k;
        }
      }
    }
    s->at_stop[a] = at;
  }
}

/* carriage drive force and work over the last step, from the joints' axial forces */
static void stage_power(const dr_model *m, dr_state *s, const double pos_before[2]) {
  if (s->contact_seen) {
    /* the drives' positive work may raise the vehicle's energy; the energy audit allows it */
    for (int a = 0; a < 2; a++) {
      double w = dr_sim_slider_force(s, a) * (s->stage_pos[a] - pos_before[a]);
      if (w > 0) s->drive_work_after += w;
    }
    /* the device's job is the flight: at impact the carriages slam into their end stops, which
       says nothing about the drive, so stage metrics stop at first contact */
    return;
  }
  for (int a = 0; a < 2; a++) {
    double F = dr_sim_slider_force(s, a);
    double dx = s->stage_pos[a] - pos_before[a];
    s->stage_work += fabs(F * dx);
    /* at an end stop the stop takes the load, not the rack */
    if (fabs(s->stage_pos[a]) < m->spec.stage_travel - 1e-4 && fabs(F) > s->stage_peak_force) s->stage_peak_force = fabs(F);
    if (fabs(s->stage_pos[a]) > s->stage_max_offset) s->stage_max_offset = fabs(s->stage_pos[a]);
  }
  s->stage_energy = dr_stage_energy(&s->stage);
  s->stage_missed = s->stage.axis[0].missed + s->stage.axis[1].missed;
}

/* device off: the stage is locked (hold) or moved open loop (sine), an ideal actuator */
static void drive_stage(const dr_model *m, dr_state *s) {
  const dr_spec *sp = &m->spec;
  double rate[2] = {0, 0};
  if (sp->stage_drive == DR_DRIVE_SINE) {
    double w = 2 * DR_PI / sp->stage_sine_period;
    s->stage_target[0] = sp->stage_offset_x * sin(w * s->t);
    s->stage_target[1] = sp->stage_offset_y * sin(w * s->t);
    rate[0] = sp->stage_offset_x * w * cos(w * s->t);
    rate[1] = sp->stage_offset_y * w * cos(w * s->t);
  }
  for (int a = 0; a < 2; a++) {
    double pos = s->stage_pos[a]; /* fresh: read after the last step */
    double v = rate[a] + sp->stage_hold_gain * (s->stage_target[a] - pos);
    slider_drive(s, a, v, sp->stage_force_limit);
  }
}

static int state_finite(const dr_state *s) {
  for (int b = 0; b < DR_NBODY; b++)
    for (int i = 0; i < 3; i++)
      if (!isfinite(s->pos[b][i]) || !isfinite(s->vel[b][i]) || !isfinite(s->omega[b][i])) return 0;
  return 1;
}


/* the ground plane joins the world when the vehicle is within this gap (m) plus 3 steps of travel */
#define DR_GROUND_ACTIVE_GAP 2.0

/* Bullet's bodies take the coasting state (at the hand-back; while coasting they are not read) */
static void coast_sync(dr_state *s) {
  for (int b = 0; b < DR_NBODY; b++) {
    double p[3];
    v3_sub(p, s->pos[b], s->origin);
    dr_phys_set_body(s->phys, b, p, s->quat[b], s->vel[b], s->omega[b]);
  }
}

/* gives the step to the reduced integrator (on) or back to Bullet (off) */
static void set_coasting(const dr_model *m, dr_state *s, int on) {
  if (on == s->coasting) return;
  if (on) {
    dr_coast_enter(&s->coast, m, (const double(*)[3])s->pos, (const double(*)[4])s->quat,
                   (const double(*)[3])s->vel, (const double(*)[3])s->omega);
    s->coast_since = s->t;
  } else {
    coast_sync(s);
    if (m->spec.gear_model == DR_GEAR_COMPLIANT) dr_phys_part_relax(s->phys, s->t - s->coast_since); /* legs extend in flight */
  }
  s->coasting = on;
}

/* m, the lowest point of the bodies' bounding boxes above the ground while coasting: Bullet's
 * dr_phys_min_z computed from the coasting state (the same boxes, in double) */
static double coast_gap(const dr_state *s) {
  double z = INFINITY;
  for (int b = 0; b < DR_NBODY; b++) {
    double R[9];
    quat_to_m3(R, s->quat[b]);
    double cz = s->pos[b][2] + R[6] * s->box_c[b][0] + R[7] * s->box_c[b][1] + R[8] * s->box_c[b][2];
    double ez = fabs(R[6]) * s->box_h[b][0] + fabs(R[7]) * s->box_h[b][1] + fabs(R[8]) * s->box_h[b][2];
    z = fmin(z, cz - ez);
  }
  return z - s->ground_z;
}

/* one physics (sub-)step of length h (nominal: h_nominal); first: the first of its base step (drag is evaluated
 * there and held), fine: the base step is sub-stepped. Returns 1 when the run ended (NaN) */
static int substep(const dr_model *m, dr_state *s, double h, double h_nominal, int first, int fine,
                   double aeroF[DR_NBODY][3], double aeroT[DR_NBODY][3]) {
  const dr_spec *sp = &m->spec;
  if (s->device) drive_device(m, s, h);
  else drive_stage(m, s);
  double pos_before[2] = {s->stage_pos[0], s->stage_pos[1]}, vel_before[3];
  v3_copy(vel_before, s->vel[0]);
  dr_aero_gust_step(m, s, h);
  if (sp->aero_enabled) {
    if (first || sp->sim_fine_always) dr_aero_forces(m, s, aeroF, aeroT);
    for (int b = 0; b < DR_NBODY; b++) dr_state_apply_force(s, b, aeroF[b], aeroT[b]);
  }
  dr_flight_apply(m, s, h); /* rotors: thrust and yaw torque at the rotors (src/flight.h) */
  if (s->joint_pivot >= 0 && sp->fixture_pivot_damping > 0) {
    /* bearing friction about the hinge (body x) */
    double ax[3] = {s->R[0], s->R[3], s->R[6]}, tq[3], zero[3] = {0, 0, 0};
    v3_scale(tq, ax, -sp->fixture_pivot_damping * v3_dot(s->omega[0], ax));
    dr_state_apply_force(s, DR_BODY_FRAME, zero, tq);
  }

  double v_before[3];
  v3_copy(v_before, s->com_vel);
  double tilt_before = s->tilt, roll_before = s->roll, pitch_before = s->pitch;
  /* the audit's state: the one before the step, whose contacts (depths) the step detects
     (sim_audit.c); before the first contact only a Bullet step can make it */
  double E_before = s->contact_seen || !s->coasting ? dr_state_energy(m, s) : 0.0;
  double work_before = s->drive_work_after;
  if (s->coasting) {
    const double g[3] = {0, 0, -sp->sim_gravity};
    dr_coast_step(&s->coast, h, g, (const double(*)[3])s->coast_F, (const double(*)[3])s->coast_T,
                  s->drive_target, s->drive_fmax);
    memset(s->coast_F, 0, sizeof s->coast_F);
    memset(s->coast_T, 0, sizeof s->coast_T);
    s->ncoast++;
  } else {
    /* a step cut short at a touchdown corrects the joints' errors no faster than a full one */
    if (h < h_nominal) dr_phys_set_joint_erp_scale(s->phys, h / h_nominal);
    dr_phys_step(s->phys, h); /* a locked step the motors could not hold is redone unlocked */
    if (h < h_nominal) dr_phys_set_joint_erp_scale(s->phys, 1.0);
  }
  s->nsub++;
  if (s->joint_pivot >= 0) {
    /* the hinge holds against gravity: the gravity torque about the pivot is minus its torque */
    double ob[3], rel[3], ax[3] = {s->R[0], s->R[3], s->R[6]};
    m3_apply(rel, s->R, m->body[0].com);
    v3_sub(ob, s->pos[0], rel);
    v3_sub(ob, ob, s->origin);
    s->pivot_torque = -dr_phys_hinge_torque(s->phys, s->joint_pivot, ob, ax);
  }
  if (fine) s->nfine++;
  dr_sim_read_kinematics(m, s);
  for (int i = 0; i < 3; i++) s->accel_prev[i] = (s->vel[0][i] - vel_before[i]) / h;
  if (s->device) imu_window(m, s, h);
  stage_power(m, s, pos_before);
  for (int a = 0; a < 2; a++) s->stage_rate[a] = (s->stage_pos[a] - pos_before[a]) / h;
  if (s->device) check_stops(m, s);
  s->n_contacts = s->coasting ? 0 : dr_phys_contacts(s->phys, s->contacts, DR_MAX_CONTACTS);
  if (s->n_contacts > DR_MAX_CONTACTS) { /* the shim returns the full count: the rest are dropped */
    s->n_contacts = DR_MAX_CONTACTS;
    s->warn_contact_overflow++;
  }
  double Jz = dr_loads_accumulate(m, s, h);
  if (Jz > 0 && !s->contact_seen) {
    s->contact_seen = 1;
    s->t_first = s->t + 0.5 * h; /* the crossing lies within this step */
    v3_copy(s->v_impact, v_before);
    s->tilt_impact = tilt_before;
    s->roll_impact = roll_before;
    s->pitch_impact = pitch_before;
  }
  s->in_contact = Jz > 0;
  s->ground_force = Jz / h;
  if (s->contact_seen) dr_sim_audit_energy(m, s, E_before, pos_before, work_before);
  if (s->on_substep) s->on_substep(s->substep_user, m, s, h);
  s->t += h;
  if (s->contact_seen && isnan(s->compression_time) && s->com_vel[2] >= 0)
    s->compression_time = s->t - s->t_first;
  if (!s->contact_seen) {
    if (s->tilt > m->si.metrics_settle_band) s->last_out_of_band = s->t;
    if (s->tilt > s->max_tilt) s->max_tilt = s->tilt;
    if (fabs(s->roll) > s->max_roll) s->max_roll = fabs(s->roll);
    if (fabs(s->pitch) > s->max_pitch) s->max_pitch = fabs(s->pitch);
  }
  if (s->contact_seen && !s->rested) {
    /* at rest: slow and not turning, continuously for sim.rest_time (read only then) */
    if (v3_norm(s->vel[0]) < sp->sim_rest_speed && v3_norm(s->omega[0]) < m->si.sim_rest_rate) {
      if (s->rest_since < 0) {
        s->rest_since = s->t - h;
        s->rest_Jz = s->rest_T = 0;
      }
      s->rest_Jz += Jz;
      s->rest_T += h;
      if (s->t - s->rest_since >= sp->sim_rest_time - 1e-9) s->rested = 1;
    } else {
      s->rest_since = -1;
    }
  }
  if (!state_finite(s)) {
    s->warn_nan++;
    s->status = DR_STATUS_NAN;
    s->done = 1;
    return 1;
  }
  return 0;
}

int dr_step(const dr_model *m, dr_state *s) {
  if (s->done) return 1;
  const dr_spec *sp = &m->spec;
  double gap = INFINITY; /* m, the vehicle's lowest bounding-box point above the ground */
  /* m, the farthest any point of the vehicle moves in three base steps */
  double travel3 = 3.0 * (v3_norm(s->vel[0]) + v3_norm(s->omega[0]) * m->reach) * m->dt;
  if (sp->ground_enabled) {
    gap = s->coasting ? coast_gap(s) : dr_phys_min_z(s->phys) - dr_phys_ground_z(s->phys);
    dr_phys_ground_active(s->phys, gap < DR_GROUND_ACTIVE_GAP + travel3);
  }
  int n = dr_sim_want_substeps(m, s, gap, travel3);
  s->force_decided = s->ground_force;
  int flying = dr_sim_free_flight(m, s, gap, travel3, n > 1);
  dr_phys_lock_bodies(s->phys, dr_sim_want_lock(m, s, flying)); /* a no-op when it already is */
  set_coasting(m, s, flying && sp->sim_coast);
  int iters = flying && sp->sim_flight_iterations < sp->sim_solver_iterations ? sp->sim_flight_iterations
                                                                               : sp->sim_solver_iterations;
  if (!s->coasting && iters != s->iterations) {
    dr_phys_set_solver_iterations(s->phys, iters);
    s->iterations = iters;
  }
  /* a base step with contact: the contacts take all the iterations, the slider rows (which
     converge in the flight's) sim.joint_iterations; fine sub-steps solve everything alike */
  int ji = !flying && n == 1 && !sp->sim_fine_always && s->joint_pivot < 0 && sp->sim_joint_iterations < iters
               ? sp->sim_joint_iterations : 0;
  if (!s->coasting && ji != s->joint_iterations) {
    dr_phys_set_joint_iterations(s->phys, ji);
    s->joint_iterations = ji;
  }
  double h = m->dt / n;
  /* drag changes little over one base step: on fine sub-steps it is evaluated once per
     sim.dt and held (sim.fine_always: every sub-step, the reference) */
  double aeroF[DR_NBODY][3], aeroT[DR_NBODY][3];
  /* sub-steps of h, or placed at the parts' touchdowns (located touchdowns, sim_policy.c);
     without one the n sub-steps are h each, exactly */
  int cuts = 0, first = 1;
  double R = m->dt; /* s, left of the base step once a touchdown was placed */
  for (int k = 0; cuts ? R > 0 : k < n; k++) {
    double hk = h;
    if (cuts < DR_TOUCH_MAX) {
      double tc = dr_sim_touchdown_time(m, s, fmin(cuts ? R : (n - k) * h, 2 * h));
      if (tc < INFINITY || cuts) {
        if (!cuts) R = (n - k) * h;
        hk = dr_sim_next_substep(h, R, tc);
        cuts++;
      }
    } else if (cuts) {
      hk = dr_sim_next_substep(h, R, INFINITY);
    }
    if (substep(m, s, hk, h, first, n > 1, aeroF, aeroT)) return 1;
    first = 0;
    if (cuts) R = R - hk > 1e-12 * h ? R - hk : 0;
  }
  s->nstep++;
  if (sp->sim_recenter) {
    double p[3];
    if (s->coasting) v3_sub(p, s->pos[DR_BODY_FRAME], s->origin); /* Bullet's bodies are synced at the hand-back */
    else dr_phys_get_body(s->phys, DR_BODY_FRAME, p, NULL, NULL, NULL);
    if (v3_norm(p) > DR_RECENTER_DIST) {
      dr_phys_shift(s->phys, p);
      v3_add(s->origin, s->origin, p);
    }
  }
  /* the end test uses whole steps so runs with different dt end at the same time */
  double t_end = dr_state_end_time(m, s);
  if (s->t >= t_end - 1e-9) {
    s->done = 1;
    if (sp->ground_enabled && !s->contact_seen) s->status = DR_STATUS_NO_CONTACT;
  }
  return s->done;
}
