/* trial.c: run one drop and turn the final state into a dr_result. */
#include "trial.h"

#include <math.h>
#include <string.h>

#include "mathx.h"
#include "paper_reduced.h"

static int orientation_class(const dr_spec *sp, double tilt_deg) {
  if (tilt_deg < sp->metrics_upright_tilt) return DR_ORIENT_UPRIGHT;
  if (tilt_deg > sp->metrics_inverted_tilt) return DR_ORIENT_INVERTED;
  return DR_ORIENT_SIDE;
}

void dr_trial_collect(const dr_model *m, const dr_state *s, dr_result *r) {
  const dr_spec *sp = &m->spec;
  dr_result_init(r);
  r->status = s->status;
  r->total_mass = m->total_mass;
  memcpy(r->inertia, m->inertia, sizeof r->inertia);
  memcpy(r->com, m->com, sizeof r->com);
  r->max_tilt = s->max_tilt / DR_DEG;
  r->max_roll = s->max_roll / DR_DEG;
  r->max_pitch = s->max_pitch / DR_DEG;
  /* the attitude after the impact means something only at rest: mid-bounce it is noise */
  r->rested = s->rested;
  r->final_tilt = s->rested || !sp->ground_enabled ? s->tilt / DR_DEG : NAN; /* vacuum: at the end */
  r->final_tilt_end = s->tilt / DR_DEG;
  r->first_contact_part = s->first_class;
  r->retained = s->max_tilt < m->si.metrics_retention_tilt;
  /* settled if the tilt is inside the band at the end of the flight phase */
  double tilt_end = s->contact_seen ? s->tilt_impact : s->tilt;
  r->settling_time = tilt_end <= m->si.metrics_settle_band ? s->last_out_of_band : NAN;
  r->pivot_torque = NAN;
  r->stage_energy = s->stage_energy;
  r->stage_work = s->stage_work;
  r->stage_peak_force = s->stage_peak_force;
  r->stage_max_offset = s->stage_max_offset;
  r->stage_missed_steps = (int)s->stage_missed;
  r->landing_detected = s->landed;
  r->landing_time = s->landed ? s->t_landed : NAN;
  r->stage_lost_steps = (int)s->stage_lost;
  r->aero_cda = s->cda_release;
  dr_flight_collect(m, s, r); /* flight.* fields (src/flight.h) */
  r->orientation_at_impact = DR_ORIENT_NONE;
  if (s->contact_seen) {
    r->fall_time = s->t_first;
    r->impact_speed = v3_norm(s->v_impact);
    r->tilt_at_impact = s->tilt_impact / DR_DEG;
    r->orientation_at_impact = orientation_class(sp, r->tilt_at_impact);
  }
#define DR_CLASS_IMP_(pass, ID, nm, drag, cr, cg, cb, label) &r->loads_##nm##_impulse,
#define DR_CLASS_PK_(pass, ID, nm, drag, cr, cg, cb, label) &r->loads_##nm##_peak_force,
  double *imp[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_IMP_, 0)};
  double *pk[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_PK_, 0)};
#undef DR_CLASS_IMP_
#undef DR_CLASS_PK_
  double sum = 0;
  for (int c = 0; c < DR_NCLASS; c++) {
    *imp[c] = v3_norm(s->J_class[c]);
    *pk[c] = s->peak_force[c];
    sum += *imp[c];
  }
  r->loads_gear_share = sum > 0 ? r->loads_gear_impulse / sum : NAN;
  r->loads_peak_total_force = s->peak_force[DR_NCLASS];
  memcpy(r->loads_total_impulse, s->J_total, sizeof r->loads_total_impulse);
  r->loads_arms_damaged = 0;
  for (int a = 0; a < DR_NARM; a++) {
    r->loads_arm_root_moment_max[a] = s->peak_moment[a];
    if (s->peak_moment[a] > sp->loads_allowable_arm_moment) r->loads_arms_damaged++;
  }
  for (int a = 0; a < DR_NARM; a++) {
    r->loads_gear_leg_impulse[a] = v3_norm(s->J_chan[DR_CH_LEG0 + a]);
    r->loads_gear_leg_peak_force[a] = s->peak_force[DR_CH_LEG0 + a];
    r->loads_per_arm_peak_force[a] = s->peak_force[DR_CH_ARMSET0 + a];
  }
  r->gear_failed = s->gear_failed;
  r->gear_failed_legs = s->gear_broken;
  r->gear_fail_time = s->gear_fail_time;
  r->gear_bottomed = 0;
  for (int a = 0; a < DR_NARM; a++) r->gear_bottomed += (s->gear_bottomed >> a) & 1;
  r->gear_max_stroke = s->gear_max_stroke;
  r->prop_failed = s->prop_failed;
  r->prop_failed_props = s->prop_broken;
  r->prop_fail_time = s->prop_fail_time;
  r->peak_accel_g = sp->sim_gravity > 0 ? s->peak_force[DR_CH_DV_COM] / sp->sim_gravity : NAN;
  r->peak_accel_g_battery = sp->sim_gravity > 0 ? s->peak_force[DR_CH_DV_BATTERY] / sp->sim_gravity : NAN;
  r->compression_time = s->compression_time;
  r->rest_force = s->rested && s->rest_T > 0 ? s->rest_Jz / s->rest_T : NAN;
  /* tipped over: upright at first contact, beyond metrics.upright_tilt at rest (-1: no rest) */
  r->tipped_over = -1;
  if (s->rested && s->contact_seen)
    r->tipped_over = r->orientation_at_impact == DR_ORIENT_UPRIGHT && r->final_tilt > sp->metrics_upright_tilt;
  r->sim_time = s->t;
  r->steps = (int)s->nsub;
  r->fine_steps = (int)s->nfine;
  r->warn_nan = s->warn_nan;
  r->warn_penetration = s->warn_penetration;
  r->warn_contact_overflow = s->warn_contact_overflow;
  r->max_penetration = s->max_penetration;
  r->energy_at_contact = s->contact_seen ? s->energy_contact : NAN;
  r->energy_max_after_contact = s->contact_seen ? s->energy_max_after : NAN;
  r->stage_work_after_contact = s->contact_seen ? s->drive_work_after : NAN;
  r->energy_gain_max = s->contact_seen ? s->energy_gain_max : NAN;
  if (s->status == DR_STATUS_NAN) {
    /* a blown-up state says nothing: every measured value becomes NaN rather than garbage
       (kept: status, the model's mass/inertia/com, step counts and the warning counters) */
    int nf;
    const dr_result_field *f = dr_result_fields(&nf);
    for (int i = 0; i < nf; i++) {
      if (f[i].kind != DR_RES_D && f[i].kind != DR_RES_A) continue;
      if (!strcmp(f[i].path, "total_mass") || !strcmp(f[i].path, "inertia") || !strcmp(f[i].path, "com") ||
          !strcmp(f[i].path, "sim_time"))
        continue;
      for (int c = 0; c < f[i].count; c++) dr_result_set(r, &f[i], c, NAN);
    }
    r->retained = 0;
    r->rested = 0;
    r->tipped_over = -1;
    r->landing_detected = 0;
    r->first_contact_part = DR_NCLASS;
    r->orientation_at_impact = DR_ORIENT_NONE;
  }
}

/* the pivot rig's static torque: hold the hinge still for 0.3 s (warm-started impulses converge) and read its reaction */
static double pivot_static_torque(const dr_model *m, uint64_t seed, uint64_t index, char *err, size_t errlen) {
  dr_state s;
  double tau = NAN;
  if (dr_state_init_ex(m, &s, seed, index, 1, err, errlen) == 0) {
    for (int i = 0; i < 300 && !s.done; i++) dr_step(m, &s);
    tau = s.pivot_torque;
  }
  dr_state_free(&s);
  return tau;
}

dr_rc dr_trial_run(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r,
                   const dr_observer *obs, char *err, size_t errlen) {
  return dr_trial_run_ws(m, seed, index, r, obs, NULL, err, errlen);
}

void dr_workspace_free(dr_workspace *ws) {
  if (ws->phys) dr_phys_destroy(ws->phys);
  ws->phys = NULL;
}

dr_rc dr_trial_run_ws(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r, const dr_observer *obs,
                      dr_workspace *ws, char *err, size_t errlen) {
  /* src/paper_reduced.h; dr_spec_validate refused its bad inputs, so a failure is run time */
  if (m->spec.model == DR_MODEL_PAPER_REDUCED)
    return dr_paper_reduced_run(m, seed, index, r, obs, err, errlen) ? DR_FAIL : DR_OK;
  double static_torque = NAN;
  if (m->spec.fixture_type == DR_FIXTURE_PIVOT_ROLL) static_torque = pivot_static_torque(m, seed, index, err, errlen);
  dr_state s;
  int init = ws && ws->phys ? dr_state_init_reuse(m, &s, seed, index, ws->phys, err, errlen)
                            : dr_state_init(m, &s, seed, index, err, errlen);
  if (ws && !ws->phys && s.phys) { /* the first trial's new world becomes the workspace's */
    ws->phys = s.phys;
    s.phys_borrowed = 1;
  }
  if (init != 0) {
    dr_state_free(&s);
    return DR_FAIL;
  }
  if (obs && obs->on_substep) {
    s.on_substep = obs->on_substep;
    s.substep_user = obs->user;
  }
  if (obs && obs->on_step) obs->on_step(obs->user, m, &s);
  while (!dr_step(m, &s))
    if (obs && obs->on_step) obs->on_step(obs->user, m, &s);
  if (obs && obs->on_step) obs->on_step(obs->user, m, &s);
  dr_trial_collect(m, &s, r);
  r->pivot_torque = static_torque;
  dr_state_free(&s);
  return DR_OK;
}
