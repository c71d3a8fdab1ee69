/* rig.c: parts, masses and inertias of the quadcopter and its CoM-shifting stage. */
#include "rig.h"

#include <stdio.h>
#include <string.h>

#include "aero.h"
#include "mathx.h"
#include "vehicle.h"

#define DR_CLASS_INFO_(pass, ID, nm, drag, r, g, b, label) {#nm, drag, {r, g, b}, label},
const dr_part_class_info dr_part_classes[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_INFO_, 0)};
#undef DR_CLASS_INFO_
#define DR_CLASS_NAME_(pass, ID, nm, drag, r, g, b, label) #nm,
const char *const dr_class_names[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_NAME_, 0)};
#undef DR_CLASS_NAME_

static dr_part *add_part(dr_model *m, const char *name, int cls, int arm, int body, int shape,
                         double hx, double hy, double hz, double x, double y, double z, double yaw,
                         double mass) {
  dr_part *p = &m->parts[m->n_parts++];
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", name);
  p->cls = cls;
  p->arm = arm;
  p->body = body;
  p->shape = shape;
  v3_set(p->half, hx, hy, hz);
  v3_set(p->pos, x, y, z);
  m3_rot_z(p->rot, yaw);
  p->mass = mass;
  return p;
}

void dr_part_inertia_local(const dr_part *p, double I[9]) {
  for (int i = 0; i < 9; i++) I[i] = p->inertia_given ? p->inertia[i] : 0;
  if (p->inertia_given) return;
  double m = p->mass;
  if (p->shape == DR_SHAPE_BOX) {
    double a = 2 * p->half[0], b = 2 * p->half[1], c = 2 * p->half[2];
    I[0] = m * (b * b + c * c) / 12;
    I[4] = m * (a * a + c * c) / 12;
    I[8] = m * (a * a + b * b) / 12;
  } else {
    /* solid cylinder of the part's full length (a capsule's hemispherical caps are
       approximated by extending the cylinder: the legs are light, the error is tiny) */
    double r = p->half[0];
    double h = 2 * p->half[2] + (p->shape == DR_SHAPE_CAPSULE ? 2 * r : 0);
    I[0] = I[4] = m * (3 * r * r + h * h) / 12;
    I[8] = m * r * r / 2;
  }
}

double dr_part_lowest_z(const dr_part *p, const double R[9], const double c[3]) {
  double Rp[9];
  m3_mul(Rp, R, p->rot);
  /* row 2 of Rp: world z of each part axis */
  double ax = fabs(Rp[6]), ay = fabs(Rp[7]), az = fabs(Rp[8]);
  if (p->shape == DR_SHAPE_BOX) return c[2] - (ax * p->half[0] + ay * p->half[1] + az * p->half[2]);
  double r = p->half[0];
  if (p->shape == DR_SHAPE_CAPSULE) return c[2] - az * p->half[2] - r;
  double s = sqrt(fmax(0.0, 1 - az * az)); /* cylinder: rim */
  return c[2] - az * p->half[2] - r * s;
}

void dr_model_part_position(const dr_model *m, int k, double off_x, double off_y, double pos[3]) {
  const dr_part *p = &m->parts[k];
  v3_copy(pos, p->pos);
  /* the x carriage carries the y carriage: both move with x, only the upper one with y */
  if (p->body >= DR_BODY_CARRIAGE_X) pos[0] += off_x;
  if (p->body >= DR_BODY_CARRIAGE_Y) pos[1] += off_y;
}

/* inertia of a set of parts about point o (body axes) */
static void parts_inertia(const dr_model *m, int body_mask, const double o[3], double off_x,
                          double off_y, double I[9]) {
  for (int i = 0; i < 9; i++) I[i] = 0;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    if (!(body_mask & (1 << p->body))) continue;
    double Il[9], R_t[9], tmp[9];
    dr_part_inertia_local(p, Il);
    m3_transpose(R_t, p->rot);
    m3_mul(tmp, p->rot, Il);
    m3_mul(tmp, tmp, R_t);
    double pos[3];
    dr_model_part_position(m, k, off_x, off_y, pos);
    double d[3];
    v3_sub(d, pos, o);
    double d2 = v3_dot(d, d);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) tmp[r * 3 + c] += p->mass * ((r == c ? d2 : 0) - d[r] * d[c]);
    for (int i = 0; i < 9; i++) I[i] += tmp[i];
  }
}

static void parts_com(const dr_model *m, int body_mask, double off_x, double off_y, double com[3],
                      double *mass) {
  double M = 0, s[3] = {0, 0, 0};
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    if (!(body_mask & (1 << p->body))) continue;
    double pos[3];
    dr_model_part_position(m, k, off_x, off_y, pos);
    v3_axpy(s, p->mass, pos);
    M += p->mass;
  }
  v3_scale(com, s, 1.0 / M);
  *mass = M;
}

void dr_model_inertia_at(const dr_model *m, double off_x, double off_y, double com[3], double I[9]) {
  double M;
  parts_com(m, 7, off_x, off_y, com, &M);
  /* each body's own inertia (scaled) plus its mass at its CoM: the parallel-axis theorem */
  for (int i = 0; i < 9; i++) I[i] = 0;
  for (int b = 0; b < DR_NBODY; b++) {
    const dr_body_model *bm = &m->body[b];
    double d[3];
    v3_copy(d, bm->com);
    if (b >= DR_BODY_CARRIAGE_X) d[0] += off_x;
    if (b >= DR_BODY_CARRIAGE_Y) d[1] += off_y;
    v3_sub(d, d, com);
    double d2 = v3_dot(d, d);
    for (int r = 0; r < 3; r++) {
      I[r * 4] += bm->inertia[r];
      for (int c = 0; c < 3; c++) I[r * 3 + c] += bm->mass * ((r == c ? d2 : 0) - d[r] * d[c]);
    }
  }
}

/* the parametric quad of the rig.* keys: frame parts, then carriage_x, carriage_y, battery */
static dr_rc builtin_parts(const dr_spec *spec, dr_model *m, char *err, size_t errlen) {
  const dr_spec *s = spec;
  double hub_hz = 0.5 * s->rig_hub_size[2];
  /* X layout: arm i at 45 + 90 i deg (0 front-left, 1 rear-left, 2 rear-right, 3 front-right) */
  add_part(m, "hub", DR_CLASS_HUB, -1, DR_BODY_FRAME, DR_SHAPE_BOX, 0.5 * s->rig_hub_size[0],
           0.5 * s->rig_hub_size[1], hub_hz, 0, 0, 0, 0, s->rig_hub_mass);
  for (int i = 0; i < DR_NARM; i++) {
    double a = (45.0 + 90.0 * i) * DR_DEG, c = cos(a), sn = sin(a);
    double r0 = s->rig_arm_root, r1 = s->rig_arm_length + s->rig_motor_radius;
    double rc = 0.5 * (r0 + r1);
    char name[16];
    snprintf(name, sizeof name, "arm_%d", i);
    add_part(m, name, DR_CLASS_ARM, i, DR_BODY_FRAME, DR_SHAPE_BOX, 0.5 * (r1 - r0), 0.5 * s->rig_arm_width,
             0.5 * s->rig_arm_thickness, rc * c, rc * sn, 0, a, s->rig_arm_mass);
    v3_set(m->arm_root[i], r0 * c, r0 * sn, 0);
    v3_set(m->arm_dir[i], c, sn, 0);
  }
  for (int i = 0; i < DR_NARM; i++) {
    double a = (45.0 + 90.0 * i) * DR_DEG, L = s->rig_arm_length;
    char name[16];
    snprintf(name, sizeof name, "motor_%d", i);
    add_part(m, name, DR_CLASS_MOTOR, i, DR_BODY_FRAME, DR_SHAPE_CYLINDER, s->rig_motor_radius,
             s->rig_motor_radius, 0.5 * s->rig_motor_height, L * cos(a), L * sin(a),
             0.5 * s->rig_arm_thickness + 0.5 * s->rig_motor_height, 0, s->rig_motor_mass);
  }
  for (int i = 0; i < DR_NARM; i++) {
    double a = (45.0 + 90.0 * i) * DR_DEG, R = s->rig_gear_spread, r = s->rig_gear_radius;
    double half_cyl = 0.5 * s->rig_gear_length - r;
    if (half_cyl <= 0) {
      snprintf(err, errlen, "key 'rig.gear_length': value '%g' m is shorter than the leg's diameter",
               s->rig_gear_length);
      return DR_BAD_INPUT;
    }
    char name[16];
    snprintf(name, sizeof name, "gear_%d", i);
    add_part(m, name, DR_CLASS_GEAR, i, DR_BODY_FRAME, DR_SHAPE_CAPSULE, r, r, half_cyl, R * cos(a),
             R * sin(a), -hub_hz - 0.5 * s->rig_gear_length, 0, s->rig_gear_mass);
  }
  /* the stage stacks away from the hub: down when under-slung, up when on top */
  double sg = s->stage_mount == DR_MOUNT_UNDER ? -1.0 : 1.0;
  double z = sg * hub_hz;
  double h = 0.5 * s->rig_stage_size[2];
  add_part(m, "stage", DR_CLASS_STAGE, -1, DR_BODY_FRAME, DR_SHAPE_BOX, 0.5 * s->rig_stage_size[0],
           0.5 * s->rig_stage_size[1], h, 0, 0, z + sg * h, 0, s->rig_stage_mass);
  if (s->rig_prop_radius > 0) {
    /* stopped props as discs just above their motors (the same centres as the aero disc model,
       prop_rel below); massless: rig.motor_mass carries the prop, so masses and inertias are
       those of the rig without discs. After the stage: the older parts keep their child index. */
    for (int i = 0; i < DR_NARM; i++) {
      double a = (45.0 + 90.0 * i) * DR_DEG, L = s->rig_arm_length;
      double zc = 0.5 * s->rig_arm_thickness + s->rig_motor_height + 0.005;
      char name[16];
      snprintf(name, sizeof name, "prop_%d", i);
      add_part(m, name, DR_CLASS_PROP, i, DR_BODY_FRAME, DR_SHAPE_CYLINDER, s->rig_prop_radius,
               s->rig_prop_radius, 0.5 * s->rig_prop_thickness, L * cos(a), L * sin(a), zc, 0, 0.0);
    }
  }
  m->n_frame_parts = m->n_parts;
  z += sg * 2 * h;
  double hc = 0.5 * s->rig_carriage_size[2];
  add_part(m, "carriage_x", DR_CLASS_STAGE, -1, DR_BODY_CARRIAGE_X, DR_SHAPE_BOX, 0.5 * s->rig_carriage_size[0],
           0.5 * s->rig_carriage_size[1], hc, 0, 0, z + sg * hc, 0, s->rig_carriage_mass);
  z += sg * 2 * hc;
  add_part(m, "carriage_y", DR_CLASS_STAGE, -1, DR_BODY_CARRIAGE_Y, DR_SHAPE_BOX, 0.5 * s->rig_carriage_size[0],
           0.5 * s->rig_carriage_size[1], hc, 0, 0, z + sg * hc, 0, s->rig_carriage_mass);
  z += sg * 2 * hc;
  double hb = 0.5 * s->battery_size[2];
  m->battery_part = m->n_parts;
  add_part(m, "battery", DR_CLASS_STAGE, -1, DR_BODY_CARRIAGE_Y, DR_SHAPE_BOX, 0.5 * s->battery_size[0],
           0.5 * s->battery_size[1], hb, 0, 0, z + sg * hb, 0, s->battery_mass);
  return DR_OK;
}

/* the per-leg and per-prop indices, from the parts' classes and indices, the same for every
 * source of the parts (builtin_parts, a vehicle file, a URDF): gear_part, gear_child,
 * prop_child (-1 where the vehicle has no such part) and child_part. Frame parts are the frame
 * compound's children, in order (sim_setup.c add_shapes), so a frame part's child index is its
 * index. */
static dr_rc part_indices(dr_model *m, char *err, size_t errlen) {
  for (int i = 0; i < DR_NARM; i++) m->gear_part[i] = m->gear_child[i] = m->prop_child[i] = -1;
  /* a body's compound holds its parts in part order (sim_setup.c add_shapes) */
  int nchild[DR_NBODY] = {0};
  for (int b = 0; b < DR_NBODY; b++)
    for (int c = 0; c < DR_MAX_PARTS; c++) m->child_part[b][c] = -1;
  for (int k = 0; k < m->n_parts; k++) {
    int b = m->parts[k].body;
    if (b >= 0 && b < DR_NBODY) m->child_part[b][nchild[b]++] = k;
  }
  for (int k = 0; k < m->n_frame_parts; k++) {
    const dr_part *p = &m->parts[k];
    int *slot = p->cls == DR_CLASS_GEAR ? m->gear_part : p->cls == DR_CLASS_PROP ? m->prop_child : NULL;
    if (!slot) continue;
    if (p->body != DR_BODY_FRAME || p->arm < 0 || p->arm >= DR_NARM || slot[p->arm] >= 0) {
      snprintf(err, errlen, "internal: part '%s' (%s %d) is not the one frame part of its index", p->name,
               dr_class_names[p->cls], p->arm);
      return DR_FAIL;
    }
    slot[p->arm] = k;
    if (p->cls == DR_CLASS_GEAR) m->gear_child[p->arm] = k;
  }
  return DR_OK;
}

dr_rc dr_model_build(const dr_spec *spec, dr_model *m, char *err, size_t errlen) {
  memset(m, 0, sizeof *m);
  m->spec = *spec;
  dr_spec_to_si(spec, &m->si); /* the one place degrees become radians */
  const dr_spec *s = spec;
  /* the frame's parts from a vehicle file (rig.vehicle, rig.urdf: src/vehicle.h) or the rig.* keys */
  int from_file = dr_vehicle_wanted(spec);
  dr_rc rc = from_file ? dr_vehicle_parts(spec, m, err, errlen) : builtin_parts(spec, m, err, errlen);
  if (rc == DR_OK) rc = part_indices(m, err, errlen);
  if (rc != DR_OK) return rc;

  static const char *const bnames[DR_NBODY] = {"frame", "carriage_x", "carriage_y"};
  for (int b = 0; b < DR_NBODY; b++) {
    dr_body_model *bm = &m->body[b];
    snprintf(bm->name, sizeof bm->name, "%s", bnames[b]);
    parts_com(m, 1 << b, 0, 0, bm->com, &bm->mass);
    double I[9];
    parts_inertia(m, 1 << b, bm->com, 0, 0, I);
    /* the layout is mirror-symmetric, so body axes are principal axes */
    double off = fabs(I[1]) + fabs(I[2]) + fabs(I[5]);
    if (off > 1e-9 * (I[0] + I[4] + I[8])) {
      if (from_file) /* a vehicle's principal axes must be the body axes (docs/vehicles.md) */
        snprintf(err, errlen, "%s: body '%s': products of inertia Ixy %.3g, Ixz %.3g, Iyz %.3g kg m^2 about its CoM: "
                 "its principal axes are not the body axes (not supported: make the vehicle mirror-symmetric)",
                 dr_vehicle_source(spec), bm->name, I[1], I[2], I[5]);
      else
        snprintf(err, errlen, "internal: body '%s' inertia is not diagonal (%g)", bm->name, off);
      return from_file ? DR_BAD_INPUT : DR_FAIL;
    }
    v3_set(bm->inertia, I[0], I[4], I[8]);
    v3_scale(bm->inertia, bm->inertia, s->rig_inertia_scale);
  }
  dr_model_inertia_at(m, 0, 0, m->com, m->inertia);
  for (int b = 0; b < DR_NBODY; b++) m->part_reach[b] = 0;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    v3_sub(m->part_rel[k], p->pos, m->body[p->body].com);
    double r = v3_norm(m->part_rel[k]) + p->half[0] + p->half[1] + p->half[2];
    if (r > m->part_reach[p->body]) m->part_reach[p->body] = r;
  }
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    if (p->cls != DR_CLASS_MOTOR) continue;
    /* stopped propeller: a disc just above its motor */
    double c[3] = {p->pos[0], p->pos[1], p->pos[2] + p->half[2] + 0.005};
    v3_sub(m->prop_rel[p->arm], c, m->body[0].com);
  }
  m->total_mass = m->body[0].mass + m->body[1].mass + m->body[2].mass;
  /* reach: conservative radius of the frame about its CoM (for impact look-ahead) */
  m->reach = 0;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    double d[3];
    v3_sub(d, p->pos, m->body[0].com);
    /* a prop disc's farthest point is its rim edge (the generous bound below would double it) */
    double ext = p->cls == DR_CLASS_PROP ? hypot(p->half[0], p->half[2])
                                         : v3_norm(p->half) + (p->shape != DR_SHAPE_BOX ? p->half[0] : 0);
    double r = v3_norm(d) + ext;
    if (r > m->reach) m->reach = r;
  }
  m->g = s->sim_gravity;
  m->dt = s->sim_dt;
  if (s->loads_force_window / (s->sim_dt / s->sim_contact_substeps) + 2 > DR_WIN_CAP_STEPS) {
    snprintf(err, errlen, "key 'loads.force_window': value '%g' s spans more than %d sub-steps of sim.dt / sim.contact_substeps = %g s",
             s->loads_force_window, DR_WIN_CAP_STEPS - 2, s->sim_dt / s->sim_contact_substeps);
    return DR_BAD_INPUT;
  }
  for (int i = 0; i < 3; i++) m->omega0[i] = m->si.release_omega[i];
  m->roll0 = m->si.release_roll;
  m->pitch0 = m->si.release_pitch;
  m->yaw0 = m->si.release_yaw;
  dr_aero_table(m);
  return DR_OK;
}
