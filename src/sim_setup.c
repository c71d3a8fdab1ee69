/* sim_setup.c: a trial's state at release (bodies, sliders, fixture, device) and what is read
 * from a state (kinematics, clearance, angular momentum, energy, end time). */
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aero.h"
#include "loads.h"
#include "mathx.h"
#include "sim_internal.h"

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

void dr_sim_read_kinematics(const dr_model *m, dr_state *s) {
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
  dr_sim_read_kinematics(m, s);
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
