/* flight.c: cascaded attitude PID, altitude hold, mixer and failure scenario. */
#include "flight.h"

#include <math.h>
#include <string.h>

#include "aero.h"
#include "mathx.h"
#include "result.h"
#include "sim.h"

double dr_failure_scale(const dr_spec_si *si, int motor, double t) {
  if (!si->flight_enabled) return 0.0;
  if (si->failure_mode == DR_FAILURE_NONE || t < si->failure_time) return 1.0;
  switch (si->failure_mode) {
  case DR_FAILURE_ALL_CUT: return 0.0;
  case DR_FAILURE_MOTOR_OUT: return (si->failure_motors >> motor) & 1 ? 0.0 : 1.0;
  case DR_FAILURE_FADE: {
    double s = 1.0 - (t - si->failure_time) / si->failure_fade_time;
    return s > 0 ? s : 0.0;
  }
  default: return 1.0;
  }
}

void dr_flight_init(dr_flight *f, const dr_spec_si *si, const dr_rotor_def *rd, double z_ref, double weight) {
  memset(f, 0, sizeof *f);
  f->z_ref = z_ref;
  for (int i = 0; i < DR_NROTOR; i++) {
    f->w[i] = si->flight_enabled ? dr_rotor_speed_for(rd, weight / DR_NROTOR, rd->w_max) : 0.0;
    f->T[i] = dr_rotor_thrust(rd, f->w[i]);
    f->Q[i] = dr_rotor_sigma(i) * dr_rotor_torque(rd, f->w[i]);
    if (dr_failure_scale(si, i, 0.0) > 0) f->alive |= 1u << i;
  }
}

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

void dr_flight_command(dr_flight *f, const dr_spec_si *si, const double I[3], double mass, double g,
                       const dr_flight_input *in, double h, double u[4]) {
  double max_rate = si->flight_max_rate;
  double sp_rate[3] = {clampd(-si->flight_angle_kp * in->roll, -max_rate, max_rate),
                       clampd(-si->flight_angle_kp * in->pitch, -max_rate, max_rate), 0.0};
  double alpha[3];
  for (int a = 0; a < 3; a++) {
    double e = sp_rate[a] - in->rates[a];
    double d = f->started && h > 0 ? (in->rates[a] - f->prev_rate[a]) / h : 0.0;
    if (a < 2) {
      f->integ[a] = clampd(f->integ[a] + e * h, -1.0, 1.0);
      alpha[a] = si->flight_rate_kp * e + si->flight_rate_ki * f->integ[a] - si->flight_rate_kd * d;
    } else {
      alpha[a] = si->flight_yaw_kp * e;
    }
    f->prev_rate[a] = in->rates[a];
  }
  f->started = 1;
  double az = si->flight_alt_kp * (f->z_ref - in->z) - si->flight_alt_kd * in->vz;
  u[0] = mass * (g + az) / fmax(in->cos_tilt, 0.5);
  for (int a = 0; a < 3; a++) u[1 + a] = I[a] * alpha[a];
}

void dr_flight_step(dr_flight *f, const dr_spec_si *si, const dr_rotor_def *rd, const double A[16], const double I[3],
                    double mass, double g, double t, const dr_flight_input *in, double h) {
  double scale[DR_NROTOR], Tmax[DR_NROTOR], T[DR_NROTOR], F_now = 0;
  f->alive = f->known_alive = 0;
  for (int i = 0; i < DR_NROTOR; i++) {
    scale[i] = dr_failure_scale(si, i, t);
    Tmax[i] = dr_rotor_thrust(rd, scale[i] * rd->w_max);
    if (scale[i] > 0) f->alive |= 1u << i;
    if (dr_failure_scale(si, i, t - si->flight_detect_delay) > 0) f->known_alive |= 1u << i;
    F_now += f->T[i];
  }
  int nk = 0;
  for (int i = 0; i < DR_NROTOR; i++) nk += (f->known_alive >> i) & 1;
  int drop = si->flight_on_motor_out == DR_MOTOR_OUT_DROP_YAW && nk == 3;
  double u[4];
  dr_flight_command(f, si, I, mass, g, in, h, u);
  if (drop) u[3] = 0.0; /* yaw given up: no objective, no command */
  memcpy(f->u_cmd, u, sizeof u);
  f->joint = in->joint != NULL && f->known_alive != 0;
  if (f->joint) {
    /* the stage takes its WLS share of roll/pitch, the rotors what the stage does not give now */
    double tau_d[2] = {u[1], u[2]};
    dr_alloc_joint(in->joint, tau_d, F_now, in->stage_pos, f->stage_wls, f->tau_rotor);
    dr_alloc_stage_gain(in->joint, F_now, f->stage_b);
    double a = 1.0 - exp(-2.0 * DR_PI * si->controller_out_lpf * h);
    for (int k = 0; k < 2; k++) {
      f->stage_cmd[k] += a * (f->stage_wls[k] - f->stage_cmd[k]);
      f->stage_used[k] = in->stage_pos[k];
    }
    u[1] = f->tau_rotor[0];
    u[2] = f->tau_rotor[1];
  } else {
    f->tau_rotor[0] = u[1];
    f->tau_rotor[1] = u[2];
  }
  if (drop) {
    const double wts[4] = {DR_DROP_YAW_W_F, DR_DROP_YAW_W_TAU, DR_DROP_YAW_W_TAU, 0.0};
    dr_alloc_solve_box(A, f->known_alive, u, wts, Tmax, T);
  } else {
    dr_alloc_solve(A, f->known_alive, u, Tmax, T);
  }
  f->p_shaft = 0;
  for (int i = 0; i < DR_NROTOR; i++) {
    double w_cmd = scale[i] > 0 ? dr_rotor_speed_for(rd, T[i], scale[i] * rd->w_max) : 0.0;
    f->w[i] = dr_rotor_lag(rd, f->w[i], w_cmd, h);
    f->T[i] = dr_rotor_thrust(rd, f->w[i]);
    double q = dr_rotor_torque(rd, f->w[i]);
    f->Q[i] = dr_rotor_sigma(i) * q;
    f->energy += q * f->w[i] * h;
    f->p_shaft += q * f->w[i];
  }
}

void dr_flight_apply(const dr_model *m, dr_state *s, double h) {
  const dr_spec *sp = &m->spec;
  if (!sp->flight_enabled) return;
  dr_flight *f = &s->flight;
  dr_rotor_def rd = dr_rotor_def_from_spec(sp);
  if (!f->ready) {
    double xy[2 * DR_NROTOR];
    for (int i = 0; i < DR_NROTOR; i++)
      for (int a = 0; a < 2; a++) xy[2 * i + a] = m->prop_rel[i][a] + m->body[DR_BODY_FRAME].com[a] - m->com[a];
    double A[16], I[3] = {m->inertia[0], m->inertia[4], m->inertia[8]};
    dr_alloc_matrix(xy, rd.kq / rd.kt, A);
    dr_flight_init(f, &m->si, &rd, s->com[2], m->total_mass * m->g);
    memcpy(f->A, A, sizeof A);
    memcpy(f->I, I, sizeof I);
    f->use_joint = sp->flight_alloc == DR_FLIGHT_ALLOC_JOINT && s->device &&
                   (sp->controller_mode == DR_MODE_ROLL_ONLY || sp->controller_mode == DR_MODE_ROLL_PITCH);
    dr_alloc_joint_def jd = {sp->flight_alloc_weight_thrust,
                             sp->flight_alloc_weight_stage,
                             sp->stage_travel,
                             {m->body[DR_BODY_CARRIAGE_X].mass + m->body[DR_BODY_CARRIAGE_Y].mass,
                              m->body[DR_BODY_CARRIAGE_Y].mass},
                             m->total_mass,
                             {sp->controller_mode == DR_MODE_ROLL_PITCH, 1}};
    f->jd = jd;
    f->t_above = -1;
    f->ready = 1;
  }
  if (s->t >= sp->failure_time - 1e-12 && !s->contact_seen) {
    /* metrics after the failure, on the state the controller sees now */
    if (!f->after) {
      f->after = 1;
      f->e_stage0 = dr_stage_energy(&s->stage);
    }
    if (s->tilt > m->si.flight_recovery_tilt) f->t_above = s->t;
    if (s->tilt > f->max_tilt_after) f->max_tilt_after = s->tilt;
  }
  dr_flight_input in;
  double wb[3];
  m3_apply_t(wb, s->R, s->omega[DR_BODY_FRAME]);
  in.roll = s->roll;
  in.pitch = s->pitch;
  v3_copy(in.rates, wb);
  in.z = s->com[2];
  in.vz = s->com_vel[2];
  in.cos_tilt = s->R[8];
  in.stage_pos[0] = s->stage_pos[0];
  in.stage_pos[1] = s->stage_pos[1];
  in.joint = f->use_joint ? &f->jd : NULL;
  dr_flight_step(f, &m->si, &rd, f->A, f->I, m->total_mass, m->g, s->t, &in, h);
  if (f->after && !s->contact_seen) {
    f->e_rotor_after += f->p_shaft / sp->flight_motor_efficiency * h;
    f->e_stage_after = dr_stage_energy(&s->stage) - f->e_stage0;
    f->t_after += h;
  }
  double wind[3] = {0, 0, 0}, vf[3];
  if (sp->aero_enabled) dr_aero_wind(m, s, wind);
  v3_sub(vf, s->vel[DR_BODY_FRAME], wind);
  double F[3] = {0, 0, 0}, tau[3] = {0, 0, 0};
  const double zb[3] = {s->R[2], s->R[5], s->R[8]}; /* body z in world */
  for (int i = 0; i < DR_NROTOR; i++) {
    double r[3], Fi[3], rxF[3];
    m3_apply(r, s->R, m->prop_rel[i]);
    v3_scale(Fi, zb, f->T[i]);
    v3_cross(rxF, r, Fi);
    v3_add(F, F, Fi);
    v3_add(tau, tau, rxF);
    v3_axpy(tau, f->Q[i], zb);
    if (sp->flight_rotor_drag > 0 && f->w[i] > 0) {
      /* the hub's velocity relative to the air: frame CoM velocity + omega x r */
      double v[3], D[3], rxD[3];
      v3_cross(v, s->omega[DR_BODY_FRAME], r);
      v3_add(v, v, vf);
      dr_rotor_drag(sp->flight_rotor_drag, f->w[i], v, zb, D);
      v3_cross(rxD, r, D);
      v3_add(F, F, D);
      v3_add(tau, tau, rxD);
    }
  }
  dr_state_apply_force(s, DR_BODY_FRAME, F, tau);
}

int dr_flight_stage_target(const dr_model *m, const dr_state *s, double target[2]) {
  if (!m->spec.flight_enabled || !s->flight.joint) return 0;
  target[0] = s->flight.stage_cmd[0];
  target[1] = s->flight.stage_cmd[1];
  return 1;
}

void dr_flight_collect(const dr_model *m, const dr_state *s, dr_result *r) {
  const dr_spec *sp = &m->spec;
  const dr_flight *f = &s->flight;
  if (!sp->flight_enabled || !f->after) return; /* fields stay NaN */
  double tilt_end = s->contact_seen ? s->tilt_impact : s->tilt;
  if (tilt_end > m->si.flight_recovery_tilt) r->flight_recovery_time = NAN; /* not recovered */
  else r->flight_recovery_time = f->t_above < 0 ? 0.0 : f->t_above - sp->failure_time;
  r->flight_max_tilt_after_failure = f->max_tilt_after / DR_DEG;
  r->flight_rotor_energy = f->e_rotor_after;
  r->flight_stage_energy = f->e_stage_after;
  r->flight_time_after_failure = f->t_after;
}
