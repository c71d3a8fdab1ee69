/* series.c: sampling the telemetry channels of a running trial. */
#include "series.h"

#include <math.h>
#include <stdlib.h>

#include "mathx.h"

const char *const dr_series_names[DR_SERIES_NCHAN] = {
    "t", "height", "roll", "pitch", "yaw", "tilt", "p", "q", "r",
    "stage_x", "stage_y", "stage_cmd_x", "stage_cmd_y", "vz", "energy"};
const char *const dr_series_units[DR_SERIES_NCHAN] = {
    "s", "m", "deg", "deg", "deg", "deg", "deg/s", "deg/s", "deg/s", "m", "m", "m", "m", "m/s", "J"};

void dr_series_init(dr_series *s) {
  s->n = s->cap = 0;
  s->data = NULL;
  s->next_t = 0;
}

void dr_series_free(dr_series *s) {
  free(s->data);
  dr_series_init(s);
}

static void on_step(void *user, const dr_model *m, const dr_state *st) {
  dr_series *s = user;
  /* sample when a sample time has been reached, and always the final state */
  if (st->t + 1e-9 < s->next_t && !st->done) return;
  if (st->done && s->n > 0 && s->data[(size_t)(s->n - 1) * DR_SERIES_NCHAN] == st->t) return;
  if (s->n == s->cap) {
    int cap = s->cap ? 2 * s->cap : 256;
    double *d = realloc(s->data, (size_t)cap * DR_SERIES_NCHAN * sizeof *d);
    if (!d) return;
    s->data = d;
    s->cap = cap;
  }
  double *row = &s->data[(size_t)s->n * DR_SERIES_NCHAN];
  double wb[3];
  m3_apply_t(wb, st->R, st->omega[0]); /* body rates */
  row[0] = st->t;
  row[1] = m->spec.ground_enabled ? dr_state_clearance(m, st) : st->com[2];
  row[2] = st->roll / DR_DEG;
  row[3] = st->pitch / DR_DEG;
  row[4] = dr_state_yaw(st) / DR_DEG;
  row[5] = st->tilt / DR_DEG;
  row[6] = wb[0] / DR_DEG;
  row[7] = wb[1] / DR_DEG;
  row[8] = wb[2] / DR_DEG;
  row[9] = st->stage_pos[0];
  row[10] = st->stage_pos[1];
  row[11] = st->stage_target[0];
  row[12] = st->stage_target[1];
  row[13] = st->com_vel[2];
  row[14] = dr_state_energy(m, st);
  s->n++;
  while (s->next_t <= st->t + 1e-9) s->next_t += 1.0 / m->spec.telemetry_rate;
}

dr_observer dr_series_observer(dr_series *s) {
  dr_observer o = {s, on_step, NULL};
  return o;
}

dr_rc dr_series_write_csv(const dr_series *s, FILE *f) {
  for (int c = 0; c < DR_SERIES_NCHAN; c++)
    fprintf(f, "%s%s_%s", c ? "," : "", dr_series_names[c], dr_series_units[c]);
  fputc('\n', f);
  for (int i = 0; i < s->n; i++) {
    for (int c = 0; c < DR_SERIES_NCHAN; c++) fprintf(f, "%s%.9g", c ? "," : "", s->data[(size_t)i * DR_SERIES_NCHAN + c]);
    fputc('\n', f);
  }
  return ferror(f) ? DR_FAIL : DR_OK;
}

void dr_contact_log_init(dr_contact_log *c) {
  c->n = c->cap = 0;
  c->data = NULL;
}

void dr_contact_log_free(dr_contact_log *c) {
  free(c->data);
  dr_contact_log_init(c);
}

void dr_contact_log_substep(dr_contact_log *c, const dr_state *s, double h) {
  if (s->step_J[DR_NCLASS][2] == 0 && !s->in_contact) return;
  if (c->n == c->cap) {
    int cap = c->cap ? 2 * c->cap : 1024;
    double *d = realloc(c->data, (size_t)cap * DR_CONTACT_LOG_NCOL * sizeof *d);
    if (!d) return;
    c->data = d;
    c->cap = cap;
  }
  double *row = &c->data[(size_t)c->n++ * DR_CONTACT_LOG_NCOL];
  row[0] = s->t;
  row[1] = h;
  for (int i = 0; i < 3; i++) row[2 + i] = s->step_J[DR_NCLASS][i] / h;
  for (int k = 0; k < DR_NCLASS; k++) row[5 + k] = v3_norm(s->step_J[k]) / h;
}

dr_rc dr_contact_log_write_csv(const dr_contact_log *c, FILE *f) {
  fprintf(f, "t_s,h_s,fx_N,fy_N,fz_N");
  for (int k = 0; k < DR_NCLASS; k++) fprintf(f, ",%s_N", dr_class_names[k]);
  fputc('\n', f);
  for (int i = 0; i < c->n; i++) {
    const double *row = &c->data[(size_t)i * DR_CONTACT_LOG_NCOL];
    for (int k = 0; k < DR_CONTACT_LOG_NCOL; k++) fprintf(f, "%s%.9g", k ? "," : "", row[k]);
    fputc('\n', f);
  }
  return ferror(f) ? DR_FAIL : DR_OK;
}
