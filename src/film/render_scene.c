/* render_scene.c: dr_model / dr_state -> dr_render_scene / dr_render_frame. */
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mathx.h"

/* the part classes (rig.h's list), then the battery drawn apart from the stage */
#define DR_RCOL_NAME_(pass, ID, nm, drag, r, g, b, label) #nm,
#define DR_RCOL_RGB_(pass, ID, nm, drag, r, g, b, label) {r, g, b},
const char *const dr_render_group_names[DR_NRCOL] = {DR_PART_CLASSES(DR_RCOL_NAME_, 0) "battery"};
const float dr_render_group_rgb[DR_NRCOL][3] = {DR_PART_CLASSES(DR_RCOL_RGB_, 0){0.96f, 0.80f, 0.10f}};
#undef DR_RCOL_NAME_
#undef DR_RCOL_RGB_

int dr_render_part_group(const dr_part *p) {
  if (p->cls == DR_CLASS_STAGE && !strcmp(p->name, "battery")) return DR_RCOL_BATTERY;
  return p->cls; /* the groups are the classes */
}

/* rotation matrix (row-major) -> quaternion x, y, z, w */
static void m3_to_quat(const double m[9], double q[4]) {
  double tr = m[0] + m[4] + m[8];
  if (tr > 0) {
    double s = sqrt(tr + 1.0) * 2;
    q[3] = 0.25 * s;
    q[0] = (m[7] - m[5]) / s;
    q[1] = (m[2] - m[6]) / s;
    q[2] = (m[3] - m[1]) / s;
  } else if (m[0] > m[4] && m[0] > m[8]) {
    double s = sqrt(1.0 + m[0] - m[4] - m[8]) * 2;
    q[3] = (m[7] - m[5]) / s;
    q[0] = 0.25 * s;
    q[1] = (m[1] + m[3]) / s;
    q[2] = (m[2] + m[6]) / s;
  } else if (m[4] > m[8]) {
    double s = sqrt(1.0 + m[4] - m[0] - m[8]) * 2;
    q[3] = (m[2] - m[6]) / s;
    q[0] = (m[1] + m[3]) / s;
    q[1] = 0.25 * s;
    q[2] = (m[5] + m[7]) / s;
  } else {
    double s = sqrt(1.0 + m[8] - m[0] - m[4]) * 2;
    q[3] = (m[3] - m[1]) / s;
    q[0] = (m[2] + m[6]) / s;
    q[1] = (m[5] + m[7]) / s;
    q[2] = 0.25 * s;
  }
}

static const double zero_v[3] = {0, 0, 0};

static dr_render_prim *prim_add(dr_render_scene *sc, int shape, const dr_part *p, const dr_model *m,
                                const double local[3]) {
  dr_render_prim *r = &sc->prims[sc->n_prims++];
  double q[4], c[3], off[3];
  memset(r, 0, sizeof *r);
  r->shape = shape;
  r->body = p->body;
  memcpy(r->rgb, dr_render_group_rgb[dr_render_part_group(p)], sizeof r->rgb);
  /* centre in the body frame (body origin = body CoM, body axes), plus a local offset
     along the part axes (capsule end spheres) */
  m3_apply(off, p->rot, local);
  v3_sub(c, p->pos, m->body[p->body].com);
  v3_add(c, c, off);
  for (int i = 0; i < 3; i++) r->pos[i] = (float)c[i];
  m3_to_quat(p->rot, q);
  for (int i = 0; i < 4; i++) r->quat[i] = (float)q[i];
  return r;
}

/* the broken form of leg capsule p (tag -(1 + leg)): the half at its root (the end nearer the
   hub, higher in the body frame) stays, with a dark knob at the break; the outer half hangs
   swung out by 60 deg about the horizontal axis across the leg, darker (a snapped leg) */
static void broken_leg(dr_render_scene *sc, const dr_part *p, const dr_model *m, int leg) {
  double L = p->half[2], dir[3] = {p->rot[2], p->rot[5], p->rot[8]}; /* the part z axis in body axes */
  double up = dir[2] >= 0 ? 1.0 : -1.0;                               /* root at +L along z when up > 0 */
  double stub[3] = {0, 0, up * 0.5 * L}, brk[3] = {0, 0, 0};
  dr_render_prim *r = prim_add(sc, DR_PRIM_CYLINDER, p, m, stub);
  r->half[0] = r->half[1] = (float)p->half[0];
  r->half[2] = (float)(0.5 * L);
  r->tag = -(1 + leg);
  r = prim_add(sc, DR_PRIM_SPHERE, p, m, brk);
  r->half[0] = r->half[1] = r->half[2] = (float)(1.3 * p->half[0]);
  r->rgb[0] = r->rgb[1] = r->rgb[2] = 0.15f;
  r->tag = -(1 + leg);
  /* the outer half: rotated by 60 deg about axis a = dir x z (horizontal), hinged at the break */
  double a[3] = {dir[1], -dir[0], 0.0}, an = hypot(a[0], a[1]);
  if (an < 1e-9) a[0] = 1, a[1] = 0, an = 1;
  a[0] /= an, a[1] /= an;
  double th = 60.0 * DR_DEG, c = cos(th), s = sin(th), R[9], rot[9];
  /* Rodrigues: R = c I + s [a]x + (1 - c) a a^T */
  R[0] = c + (1 - c) * a[0] * a[0], R[1] = (1 - c) * a[0] * a[1] - s * a[2], R[2] = (1 - c) * a[0] * a[2] + s * a[1];
  R[3] = (1 - c) * a[1] * a[0] + s * a[2], R[4] = c + (1 - c) * a[1] * a[1], R[5] = (1 - c) * a[1] * a[2] - s * a[0];
  R[6] = (1 - c) * a[2] * a[0] - s * a[1], R[7] = (1 - c) * a[2] * a[1] + s * a[0], R[8] = c + (1 - c) * a[2] * a[2];
  m3_mul(rot, R, p->rot);
  dr_part q = *p;
  memcpy(q.rot, rot, sizeof q.rot);
  double outer[3] = {0, 0, -up * 0.5 * L}, o_body[3], hinge[3];
  m3_apply(hinge, p->rot, brk);
  m3_apply(o_body, rot, outer);
  for (int i = 0; i < 3; i++) q.pos[i] = p->pos[i] + hinge[i] + o_body[i];
  r = prim_add(sc, DR_PRIM_CYLINDER, &q, m, zero_v);
  r->half[0] = r->half[1] = (float)p->half[0];
  r->half[2] = (float)(0.5 * L);
  for (int i = 0; i < 3; i++) r->rgb[i] *= 0.55f;
  r->tag = -(1 + leg);
}

dr_rc dr_render_scene_from_model(const dr_model *m, double ground_z, dr_render_scene *sc, char *err, size_t errlen) {
  static const double zero[3] = {0, 0, 0};
  memset(sc, 0, sizeof *sc);
  sc->n_bodies = DR_NBODY;
  sc->ground_z = (float)ground_z;
  sc->grid_spacing = 0.5f;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    int need = p->shape == DR_SHAPE_CAPSULE ? 3 : 1;
    int leg = p->cls == DR_CLASS_GEAR && p->arm >= 0 && p->shape == DR_SHAPE_CAPSULE ? p->arm : -1;
    if (leg >= 0) need += 3; /* its broken form: stub, break, swung-out lower half */
    if (sc->n_prims + need > DR_RENDER_MAX_PRIMS) {
      snprintf(err, errlen, "the rig has too many parts to draw (more than %d primitives)", DR_RENDER_MAX_PRIMS);
      return DR_FAIL;
    }
    dr_render_prim *r;
    switch (p->shape) {
      case DR_SHAPE_BOX:
        r = prim_add(sc, DR_PRIM_BOX, p, m, zero);
        for (int i = 0; i < 3; i++) r->half[i] = (float)p->half[i];
        break;
      case DR_SHAPE_CYLINDER:
        r = prim_add(sc, DR_PRIM_CYLINDER, p, m, zero);
        r->half[0] = r->half[1] = (float)p->half[0];
        r->half[2] = (float)p->half[2];
        break;
      default: { /* capsule: cylinder of half length half[2] plus hemispherical caps */
        r = prim_add(sc, DR_PRIM_CYLINDER, p, m, zero);
        r->half[0] = r->half[1] = (float)p->half[0];
        r->half[2] = (float)p->half[2];
        r->tag = leg >= 0 ? 1 + leg : 0;
        for (int e = -1; e <= 1; e += 2) {
          double end[3] = {0, 0, e * p->half[2]};
          r = prim_add(sc, DR_PRIM_SPHERE, p, m, end);
          r->half[0] = r->half[1] = r->half[2] = (float)p->half[0];
          r->tag = leg >= 0 ? 1 + leg : 0;
        }
        if (leg >= 0) broken_leg(sc, p, m, leg);
        break;
      }
    }
    if (p->cls == DR_CLASS_PROP) {
      /* the prop discs are a collision model of spinning blades: drawn translucent, so that they
         show where a prop can strike without hiding the motors and the stage */
      r->alpha = 0.3f;
    }
  }
  return DR_OK;
}

unsigned long long dr_render_frame_hidden(const dr_render_scene *sc, int broken_legs) {
  unsigned long long h = 0;
  for (int i = 0; i < sc->n_prims && i < 64; i++) {
    int t = sc->prims[i].tag;
    if (t == 0) continue;
    int leg = (t > 0 ? t : -t) - 1, broken = (broken_legs >> leg) & 1;
    if ((t > 0) == broken) h |= 1ull << i; /* intact form of a broken leg, broken form of an intact one */
  }
  return h;
}

void dr_render_frame_from_state(const dr_model *m, const dr_state *s, double t, double h, dr_render_frame *f) {
  memset(f, 0, sizeof *f);
  f->t = t;
  for (int b = 0; b < DR_NBODY && b < DR_RENDER_MAX_BODIES; b++) {
    for (int i = 0; i < 3; i++) f->body_pos[b][i] = s->pos[b][i];
    for (int i = 0; i < 4; i++) f->body_quat[b][i] = s->quat[b][i];
  }
  f->tilt_deg = s->tilt / DR_DEG;
  if (isfinite(s->ground_z)) {
    f->height = dr_state_clearance(m, s);
  } else { /* vacuum: height above the nominal ground z = 0 */
    static dr_state tmp; /* large; one render at a time per process */
    tmp = *s;
    tmp.ground_z = 0.0;
    f->height = dr_state_clearance(m, &tmp);
  }
  if (h <= 0) return;
  for (int k = 0; k < s->n_contacts && f->n_contacts < DR_RENDER_MAX_CONTACTS; k++) {
    const dr_phys_contact *c = &s->contacts[k];
    double J = v3_norm(c->impulse);
    if (!(J > 0) && !(c->normal_impulse > 0)) continue; /* touching without load */
    if (J < c->normal_impulse) J = c->normal_impulse;
    int n = f->n_contacts++;
    for (int i = 0; i < 3; i++) f->contact_pos[n][i] = (float)(c->point[i] + s->origin[i]);
    f->contact_force[n] = (float)(J / h);
  }
}

float dr_render_release_azimuth(const dr_model *m) {
  const double deflt = 30.0, turn = 25.0;
  /* axis of the release tilt: rotation axis of roll-then-pitch, turned by the yaw */
  double q[4], ax[3], R[9], w[3];
  quat_from_euler(q, m->roll0, m->pitch0, 0.0);
  double s = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  double cy = cos(m->yaw0), sy = sin(m->yaw0);
  v3_set(ax, 0, 0, 0);
  if (s > sin(2.5 * DR_DEG)) { /* tilted by more than 5 deg */
    ax[0] = cy * q[0] - sy * q[1];
    ax[1] = sy * q[0] + cy * q[1];
  } else {
    /* level: the horizontal part of the release spin, if any */
    double q0[4];
    quat_from_euler(q0, m->roll0, m->pitch0, m->yaw0);
    quat_to_m3(R, q0);
    m3_apply(w, R, m->omega0);
    if (hypot(w[0], w[1]) > 5.0 * DR_DEG) {
      ax[0] = w[0];
      ax[1] = w[1];
    }
  }
  if (hypot(ax[0], ax[1]) < 1e-9) return (float)deflt;
  /* the camera's view direction at azimuth a is (-sin a, cos a, 0) */
  double a = atan2(-ax[0], ax[1]) / DR_DEG;
  /* of the two sides, the one nearer the default view */
  double d = fmod(a - deflt + 540.0, 360.0) - 180.0;
  if (fabs(d) > 90.0) a += 180.0;
  a += turn;
  a = fmod(a + 360.0, 360.0);
  return (float)a;
}
