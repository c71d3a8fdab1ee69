/* spec.c: defaults, key table, value parsing, validation, dump and comparison of dr_spec,
 * all generated from DR_SPEC_FIELDS. */
#include "spec.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dr_assert.h"
#include "json.h"
#include "mathx.h"

dr_spec dr_default_spec(void) {
  dr_spec s;
  memset(&s, 0, sizeof s);
#define DEF_F(n, k, d, lo, hi, u, doc) s.n = (d);
#define DEF_I(n, k, d, lo, hi, u, doc) s.n = (d);
#define DEF_B(n, k, d, doc) s.n = (d);
#define DEF_E(n, k, d, ch, doc) s.n = (d);
#define DEF_V(n, k, d0, d1, d2, lo, hi, u, doc) s.n[0] = (d0); s.n[1] = (d1); s.n[2] = (d2);
  DR_SPEC_FIELDS(DEF_F, DEF_I, DEF_B, DEF_E, DEF_V)
  return s;
}

#define KEY_F(n, k, d, lo, hi, u, doc) {k, DR_KIND_F, offsetof(dr_spec, n), lo, hi, NULL, u, doc, 0},
#define KEY_I(n, k, d, lo, hi, u, doc) {k, DR_KIND_I, offsetof(dr_spec, n), lo, hi, NULL, u, doc, 0},
#define KEY_B(n, k, d, doc) {k, DR_KIND_B, offsetof(dr_spec, n), 0, 1, NULL, "-", doc, 0},
#define KEY_E(n, k, d, ch, doc) {k, DR_KIND_E, offsetof(dr_spec, n), 0, 0, ch, "-", doc, 0},
#define KEY_V(n, k, d0, d1, d2, lo, hi, u, doc) {k, DR_KIND_V, offsetof(dr_spec, n), lo, hi, NULL, u, doc, 0},
#define KEY_S(n, k, path, doc) {k, DR_KIND_S, offsetof(dr_spec, n), 0, 0, NULL, "-", doc, path},
static const dr_spec_key dr_keys[] = {DR_SPEC_FIELDS(KEY_F, KEY_I, KEY_B, KEY_E, KEY_V) DR_SPEC_TEXTS(KEY_S)};
#define DR_NKEYS ((int)(sizeof dr_keys / sizeof dr_keys[0]))

const dr_spec_key *dr_spec_keys(int *n) {
  *n = DR_NKEYS;
  return dr_keys;
}

const dr_spec_key *dr_spec_find(const char *key) {
  for (int i = 0; i < DR_NKEYS; i++)
    if (strcmp(dr_keys[i].key, key) == 0) return &dr_keys[i];
  return NULL;
}

const dr_spec_key *dr_spec_find_n(const char *key, size_t n) {
  for (int i = 0; i < DR_NKEYS; i++)
    if (strlen(dr_keys[i].key) == n && strncmp(dr_keys[i].key, key, n) == 0) return &dr_keys[i];
  return NULL;
}

#define UNIT_ROW(u, si, f, g) {u, si, f, g},
static const dr_spec_unit dr_units[] = {DR_SPEC_UNITS(UNIT_ROW)};
#define DR_NUNITS ((int)(sizeof dr_units / sizeof dr_units[0]))

const dr_spec_unit *dr_spec_unit_find(const char *unit) {
  for (int i = 0; unit && i < DR_NUNITS; i++)
    if (strcmp(dr_units[i].unit, unit) == 0) return &dr_units[i];
  return NULL;
}

/* v (in unit) in SI; x 1.0 is exact, so SI keys are copied bit for bit */
static double si_value(const dr_spec *s, const char *unit, double v) {
  const dr_spec_unit *u = dr_spec_unit_find(unit);
  DR_ASSERT(u && "unit string missing from DR_SPEC_UNITS");
  return u->per_gravity ? v * s->sim_gravity : v * u->factor;
}

/* an I field's unit must need no conversion (it stays an int) */
static int si_int(const char *unit, int v) {
  const dr_spec_unit *u = dr_spec_unit_find(unit);
  DR_ASSERT(u && u->factor == 1.0 && !u->per_gravity);
  return v;
}

void dr_spec_to_si(const dr_spec *s, dr_spec_si *si) {
  DR_ASSERT(s && si);
  memset(si, 0, sizeof *si);
#define SI_F(n, k, d, lo, hi, u, doc) si->n = si_value(s, u, s->n);
#define SI_I(n, k, d, lo, hi, u, doc) si->n = si_int(u, s->n);
#define SI_B(n, k, d, doc) si->n = s->n;
#define SI_E(n, k, d, ch, doc) si->n = s->n;
#define SI_V(n, k, d0, d1, d2, lo, hi, u, doc) \
  for (int i = 0; i < 3; i++) si->n[i] = si_value(s, u, s->n[i]);
  DR_SPEC_FIELDS(SI_F, SI_I, SI_B, SI_E, SI_V)
#define SI_S(n, k, path, doc) memcpy(si->n, s->n, sizeof si->n);
  DR_SPEC_TEXTS(SI_S)
#undef SI_S
#undef SI_F
#undef SI_I
#undef SI_B
#undef SI_E
#undef SI_V
}

static double *fptr(dr_spec *s, const dr_spec_key *k) { return (double *)((char *)s + k->offset); }
static int *iptr(dr_spec *s, const dr_spec_key *k) { return (int *)((char *)s + k->offset); }

static int parse_double(const char *text, double *out) {
  char *end;
  errno = 0;
  double v = strtod(text, &end);
  if (end == text) return -1; /* nothing read: "" and a blank " " alike (not 0) */
  while (*end == ' ' || *end == '\t') end++;
  if (*end != '\0' || errno == ERANGE || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

static int choice_index(const char *choices, const char *text) {
  int idx = 0;
  size_t len = strlen(text);
  for (const char *p = choices; *p; idx++) {
    const char *bar = strchr(p, '|');
    size_t n = bar ? (size_t)(bar - p) : strlen(p);
    if (n == len && strncmp(p, text, n) == 0) return idx;
    if (!bar) break;
    p = bar + 1;
  }
  return -1;
}

const char *dr_spec_choice_name(const dr_spec_key *k, int value, char *buf, size_t buflen) {
  const char *p = k->choices;
  for (int idx = 0; p && *p; idx++) {
    const char *bar = strchr(p, '|');
    size_t n = bar ? (size_t)(bar - p) : strlen(p);
    if (idx == value) {
      if (n >= buflen) n = buflen - 1;
      memcpy(buf, p, n);
      buf[n] = '\0';
      return buf;
    }
    if (!bar) break;
    p = bar + 1;
  }
  snprintf(buf, buflen, "?");
  return buf;
}

static dr_rc range_error(const dr_spec_key *k, const char *text, const char *source, char *err,
                         size_t errlen) {
  snprintf(err, errlen, "%s: key '%s': value '%s' is out of range [%g, %g] %s", source, k->key,
           text, k->lo, k->hi, k->unit);
  return DR_BAD_INPUT;
}

dr_rc dr_spec_set_component(dr_spec *s, const dr_spec_key *k, int comp, const char *text,
                            const char *source, char *err, size_t errlen) {
  double v;
  switch (k->kind) {
    case DR_KIND_F:
    case DR_KIND_V:
      if (parse_double(text, &v) != 0) {
        snprintf(err, errlen, "%s: key '%s': value '%s' is not a number%s%s%s", source, k->key, text,
                 strcmp(k->unit, "-") ? " (in " : "", strcmp(k->unit, "-") ? k->unit : "", strcmp(k->unit, "-") ? ")" : "");
        return DR_BAD_INPUT;
      }
      if (v < k->lo || v > k->hi) return range_error(k, text, source, err, errlen);
      fptr(s, k)[k->kind == DR_KIND_V ? comp : 0] = v;
      return DR_OK;
    case DR_KIND_I: {
      char *end;
      errno = 0;
      long n = strtol(text, &end, 10);
      if (end == text || *end != '\0' || errno == ERANGE) {
        snprintf(err, errlen, "%s: key '%s': value '%s' is not an integer", source, k->key, text);
        return DR_BAD_INPUT;
      }
      if (n < k->lo || n > k->hi) return range_error(k, text, source, err, errlen);
      *iptr(s, k) = (int)n;
      return DR_OK;
    }
    case DR_KIND_B:
      if (!strcmp(text, "true") || !strcmp(text, "on") || !strcmp(text, "yes") || !strcmp(text, "1"))
        *iptr(s, k) = 1;
      else if (!strcmp(text, "false") || !strcmp(text, "off") || !strcmp(text, "no") ||
               !strcmp(text, "0"))
        *iptr(s, k) = 0;
      else {
        snprintf(err, errlen, "%s: key '%s': value '%s' is not a boolean (true or false)", source,
                 k->key, text);
        return DR_BAD_INPUT;
      }
      return DR_OK;
    case DR_KIND_S: {
      /* stored between double quotes by dr_spec_dump: no quote, backslash or control byte */
      size_t n = strlen(text);
      for (size_t i = 0; i < n; i++)
        if (text[i] == '"' || text[i] == '\\' || (unsigned char)text[i] < 0x20) {
          snprintf(err, errlen, "%s: key '%s': value '%s' holds a quote, backslash or control character", source,
                   k->key, text);
          return DR_BAD_INPUT;
        }
      if (n >= DR_SPEC_TEXT_MAX) {
        snprintf(err, errlen, "%s: key '%s': value '%.40s...' is longer than %d bytes", source, k->key, text,
                 DR_SPEC_TEXT_MAX - 1);
        return DR_BAD_INPUT;
      }
      memcpy((char *)s + k->offset, text, n + 1);
      return DR_OK;
    }
    case DR_KIND_E: {
      int idx = choice_index(k->choices, text);
      if (idx < 0) {
        snprintf(err, errlen, "%s: key '%s': value '%s' is not one of %s", source, k->key, text,
                 k->choices);
        return DR_BAD_INPUT;
      }
      *iptr(s, k) = idx;
      return DR_OK;
    }
  }
  return DR_BAD_INPUT;
}

/* vectors from text take "[a, b, c]" or "a,b,c" */
dr_rc dr_spec_set(dr_spec *s, const dr_spec_key *k, const char *text, const char *source, char *err,
                  size_t errlen) {
  if (k->kind != DR_KIND_V) return dr_spec_set_component(s, k, 0, text, source, err, errlen);
  char buf[256];
  snprintf(buf, sizeof buf, "%s", text);
  char *p = buf;
  if (*p == '[') p++;
  char *close = strrchr(p, ']');
  if (close) *close = '\0';
  int comp = 0;
  if (strlen(text) >= sizeof buf) comp = -1; /* too long to be three numbers */
  for (char *tok = comp < 0 ? NULL : strtok(p, ","); tok; tok = strtok(NULL, ",")) {
    while (*tok == ' ') tok++;
    if (comp >= 3) { /* [1, 2, 3, 4]: not a 3-vector */
      comp = 4;
      break;
    }
    dr_rc rc = dr_spec_set_component(s, k, comp, tok, source, err, errlen);
    if (rc) return rc;
    comp++;
  }
  if (comp != 3) {
    snprintf(err, errlen, "%s: key '%s': value '%s' is not a 3-vector [x, y, z]", source, k->key,
             text);
    return DR_BAD_INPUT;
  }
  return DR_OK;
}

double dr_spec_get(const dr_spec *s, const dr_spec_key *k, int comp) {
  const char *base = (const char *)s + k->offset;
  switch (k->kind) {
    case DR_KIND_F: return *(const double *)base;
    case DR_KIND_V: return ((const double *)base)[comp];
    case DR_KIND_S: return 0.0; /* text: not a number (dispersions refuse it) */
    default: return *(const int *)base;
  }
}

void dr_spec_put(dr_spec *s, const dr_spec_key *k, int comp, double v) {
  switch (k->kind) {
    case DR_KIND_F: *fptr(s, k) = v; break;
    case DR_KIND_V: fptr(s, k)[comp] = v; break;
    case DR_KIND_S: break;
    default: *iptr(s, k) = (int)lround(v); break;
  }
}

double dr_spec_imu_in_flight(double latency, double rate) { return floor(latency * rate + 1e-9) + 2.0; }

dr_rc dr_spec_check_imu(const dr_spec *s, char *err, size_t errlen) {
  DR_ASSERT(s);
  if (dr_spec_imu_in_flight(s->imu_latency, s->imu_rate) > DR_IMU_BUF) {
    if (err && errlen)
      snprintf(err, errlen, "imu.latency x imu.rate = %g samples in flight, at most %d", s->imu_latency * s->imu_rate,
               DR_IMU_BUF - 2);
    return DR_BAD_INPUT;
  }
  return DR_OK;
}

dr_rc dr_spec_validate(const dr_spec *s, const char *source, char *err, size_t errlen) {
  /* a dispersed value is checked against the same ranges as a typed one */
  char text[64];
  for (int i = 0; i < DR_NKEYS; i++) {
    const dr_spec_key *k = &dr_keys[i];
    int ncomp = k->kind == DR_KIND_V ? 3 : 1;
    for (int c = 0; c < ncomp; c++) {
      double v = dr_spec_get(s, k, c);
      if (k->kind == DR_KIND_F || k->kind == DR_KIND_V || k->kind == DR_KIND_I) {
        if (!(v >= k->lo && v <= k->hi)) {
          snprintf(text, sizeof text, "%.9g", v);
          return range_error(k, text, source, err, errlen);
        }
      }
    }
  }
  if (fabs(s->stage_offset_x) > s->stage_travel + 1e-12 ||
      fabs(s->stage_offset_y) > s->stage_travel + 1e-12) {
    const char *key = fabs(s->stage_offset_x) > s->stage_travel ? "stage.offset_x" : "stage.offset_y";
    double v = fabs(s->stage_offset_x) > s->stage_travel ? s->stage_offset_x : s->stage_offset_y;
    snprintf(err, errlen, "%s: key '%s': value '%g' m is beyond the stage travel (stage.travel = %g m)",
             source, key, v, s->stage_travel);
    return DR_BAD_INPUT;
  }
  if (s->model == DR_MODEL_PAPER_REDUCED && s->flight_enabled) { /* src/paper_reduced.h: rotors off */
    snprintf(err, errlen, "%s: key 'model': value 'paper_reduced' has no rotors (eqs. 15-16 with tau_rot = 0); set flight.enabled = false", source);
    return DR_BAD_INPUT;
  }
  /* the peak-force window slides over the sub-steps (src/loads.h), so it need not be a multiple of
     sim.dt; it must hold at least one sub-step */
  if (s->loads_force_window < s->sim_dt / s->sim_contact_substeps) {
    snprintf(err, errlen, "%s: key 'loads.force_window': value '%g' s is shorter than one sub-step (sim.dt / sim.contact_substeps = %g s)",
             source, s->loads_force_window, s->sim_dt / s->sim_contact_substeps);
    return DR_BAD_INPUT;
  }
  if (s->rig_gear_spread + s->rig_gear_radius <= 0.0) {
    snprintf(err, errlen, "%s: key 'rig.gear_spread': value '%g' invalid", source, s->rig_gear_spread);
    return DR_BAD_INPUT;
  }
  if (dr_spec_check_imu(s, err, errlen) != DR_OK) {
    char inner[512];
    snprintf(inner, sizeof inner, "%s", err);
    snprintf(err, errlen, "%s: %s", source, inner);
    return DR_BAD_INPUT;
  }
  if (s->controller_latch_out < s->controller_latch_in) {
    snprintf(err, errlen, "%s: key 'controller.latch_out': value '%g' deg is below controller.latch_in = %g deg",
             source, s->controller_latch_out, s->controller_latch_in);
    return DR_BAD_INPUT;
  }
  if (!(s->metrics_upright_tilt < s->metrics_inverted_tilt)) {
    snprintf(err, errlen, "%s: key 'metrics.upright_tilt': value '%g' deg is not below metrics.inverted_tilt = %g deg",
             source, s->metrics_upright_tilt, s->metrics_inverted_tilt);
    return DR_BAD_INPUT;
  }
  if (s->loads_force_window > s->loads_impact_window) {
    snprintf(err, errlen, "%s: key 'loads.force_window': value '%g' s is longer than loads.impact_window = %g s",
             source, s->loads_force_window, s->loads_impact_window);
    return DR_BAD_INPUT;
  }
  if (!(0.5 * s->rig_gear_length - s->rig_gear_radius > 0)) { /* a leg is a capsule: its length holds both caps */
    snprintf(err, errlen, "%s: key 'rig.gear_length': value '%g' m is not longer than the leg's diameter "
             "(2 x rig.gear_radius = %g m)", source, s->rig_gear_length, 2 * s->rig_gear_radius);
    return DR_BAD_INPUT;
  }
  /* the rotor drag -k w v (src/rotor.h) is applied as an explicit force once a step: on the lightest end
     of the vehicle it may carry (a motor and a third of its arm) it damps at up to k w_max / m; an
     explicit damping step is stable only below 2 / dt (issue 32: in-range values blew up to NaN) */
  double m_end = s->rig_motor_mass + s->rig_arm_mass / 3.0, rot_rate = s->flight_rotor_drag * s->rotor_w_max / m_end;
  if (s->flight_enabled && rot_rate * s->sim_dt > 2.0) {
    snprintf(err, errlen, "%s: key 'flight.rotor_drag': value '%g' N s^2/m is too large for sim.dt = %g s: applied once a "
             "step, the rotor drag damps a rotor's end of the vehicle (rig.motor_mass + rig.arm_mass / 3 = %g kg) at up "
             "to k x rotor.w_max / m = %g 1/s, above 2 / sim.dt = %g 1/s (it would oscillate and blow up); lower "
             "flight.rotor_drag, sim.dt or rotor.w_max", source, s->flight_rotor_drag, s->sim_dt, m_end, rot_rate,
             2.0 / s->sim_dt);
    return DR_BAD_INPUT;
  }
  if (s->rig_arm_root >= s->rig_arm_length) {
    snprintf(err, errlen, "%s: key 'rig.arm_root': value '%g' m is not inside the arm (rig.arm_length = %g m)",
             source, s->rig_arm_root, s->rig_arm_length);
    return DR_BAD_INPUT;
  }
  return DR_OK;
}

int dr_spec_equal(const dr_spec *a, const dr_spec *b, const char **first_diff_key) {
  for (int i = 0; i < DR_NKEYS; i++) {
    const dr_spec_key *k = &dr_keys[i];
    int ncomp = k->kind == DR_KIND_V ? 3 : 1;
    if (k->kind == DR_KIND_S && strcmp((const char *)a + k->offset, (const char *)b + k->offset)) {
      if (first_diff_key) *first_diff_key = k->key;
      return 0;
    }
    for (int c = 0; c < ncomp; c++)
      if (dr_spec_get(a, k, c) != dr_spec_get(b, k, c)) {
        if (first_diff_key) *first_diff_key = k->key;
        return 0;
      }
  }
  return 1;
}

/* the shortest decimal that reads back to the same double (0.6, not 0.59999999999999998;
 * 30, not 3e+01): src/json.h */
static const char *fmt_shortest(char *buf, size_t len, double v) { return dr_fmt_double(buf, len, v); }

void dr_spec_dump(const dr_spec *s, FILE *f) {
  char buf[64], v[3][32];
  for (int i = 0; i < DR_NKEYS; i++) {
    const dr_spec_key *k = &dr_keys[i];
    switch (k->kind) {
      case DR_KIND_F: fprintf(f, "%s: %s", k->key, fmt_shortest(v[0], sizeof v[0], dr_spec_get(s, k, 0))); break;
      case DR_KIND_I: fprintf(f, "%s: %d", k->key, (int)dr_spec_get(s, k, 0)); break;
      case DR_KIND_B: fprintf(f, "%s: %s", k->key, dr_spec_get(s, k, 0) != 0 ? "true" : "false"); break;
      case DR_KIND_E:
        fprintf(f, "%s: %s", k->key, dr_spec_choice_name(k, (int)dr_spec_get(s, k, 0), buf, sizeof buf));
        break;
      case DR_KIND_S: fprintf(f, "%s: \"%s\"", k->key, (const char *)s + k->offset); break;
      case DR_KIND_V:
        fprintf(f, "%s: [%s, %s, %s]", k->key, fmt_shortest(v[0], sizeof v[0], dr_spec_get(s, k, 0)),
                fmt_shortest(v[1], sizeof v[1], dr_spec_get(s, k, 1)), fmt_shortest(v[2], sizeof v[2], dr_spec_get(s, k, 2)));
        break;
    }
    fprintf(f, "  # %s; %s\n", k->unit, k->doc);
  }
}

int dr_edit_distance(const char *a, const char *b) {
  size_t n = strlen(a), m = strlen(b);
  if (n > 63 || m > 63) return 1000;
  int d[64][64];
  for (size_t i = 0; i <= n; i++) d[i][0] = (int)i;
  for (size_t j = 0; j <= m; j++) d[0][j] = (int)j;
  for (size_t i = 1; i <= n; i++)
    for (size_t j = 1; j <= m; j++) {
      int sub = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
      int del = d[i - 1][j] + 1, ins = d[i][j - 1] + 1;
      int best = sub < del ? sub : del;
      d[i][j] = best < ins ? best : ins;
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && d[i - 2][j - 2] + 1 < d[i][j])
        d[i][j] = d[i - 2][j - 2] + 1; /* "heigth" */
    }
  return d[n][m];
}

const char *dr_spec_nearest_key(const char *key) {
  int n, best = 1000;
  const dr_spec_key *k = dr_spec_keys(&n), *hit = NULL;
  for (int i = 0; i < n; i++) {
    int d = dr_edit_distance(key, k[i].key);
    if (d < best) {
      best = d;
      hit = &k[i];
    }
  }
  int lim = (int)strlen(key) / 4;
  lim = lim < 1 ? 1 : lim > 3 ? 3 : lim;
  return hit && best <= lim ? hit->key : NULL;
}

dr_rc dr_spec_check_runnable(const dr_spec *s, const char *source, char *err, size_t errlen) {
  /* the stage's bodies hang in a chain of sliders: frame - x carriage - y carriage with the battery.
     The sequential-impulse solver that keeps the sliders together converges badly when linked bodies
     differ in mass by more than ~100 times (issue 32: a 0.1 g carriage under a 0.2 kg battery blew up
     to NaN while every value was in its range) */
  double m_frame = s->rig_hub_mass + 4.0 * (s->rig_arm_mass + s->rig_motor_mass + s->rig_gear_mass) + s->rig_stage_mass;
  double m_x = s->rig_carriage_mass, m_y = s->rig_carriage_mass + s->battery_mass;
  double r_fx = fmax(m_frame, m_x) / fmin(m_frame, m_x), r_xy = fmax(m_x, m_y) / fmin(m_x, m_y);
  if (r_fx > DR_STAGE_MASS_RATIO || r_xy > DR_STAGE_MASS_RATIO) {
    int fx = r_fx > DR_STAGE_MASS_RATIO;
    snprintf(err, errlen, "%s: key 'rig.carriage_mass': value '%g' kg makes the %s %.0f times %s the %s (%g kg against "
             "%g kg; at most %g): the slider solver of the stage does not converge for such mass ratios (a trial "
             "blows up to NaN); change rig.carriage_mass, %s", source, s->rig_carriage_mass, fx ? "frame" : "y carriage with the battery",
             fx ? r_fx : r_xy, (fx ? m_frame > m_x : m_y > m_x) ? "heavier than" : "lighter than",
             fx ? "x carriage" : "x carriage", fx ? m_frame : m_y, m_x, (double)DR_STAGE_MASS_RATIO,
             fx ? "or the frame's masses (rig.hub_mass, rig.arm_mass, rig.motor_mass, rig.gear_mass)" : "or battery.mass");
    return DR_BAD_INPUT;
  }
  return DR_OK;
}
