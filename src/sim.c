/* sim.c: trial state set-up and stepping (release, re-centring, sub-stepping, contacts). */
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aero.h"
#include "loads.h"
#include "mathx.h"

/* re-centre once the vehicle is this far from the physics origin */
#define DR_RECENTER_DIST 1.0

static void body_world_pose(const dr_model *m, int b, const double R[9], const double ob[3],
                            double off_x, double off_y, double out[3]) {
  double c[3];
  v3_copy(c, m->body[b].com);
  if (b >= DR_BODY_CARRIAGE_X) c[0] += off_x;
  if (b >= DR_BODY_CARRIAGE_Y) c[1] += off_y;
  m3_apply(out, R, c);
  v3_add(out, out, ob);
}

static void add_shapes(const dr_model *m, int b, dr_phys_body_def *d) {
  d->n_shapes = 0;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    if (p->body != b) continue;
    dr_phys_shape *sh = &d->shapes[d->n_shapes++];
    sh->shape = p->shape;
    v3_copy(sh->half, p->half);
    v3_sub(sh->pos, p->pos, m->body[b].com);
    memcpy(sh->rot, p->rot, sizeof sh->rot);
  }
}

/* lowest point of the vehicle relative to O_B for attitude R and stage offsets */
static double lowest_rel(const dr_model *m, const double R[9], double off_x, double off_y) {
  double zmin = 1e30;
  for (int k = 0; k < m->n_parts; k++) {
    double c[3], cw[3];
    dr_model_part_position(m, k, off_x, off_y, c);
    m3_apply(cw, R, c);
    double z = dr_part_lowest_z(&m->parts[k], R, cw);
    if (z < zmin) zmin = z;
  }
  return zmin;
}

static void read_kinematics(const dr_model *m, dr_state *s) {
  double msum = 0, c[3] = {0, 0, 0}, cv[3] = {0, 0, 0};
  for (int b = 0; b < DR_NBODY; b++) {
    if (s->coasting) {
      dr_coast_body(&s->coast, b, s->pos[b], s->quat[b], s->vel[b], s->omega[b]);
    } else {
      double p[3];
      dr_phys_get_body(s->phys, b, p, s->quat[b], s->vel[b], s->omega[b]);
      v3_add(s->pos[b], p, s->origin);
    }
    v3_axpy(c, m->body[b].mass, s->pos[b]);
    v3_axpy(cv, m->body[b].mass, s->vel[b]);
    msum += m->body[b].mass;
  }
  v3_scale(s->com, c, 1 / msum);
  v3_scale(s->com_vel, cv, 1 / msum);
  quat_to_m3(s->R, s->quat[0]);
  m3_roll_pitch(s->R, &s->roll, &s->pitch); /* yaw only where it is read (dr_state_yaw) */
  s->tilt = m3_tilt(s->R);
  if (s->coasting) {
    s->stage_pos[0] = s->coast.s[0];
    s->stage_pos[1] = s->coast.s[1];
  } else {
    /* each slider's depth along its axis, in the frame of its first body (as Bullet's
       getLinDepth, from the fresh poses): x on the frame, y on carriage x (axis = its y) */
    double Rx[9], ax[3], ay[3];
    v3_sub(ax, m->body[DR_BODY_CARRIAGE_X].com, m->body[DR_BODY_FRAME].com);
    v3_sub(ay, m->body[DR_BODY_CARRIAGE_Y].com, m->body[DR_BODY_CARRIAGE_X].com);
    quat_to_m3(Rx, s->quat[DR_BODY_CARRIAGE_X]);
    s->stage_pos[0] = dr_slider_coordinate(s->pos[DR_BODY_FRAME], s->R, s->pos[DR_BODY_CARRIAGE_X], ax, 0);
    s->stage_pos[1] = dr_slider_coordinate(s->pos[DR_BODY_CARRIAGE_X], Rx, s->pos[DR_BODY_CARRIAGE_Y], ay, 1);
  }
  s->ground_z = m->spec.ground_enabled ? dr_phys_ground_z(s->phys) + s->origin[2] : -INFINITY;
}

static int dr_state_init_full(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, int pivot_locked,
                              dr_phys_body_def *bare_defs, dr_phys *reuse, char *err, size_t errlen);

int dr_state_init(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, char *err, size_t errlen) {
  return dr_state_init_ex(m, s, seed, index, 0, err, errlen);
}

double dr_state_bench_bare(const dr_model *m, double t_total, char *err, size_t errlen) {
  dr_state *s = malloc(sizeof *s);
  dr_phys_body_def *defs = calloc(DR_NBODY, sizeof *defs);
  double secs = -1;
  if (s && defs && dr_state_init_full(m, s, 1, 0, 0, defs, NULL, err, errlen) == 0) {
    const dr_spec *sp = &m->spec;
    dr_phys_world_def wd = {sp->sim_gravity, 1, 0.0 - s->origin[2], sp->ground_friction, sp->ground_restitution,
                            sp->ground_stiffness, sp->ground_damping, 0, 0, sp->sim_solver_iterations};
    double px[3], py[3];
    v3_sub(px, m->body[DR_BODY_CARRIAGE_X].com, m->body[DR_BODY_FRAME].com);
    v3_sub(py, m->body[DR_BODY_CARRIAGE_Y].com, m->body[DR_BODY_CARRIAGE_X].com);
    secs = dr_phys_bench_bare(&wd, defs, px, py, sp->stage_travel, m->dt, t_total);
  }
  if (s) dr_state_free(s);
  free(s);
  free(defs);
  return secs;
}

int dr_state_init_ex(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, int pivot_locked,
                     char *err, size_t errlen) {
  return dr_state_init_full(m, s, seed, index, pivot_locked, NULL, NULL, err, errlen);
}

int dr_state_init_reuse(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, dr_phys *world, char *err,
                        size_t errlen) {
  return dr_state_init_full(m, s, seed, index, 0, NULL, world, err, errlen);
}

static int dr_state_init_full(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, int pivot_locked,
                              dr_phys_body_def *bare_defs, dr_phys *reuse, char *err, size_t errlen) {
  memset(s, 0, sizeof *s);
  s->bare_defs = bare_defs;
  s->pivot_locked = pivot_locked;
  const dr_spec *sp = &m->spec;
  double q[4], R[9];
  quat_from_euler(q, m->roll0, m->pitch0, m->yaw0);
  quat_to_m3(R, q);
  double off_x = sp->stage_drive == DR_DRIVE_HOLD ? sp->stage_offset_x : 0.0;
  double off_y = sp->stage_drive == DR_DRIVE_HOLD ? sp->stage_offset_y : 0.0;
  /* place O_B so that the lowest point is release.height above the ground (z = 0) */
  double ob[3] = {0, 0, sp->release_height - lowest_rel(m, R, off_x, off_y)};
  double frame_world[3];
  body_world_pose(m, DR_BODY_FRAME, R, ob, off_x, off_y, frame_world);
  if (sp->sim_recenter) v3_copy(s->origin, frame_world);
  dr_phys_world_def wd = {sp->sim_gravity, sp->ground_enabled, 0.0 - s->origin[2], sp->ground_friction,
                          sp->ground_restitution, sp->ground_stiffness, sp->ground_damping,
                          sp->ground_model == DR_CONTACT_HUNT_CROSSLEY, sp->ground_hc_damping,
                          sp->sim_solver_iterations};
  if (reuse) {
    dr_phys_reset(reuse, &wd);
    s->phys = reuse;
    s->phys_borrowed = 1;
  } else {
    s->phys = dr_phys_create(&wd);
  }
  if (!s->phys) {
    snprintf(err, errlen, "cannot create the physics world");
    return -1;
  }
  double w_world[3];
  m3_apply(w_world, R, m->omega0);
  for (int b = 0; b < DR_NBODY; b++) {
    dr_phys_body_def d;
    memset(&d, 0, sizeof d);
    d.mass = m->body[b].mass;
    v3_copy(d.inertia, m->body[b].inertia);
    add_shapes(m, b, &d);
    double pw[3];
    body_world_pose(m, b, R, ob, off_x, off_y, pw);
    v3_sub(d.pos, pw, s->origin);
    memcpy(d.quat, q, sizeof q);
    /* rigid-body velocity field about the frame CoM */
    double r[3], wxr[3];
    v3_sub(r, pw, frame_world);
    v3_cross(wxr, w_world, r);
    v3_add(d.vel, sp->release_velocity, wxr);
    v3_copy(d.omega, w_world);
    if (s->bare_defs) s->bare_defs[b] = d;
    int id = dr_phys_add_body(s->phys, &d);
    if (id != b) {
      snprintf(err, errlen, "internal: body order");
      return -1;
    }
  }
  double I3[9];
  m3_identity(I3);
  double rz[9];
  m3_rot_z(rz, DR_PI / 2);
  double pa[3], zero[3] = {0, 0, 0};
  double tr = sp->stage_travel;
  v3_sub(pa, m->body[DR_BODY_CARRIAGE_X].com, m->body[DR_BODY_FRAME].com);
  /* slider coordinate 0 = centred carriage: the joint frame in A sits at the centred position,
     so a carriage that starts at its offset starts at that slider coordinate */
  /* the stops' law acts on the relative motion of the two sides of each joint: frame against
     both carriages (x), frame + lower carriage against the upper one (y) */
  double m_f = m->body[DR_BODY_FRAME].mass, m_x = m->body[DR_BODY_CARRIAGE_X].mass, m_y = m->body[DR_BODY_CARRIAGE_Y].mass;
  dr_phys_stop_def stop = {-tr, tr, sp->stage_stop_stiffness, sp->stage_stop_damping, m_f * (m_x + m_y) / (m_f + m_x + m_y)};
  s->joint_x = dr_phys_add_slider(s->phys, DR_BODY_FRAME, DR_BODY_CARRIAGE_X, pa, I3, zero, I3, &stop);
  stop.mass = (m_f + m_x) * m_y / (m_f + m_x + m_y);
  v3_sub(pa, m->body[DR_BODY_CARRIAGE_Y].com, m->body[DR_BODY_CARRIAGE_X].com);
  s->joint_y = dr_phys_add_slider(s->phys, DR_BODY_CARRIAGE_X, DR_BODY_CARRIAGE_Y, pa, rz, zero, rz, &stop);
  s->joint_pivot = -1;
  s->pivot_torque = NAN;
  if (sp->fixture_type == DR_FIXTURE_PIVOT_ROLL) {
    /* the paper's roll rig: a hinge about body x through the hub centre O_B */
    double pivot[3], axis[3] = {1, 0, 0};
    v3_scale(pivot, m->body[DR_BODY_FRAME].com, -1.0);
    s->joint_pivot = dr_phys_add_world_hinge(s->phys, DR_BODY_FRAME, pivot, axis, s->pivot_locked);
  }
  s->stage_target[0] = off_x;
  s->stage_target[1] = off_y;
  s->gust_rng = dr_rng_make(seed, index, DR_RNG_STREAM_GUST);
  s->first_class = DR_NCLASS;
  s->compression_time = NAN;
  s->rest_since = -1;
  s->iterations = sp->sim_solver_iterations;
  dr_phys_set_lock_tolerance(s->phys, sp->sim_lock_tolerance);
  for (int b = 0; b < DR_NBODY; b++) dr_phys_body_box(s->phys, b, s->box_c[b], s->box_h[b]);
  if (sp->sim_stage_lock && !sp->sim_fine_always) dr_phys_lock_prepare(s->phys);
  s->status = DR_STATUS_OK;
  read_kinematics(m, s);
  /* the device: the still period before release calibrates the estimator */
  s->device = sp->controller_mode != DR_MODE_OFF;
  dr_imu_init(&s->imu, &m->si, seed, index);
  dr_estimator_init(&s->est, &m->si, q, seed, index);
  dr_controller_init(&s->ctl, &m->si);
  dr_stage_init(&s->stage, &m->si, s->stage_pos);
  /* released from rest: free fall reads zero specific force; on the pivot the frame is held */
  v3_set(s->accel_prev, 0, 0, sp->fixture_type == DR_FIXTURE_PIVOT_ROLL ? 0.0 : -sp->sim_gravity);
  dr_estimator_angles(&s->est, &s->est_roll, &s->est_pitch, NULL);
  const double down[3] = {0, 0, -1};
  s->cda_release = dr_aero_cda(m, s, down);
  s->bare_defs = NULL;
  dr_loads_init(m, s);
  return 0;
}

void dr_state_free(dr_state *s) {
  if (s->phys && !s->phys_borrowed) dr_phys_destroy(s->phys); /* a borrowed world stays its owner's */
  s->phys = NULL;
}

double dr_state_yaw(const dr_state *s) { return m3_yaw(s->R); }

double dr_state_clearance(const dr_model *m, const dr_state *s) {
  double ob[3], rel[3];
  /* O_B from the frame CoM */
  m3_apply(rel, s->R, m->body[0].com);
  v3_sub(ob, s->pos[0], rel);
  return ob[2] + lowest_rel(m, s->R, s->stage_pos[0], s->stage_pos[1]) - s->ground_z;
}

void dr_state_angular_momentum(const dr_model *m, const dr_state *s, double L[3]) {
  v3_set(L, 0, 0, 0);
  for (int b = 0; b < DR_NBODY; b++) {
    double Rb[9], Rt[9], Iw[9], tmp[9], Ib[9] = {0};
    quat_to_m3(Rb, s->quat[b]);
    Ib[0] = m->body[b].inertia[0];
    Ib[4] = m->body[b].inertia[1];
    Ib[8] = m->body[b].inertia[2];
    m3_transpose(Rt, Rb);
    m3_mul(tmp, Rb, Ib);
    m3_mul(Iw, tmp, Rt);
    double Lw[3], r[3], v[3], rxv[3];
    m3_apply(Lw, Iw, s->omega[b]);
    v3_add(L, L, Lw);
    v3_sub(r, s->pos[b], s->com);
    v3_sub(v, s->vel[b], s->com_vel);
    v3_cross(rxv, r, v);
    v3_axpy(L, m->body[b].mass, rxv);
  }
}

double dr_state_energy(const dr_model *m, const dr_state *s) {
  double E = 0;
  for (int b = 0; b < DR_NBODY; b++) {
    double Rb[9], wb[3];
    quat_to_m3(Rb, s->quat[b]);
    m3_apply_t(wb, Rb, s->omega[b]); /* body-axis rates: the inertia is diagonal there */
    const double *I = m->body[b].inertia;
    E += 0.5 * m->body[b].mass * v3_dot(s->vel[b], s->vel[b]);
    E += 0.5 * (I[0] * wb[0] * wb[0] + I[1] * wb[1] * wb[1] + I[2] * wb[2] * wb[2]);
    E += m->body[b].mass * m->spec.sim_gravity * s->pos[b][2];
  }
  return E;
}

double dr_state_end_time(const dr_model *m, const dr_state *s) {
  const dr_spec *sp = &m->spec;
  if (!sp->ground_enabled) return sp->sim_duration;
  if (s->rested) return s->t;
  if (s->contact_seen) return fmin(sp->sim_duration, s->t_first + sp->sim_after_contact);
  return sp->sim_duration;
}

void dr_state_apply_force(dr_state *s, int b, const double F[3], const double T[3]) {
  if (s->coasting) {
    v3_add(s->coast_F[b], s->coast_F[b], F);
    v3_add(s->coast_T[b], s->coast_T[b], T);
  } else {
    dr_phys_apply_force_torque(s->phys, b, F, T);
  }
}

/* slider motor a (0: x, 1: y): target rate (m/s) and force limit (N) for the next step */
static void slider_drive(dr_state *s, int a, double v, double fmax) {
  s->drive_target[a] = v;
  s->drive_fmax[a] = fmax;
  dr_phys_slider_drive(s->phys, a == 0 ? s->joint_x : s->joint_y, v, fmax);
}

/* N, slider motor force on carriage a over the last step, along its axis */
static double slider_force(const dr_state *s, int a) {
  return s->coasting ? s->coast.motor_force[a] : dr_phys_slider_force(s->phys, a == 0 ? s->joint_x : s->joint_y);
}

/* device on: IMU -> estimator -> controller -> stepper -> slider motors, every physics step */
static void drive_device(const dr_model *m, dr_state *s, double h) {
  const dr_spec *sp = &m->spec;
  double wb[3], f[3], fb[3];
  m3_apply_t(wb, s->R, s->omega[0]);
  double g_vec[3] = {0, 0, -sp->sim_gravity};
  v3_sub(f, s->accel_prev, g_vec); /* specific force: what an accelerometer measures */
  m3_apply_t(fb, s->R, f);
  dr_imu_reading rd;
  if (dr_imu_sample(&s->imu, &m->si, s->t, wb, fb, &rd)) {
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
      double w = slider_force(s, a) * (s->stage_pos[a] - pos_before[a]);
      if (w > 0) s->drive_work_after += w;
    }
    /* the device's job is the flight: at impact the carriages slam into their end stops, which
       says nothing about the drive, so stage metrics stop at first contact */
    return;
  }
  for (int a = 0; a < 2; a++) {
    double F = slider_force(s, a);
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

/* J, energy stored in the ground contact springs (each part's law, shared by depth as in the
 * shim) and in the end stops */
static double spring_energy(const dr_model *m, const dr_state *s) {
  const dr_spec *sp = &m->spec;
  double E = 0;
  for (int i = 0; i < s->n_contacts; i++) {
    const dr_phys_contact *a = &s->contacts[i];
    if (a->distance >= 0) continue;
    double sum = 0;
    for (int j = 0; j < s->n_contacts; j++) {
      const dr_phys_contact *b = &s->contacts[j];
      if (b->body == a->body && b->child == a->child) sum += fmax(-b->distance, DR_PHYS_SHARE_EPS);
    }
    double x = -a->distance;
    int k = dr_part_of_child(m, a->body, a->child);
    const dr_part *p = k >= 0 ? &m->parts[k] : NULL;
    if (p && p->cls == DR_CLASS_GEAR && s->gear_law[p->arm].stiffness > 0) {
      /* a stroking leg: its spring in series with the ground's (phys.h) */
      double ke, xe, d, e;
      dr_phys_part_law_eval(&s->gear_law[p->arm], sp->ground_stiffness, x, &ke, &xe, &d, &e);
      E += (x / sum) * e;
    } else {
      E += 0.5 * sp->ground_stiffness * (x / sum) * x * x;
    }
  }
  for (int ax = 0; ax < 2; ax++) {
    double d = fabs(s->stage_pos[ax]) - sp->stage_travel;
    if (d > 0) E += 0.5 * sp->stage_stop_stiffness * d * d;
  }
  return E;
}

/* after a physics step: the energy audit (after first contact) */
static void audit_energy(const dr_model *m, dr_state *s, double E_before) {
  if (!s->contact_seen) return;
  double E = dr_state_energy(m, s);
  if (s->energy_contact == 0 && s->energy_max_after == 0) {
    s->energy_contact = E_before;
    s->energy_g_min = INFINITY;
  }
  if (E > s->energy_max_after) s->energy_max_after = E;
  double G = E + spring_energy(m, s) - s->drive_work_after;
  if (G < s->energy_g_min) s->energy_g_min = G;
  if (G - s->energy_g_min > s->energy_gain_max) s->energy_gain_max = G - s->energy_g_min;
}

/* the ground plane joins the world when the vehicle is within this gap (m) plus 3 steps of travel */
#define DR_GROUND_ACTIVE_GAP 2.0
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

/* sub-steps for the next step: 1 (the base step) or, while a contact loads or unloads fast,
 * n = ceil(v / v_fine) up to sim.contact_substeps, v the fastest normal speed found: the
 * peak-force error (pi / 2) k (dt / n) v then stays below the vehicle's weight, the bound the
 * base step meets below v_fine (a slow secondary hit needs fewer sub-steps than the impact).
 * Around a force peak (c) the speed passes through zero, so (c) takes all of them.
 * (gap: lowest bounding-box point above the ground, m; travel3: the farthest any point of the
 * vehicle moves in three base steps, m) */
static int want_substeps(const dr_model *m, const dr_state *s, double gap, double travel3) {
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
  /* a part whose centre is higher above the ground than its size (bound, an L1 radius) plus
     reach times a bound on any of its points' speed (L1 norms: |v| + |w| (|r| + bound)) plus
     margin meets neither (a) nor (b): skip it without its lowest point (same decisions) */
  double w1[DR_NBODY], v1[DR_NBODY], vtop = 0;
  for (int b = 0; b < DR_NBODY; b++) {
    w1[b] = fabs(s->omega[b][0]) + fabs(s->omega[b][1]) + fabs(s->omega[b][2]);
    v1[b] = fabs(s->vel[b][0]) + fabs(s->vel[b][1]) + fabs(s->vel[b][2]);
    /* no point of body b moves along z faster than |v_z| + |w|_1 |d|_inf, d its offset from the
       CoM (|(w x d)_z| <= |w_x d_y| + |w_y d_x|), |d|_inf <= |d| <= part_reach */
    vtop = fmax(vtop, fabs(s->vel[b][2]) + w1[b] * m->part_reach[b]);
  }
  /* then neither (a) nor (b) can find a normal speed above v_fine: the same decision without the
     parts (1e-9 to spare for the rounding of the speeds the loop would compute) */
  if (vtop * (1 + 1e-9) <= vf) return 1;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    int b = p->body;
    double c[3], r[3], low[3], v[3];
    m3_apply(r, s->R, m->part_rel[k]); /* the carriages keep the frame's attitude */
    v3_add(c, s->pos[b], r);
    double bound = p->shape == DR_SHAPE_BOX ? p->half[0] + p->half[1] + p->half[2] : p->half[0] + p->half[2];
    double vbound = v1[b] + w1[b] * (fabs(r[0]) + fabs(r[1]) + fabs(r[2]) + bound);
    if (c[2] - s->ground_z - bound > reach * vbound + margin) continue;
    part_lowest_point(p, s->R, c, low);
    double z = low[2] - s->ground_z;
    /* normal speed of the material point there */
    v3_sub(r, low, s->pos[b]);
    v3_cross(v, s->omega[b], r);
    double vz = v[2] + s->vel[b][2];
    if (z < 0 && fabs(vz) > vf && fabs(vz) > vmax && !slack_exit(m, s, p, -z, vz)) vmax = fabs(vz); /* (b) */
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
static int free_flight(const dr_model *m, const dr_state *s, double gap, double travel3, int fine) {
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
static int want_lock(const dr_model *m, const dr_state *s, int flying) {
  const dr_spec *sp = &m->spec;
  if (!sp->sim_stage_lock || sp->sim_fine_always || s->joint_pivot >= 0) return 0;
  if (flying || !s->contact_seen || s->n_contacts == 0) return 0;
  for (int a = 0; a < 2; a++) {
    double fmax = s->drive_fmax[a];
    if (fmax <= 0 || fabs(s->stage_rate[a]) > DR_LOCK_RATE) return 0;
    if (fabs(s->drive_target[a]) > sp->stage_hold_gain * DR_LOCK_OFFSET) return 0;
    if (fabs(s->stage_pos[a]) > sp->stage_travel - 0.002) return 0;
    if (fabs(slider_force(s, a)) > DR_LOCK_FORCE * fmax) return 0;
  }
  return 1;
}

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
  if (on) dr_coast_enter(&s->coast, m, (const double(*)[3])s->pos, (const double(*)[4])s->quat,
                         (const double(*)[3])s->vel, (const double(*)[3])s->omega);
  else coast_sync(s);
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
  int n = want_substeps(m, s, gap, travel3);
  s->force_decided = s->ground_force;
  int flying = free_flight(m, s, gap, travel3, n > 1);
  dr_phys_lock_bodies(s->phys, want_lock(m, s, flying)); /* a no-op when it already is */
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
  for (int k = 0; k < n; k++) {
    if (s->device) drive_device(m, s, h);
    else drive_stage(m, s);
    double pos_before[2] = {s->stage_pos[0], s->stage_pos[1]}, vel_before[3];
    v3_copy(vel_before, s->vel[0]);
    dr_aero_gust_step(m, s, h);
    if (sp->aero_enabled) {
      if (k == 0 || sp->sim_fine_always) dr_aero_forces(m, s, aeroF, aeroT);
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
    /* the energy before the step is kept only for the step of first contact, which a
       coasting step cannot be (no contact without Bullet) */
    double E_before = s->contact_seen || s->coasting ? 0.0 : dr_state_energy(m, s);
    if (s->coasting) {
      const double g[3] = {0, 0, -sp->sim_gravity};
      dr_coast_step(&s->coast, h, g, (const double(*)[3])s->coast_F, (const double(*)[3])s->coast_T,
                    s->drive_target, s->drive_fmax);
      memset(s->coast_F, 0, sizeof s->coast_F);
      memset(s->coast_T, 0, sizeof s->coast_T);
      s->ncoast++;
    } else {
      dr_phys_step(s->phys, h); /* a locked step the motors could not hold is redone unlocked */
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
    if (n > 1) s->nfine++;
    read_kinematics(m, s);
    for (int i = 0; i < 3; i++) s->accel_prev[i] = (s->vel[0][i] - vel_before[i]) / h;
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
    audit_energy(m, s, E_before);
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
