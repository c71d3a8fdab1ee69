/* paper_reduced.c: the paper's reduced model, eqs. 15-16 (see paper_reduced.h for what it
 * is and is not). */
#include "paper_reduced.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mathx.h"

void dr_reduced_inertia(const dr_model *m, double I[3]) {
  /* parallel axis from the system CoM to O_B */
  const double *c = m->com;
  double M = m->total_mass;
  I[0] = m->inertia[0] + M * (c[1] * c[1] + c[2] * c[2]);
  I[1] = m->inertia[4] + M * (c[0] * c[0] + c[2] * c[2]);
  I[2] = m->inertia[8] + M * (c[0] * c[0] + c[1] * c[1]);
}

void dr_reduced_torque(const dr_model *m, const double xs[2], double tau[2]) {
  /* the weight m_s g of the battery at (x_s, y_s) about a support at O_B: the term free fall lacks */
  double w = m->spec.battery_mass * m->g;
  tau[0] = -w * xs[1];
  tau[1] = w * xs[0];
}

double dr_reduced_contact_time(const dr_model *m) {
  const dr_spec *sp = &m->spec;
  if (!sp->ground_enabled) return INFINITY;
  double g = m->g, h = sp->release_height, vz = sp->release_velocity[2];
  if (g <= 0) return vz < 0 ? h / -vz : INFINITY;
  return (vz + sqrt(vz * vz + 2 * g * h)) / g;
}

static double tilt_of(const double ang[3]) { return acos(fmin(1.0, fmax(-1.0, cos(ang[0]) * cos(ang[1])))); }

static void body_rates(const dr_reduced_state *s, double wb[3]) { v3_copy(wb, s->rate); }

int dr_reduced_init(const dr_model *m, dr_reduced_state *s, uint64_t seed, uint64_t index, char *err,
                    size_t errlen) {
  const dr_spec *sp = &m->spec;
  memset(s, 0, sizeof *s);
  if (sp->flight_enabled) {
    snprintf(err, errlen, "key 'model': value 'paper_reduced' integrates eqs. 15-16 with the rotors off; "
                          "it cannot run with flight.enabled = true");
    return -1;
  }
  if (dr_imu_check_spec(sp, err, errlen) != 0) return -1;
  s->ang[0] = m->roll0;
  s->ang[1] = m->pitch0;
  s->ang[2] = m->yaw0;
  v3_copy(s->rate, m->omega0);
  s->xs[0] = sp->stage_drive == DR_DRIVE_HOLD ? sp->stage_offset_x : 0.0;
  s->xs[1] = sp->stage_drive == DR_DRIVE_HOLD ? sp->stage_offset_y : 0.0;
  s->target[0] = s->xs[0];
  s->target[1] = s->xs[1];
  s->z = sp->release_height;
  v3_copy(s->vel, sp->release_velocity);
  s->tilt = tilt_of(s->ang);
  s->device = sp->controller_mode != DR_MODE_OFF;
  double q[4];
  quat_from_euler(q, s->ang[0], s->ang[1], s->ang[2]);
  dr_imu_init(&s->imu, &m->si, seed, index);
  dr_estimator_init(&s->est, &m->si, q, seed, index);
  dr_controller_init(&s->ctl, &m->si);
  dr_stage_init(&s->stage, &m->si, s->xs);
  s->status = DR_STATUS_OK;
  return 0;
}

/* the stage over the coming h: new carriage positions and velocities */
static void move_stage(const dr_model *m, dr_reduced_state *s, double h, double xs1[2], double vs1[2]) {
  const dr_spec *sp = &m->spec;
  if (s->device) {
    double wb[3], zero[3] = {0, 0, 0}, rates[3], roll, pitch, rp[2], rv[2];
    body_rates(s, wb);
    dr_imu_reading rd;
    /* free fall without drag: the accelerometer reads zero specific force */
    if (dr_imu_sample(&s->imu, &m->si, s->t, wb, zero, &rd)) dr_estimator_update(&s->est, &m->si, &rd, rd.dt);
    dr_estimator_angles(&s->est, &roll, &pitch, NULL);
    dr_estimator_rates(&s->est, rates);
    dr_controller_update(&s->ctl, &m->si, s->t, roll, pitch, rates, s->target);
    dr_stage_update(&s->stage, &m->si, h, s->target, s->xs, rp, rv);
    for (int a = 0; a < 2; a++) {
      /* rigid: the carriage ends the step on the field */
      xs1[a] = rp[a] + rv[a] * h;
      vs1[a] = rv[a];
    }
    return;
  }
  if (sp->stage_drive == DR_DRIVE_SINE) {
    double w = 2 * DR_PI / sp->stage_sine_period, t1 = s->t + h;
    double amp[2] = {sp->stage_offset_x, sp->stage_offset_y};
    for (int a = 0; a < 2; a++) {
      xs1[a] = amp[a] * sin(w * t1);
      vs1[a] = amp[a] * w * cos(w * t1);
      s->target[a] = xs1[a];
    }
    return;
  }
  for (int a = 0; a < 2; a++) {
    xs1[a] = s->target[a];
    vs1[a] = 0;
  }
}

int dr_reduced_step(const dr_model *m, dr_reduced_state *s) {
  if (s->done) return 1;
  const dr_spec *sp = &m->spec;
  double t_c = dr_reduced_contact_time(m), t_end = fmin(t_c, sp->sim_duration);
  double h = fmin(m->dt, t_end - s->t);
  if (h <= 1e-12) h = 0;
  double xs1[2], vs1[2], mid[2], tau[2], I[3];
  if (h > 0) {
    move_stage(m, s, h, xs1, vs1);
  } else {
    memcpy(xs1, s->xs, sizeof xs1);
    memcpy(vs1, s->vs, sizeof vs1);
  }
  for (int a = 0; a < 2; a++) mid[a] = 0.5 * (s->xs[a] + xs1[a]);
  dr_reduced_torque(m, mid, tau);
  dr_reduced_inertia(m, I);
  /* eq. 15 with tau_rot = 0, tau_z = 0 */
  double acc[3] = {tau[0] / I[0], tau[1] / I[1], 0.0};
  for (int i = 0; i < 3; i++) {
    double r0 = s->rate[i];
    s->rate[i] = r0 + h * acc[i];
    s->ang[i] += 0.5 * h * (r0 + s->rate[i]);
  }
  for (int a = 0; a < 2; a++) {
    s->xs[a] = xs1[a];
    s->vs[a] = vs1[a];
    if (fabs(s->xs[a]) > s->stage_max_offset) s->stage_max_offset = fabs(s->xs[a]);
  }
  s->z += h * (s->vel[2] - 0.5 * m->g * h);
  s->vel[2] -= m->g * h;
  s->t += h;
  s->nstep++;
  s->tilt = tilt_of(s->ang);
  if (s->tilt > s->max_tilt) s->max_tilt = s->tilt;
  if (fabs(s->ang[0]) > s->max_roll) s->max_roll = fabs(s->ang[0]);
  if (fabs(s->ang[1]) > s->max_pitch) s->max_pitch = fabs(s->ang[1]);
  if (s->tilt > m->si.metrics_settle_band) s->last_out_of_band = s->t;
  for (int i = 0; i < 3; i++)
    if (!isfinite(s->ang[i]) || !isfinite(s->rate[i])) {
      s->status = DR_STATUS_NAN;
      s->done = 1;
      return 1;
    }
  if (s->t >= t_end - 1e-12) {
    s->done = 1;
    if (t_c <= sp->sim_duration) {
      s->contact_seen = 1;
      s->t_first = t_c;
      s->z = 0;
      v3_copy(s->v_impact, s->vel);
      s->tilt_impact = s->tilt;
    } else if (sp->ground_enabled) {
      s->status = DR_STATUS_NO_CONTACT;
    }
  }
  return s->done;
}

void dr_reduced_collect(const dr_model *m, const dr_reduced_state *s, dr_result *r) {
  const dr_spec *sp = &m->spec;
  dr_result_init(r); /* NaN for every double: loads, post-contact fields stay NaN */
  r->status = s->status;
  r->total_mass = m->total_mass;
  memcpy(r->inertia, m->inertia, sizeof r->inertia);
  memcpy(r->com, m->com, sizeof r->com);
  r->max_tilt = s->max_tilt / DR_DEG;
  r->max_roll = s->max_roll / DR_DEG;
  r->max_pitch = s->max_pitch / DR_DEG;
  r->first_contact_part = DR_NCLASS; /* no geometry: "none" */
  r->orientation_at_impact = DR_ORIENT_NONE;
  r->retained = s->max_tilt < m->si.metrics_retention_tilt;
  double tilt_end = s->contact_seen ? s->tilt_impact : s->tilt;
  r->settling_time = tilt_end <= m->si.metrics_settle_band ? s->last_out_of_band : NAN;
  r->stage_energy = dr_stage_energy(&s->stage);
  r->stage_max_offset = s->stage_max_offset;
  r->stage_missed_steps = 0; /* rigid stage: no pole slip */
  if (s->contact_seen) {
    r->fall_time = s->t_first;
    r->impact_speed = v3_norm(s->v_impact);
    r->tilt_at_impact = s->tilt_impact / DR_DEG;
    r->orientation_at_impact = r->tilt_at_impact < sp->metrics_upright_tilt    ? DR_ORIENT_UPRIGHT
                               : r->tilt_at_impact > sp->metrics_inverted_tilt ? DR_ORIENT_INVERTED
                                                                               : DR_ORIENT_SIDE;
  } else {
    r->final_tilt = s->tilt / DR_DEG; /* vacuum: the run ends at sim.duration, not at contact */
  }
  r->loads_arms_damaged = 0;
  r->sim_time = s->t;
  r->steps = (int)s->nstep;
  r->fine_steps = 0;
  r->warn_nan = s->status == DR_STATUS_NAN;
}

void dr_reduced_view(const dr_model *m, const dr_reduced_state *s, dr_state *v) {
  double q[4], R[9], zmin = INFINITY;
  quat_from_euler(q, s->ang[0], s->ang[1], s->ang[2]);
  quat_to_m3(R, q);
  for (int k = 0; k < m->n_parts; k++) {
    double c[3], cw[3];
    dr_model_part_position(m, k, s->xs[0], s->xs[1], c);
    m3_apply(cw, R, c);
    double z = dr_part_lowest_z(&m->parts[k], R, cw);
    if (z < zmin) zmin = z;
  }
  double ob[3] = {s->vel[0] * s->t, s->vel[1] * s->t, s->z - zmin}; /* no horizontal force */
  double w_world[3];
  m3_apply(w_world, R, s->rate);
  for (int b = 0; b < DR_NBODY; b++) {
    double c[3], cw[3];
    v3_copy(c, m->body[b].com);
    if (b >= DR_BODY_CARRIAGE_X) c[0] += s->xs[0];
    if (b >= DR_BODY_CARRIAGE_Y) c[1] += s->xs[1];
    m3_apply(cw, R, c);
    v3_add(v->pos[b], ob, cw);
    memcpy(v->quat[b], q, sizeof q);
    v3_copy(v->vel[b], s->vel);
    v3_copy(v->omega[b], w_world);
  }
  memcpy(v->R, R, sizeof R);
  double com[3], I[9], cw[3];
  dr_model_inertia_at(m, s->xs[0], s->xs[1], com, I);
  m3_apply(cw, R, com);
  v3_add(v->com, ob, cw);
  v3_copy(v->com_vel, s->vel);
  m3_roll_pitch(R, &v->roll, &v->pitch); /* yaw: dr_state_yaw, from R */
  v->tilt = s->tilt;
  v->t = s->t;
  v->nstep = v->nsub = s->nstep;
  v->stage_pos[0] = s->xs[0];
  v->stage_pos[1] = s->xs[1];
  v->stage_target[0] = s->target[0];
  v->stage_target[1] = s->target[1];
  v->ground_z = m->spec.ground_enabled ? 0.0 : -INFINITY;
  v->device = s->device;
  v->contact_seen = s->contact_seen;
  v->t_first = s->t_first;
  v->first_class = DR_NCLASS;
  v->max_tilt = s->max_tilt;
  v->done = s->done;
  v->status = s->status;
}

int dr_paper_reduced_run(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r, const dr_observer *obs,
                         char *err, size_t errlen) {
  dr_reduced_state s;
  if (dr_reduced_init(m, &s, seed, index, err, errlen) != 0) return -1;
  dr_state *view = NULL;
  if (obs && obs->on_step) {
    if (!(view = calloc(1, sizeof *view))) {
      snprintf(err, errlen, "out of memory");
      return -1;
    }
    dr_reduced_view(m, &s, view);
    obs->on_step(obs->user, m, view);
  }
  while (!dr_reduced_step(m, &s))
    if (view) {
      dr_reduced_view(m, &s, view);
      obs->on_step(obs->user, m, view);
    }
  if (view) {
    dr_reduced_view(m, &s, view);
    obs->on_step(obs->user, m, view);
  }
  free(view);
  dr_reduced_collect(m, &s, r);
  return 0;
}
