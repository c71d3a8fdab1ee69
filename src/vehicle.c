/* vehicle.c: the frame from a YAML part list or a URDF file, validated, into dr_model parts. */
#define _POSIX_C_SOURCE 200809L
#include "vehicle.h"

#include <errno.h>
#include <fnmatch.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <yaml.h>

#include "config.h"
#include "mathx.h"
#include "urdf.h"

/* the device adds its guide (when the file has no place for it) and three parts */
#define DR_VEHICLE_DEVICE_PARTS 4

int dr_vehicle_wanted(const dr_spec *s) { return s->rig_vehicle[0] || s->rig_urdf[0]; }

const char *dr_vehicle_source(const dr_spec *s) { return s->rig_vehicle[0] ? s->rig_vehicle : s->rig_urdf; }

int dr_vehicle_class(const char *name) {
  for (int c = 0; c < DR_NCLASS; c++)
    if (!strcmp(dr_class_names[c], name)) return c;
  return -1;
}

static void class_list(char *buf, size_t n) {
  buf[0] = '\0';
  for (int c = 0; c < DR_NCLASS; c++)
    snprintf(buf + strlen(buf), n - strlen(buf), "%s%s", c ? "|" : "", dr_class_names[c]);
}

/* part axes from roll, pitch, yaw (rad) about fixed x, y, z (URDF's rpy): Rz Ry Rx. Yaw alone
 * is m3_rot_z itself, the parametric rig's rotation, bit for bit. */
static void rpy_rot(double R[9], double roll, double pitch, double yaw) {
  m3_rot_z(R, yaw);
  if (roll == 0 && pitch == 0) return;
  double cp = cos(pitch), sp = sin(pitch), cr = cos(roll), sr = sin(roll);
  double Ry[9] = {cp, 0, sp, 0, 1, 0, -sp, 0, cp}, Rx[9] = {1, 0, 0, 0, cr, -sr, 0, sr, cr};
  m3_mul(R, R, Ry);
  m3_mul(R, R, Rx);
}

/* the shape's own inertia (rig.c's formula) or a sphere's, about the part centre in part axes */
static void sphere_inertia(dr_part *p) {
  double I = 0.4 * p->mass * p->half[0] * p->half[0];
  memset(p->inertia, 0, sizeof p->inertia);
  p->inertia[0] = p->inertia[4] = p->inertia[8] = I;
  p->inertia_given = 1;
}

/* ---- the YAML part list ---- */

typedef struct yctx {
  yaml_document_t *d;
  const char *path;
  char *err;
  size_t errlen;
} yctx;

static int yline(const yaml_node_t *n) { return (int)n->start_mark.line + 1; }
static const char *ytext(const yaml_node_t *n) { return (const char *)n->data.scalar.value; }

static dr_rc yfail(const yctx *y, const yaml_node_t *n, const char *part, const char *key, const char *what) {
  if (part)
    snprintf(y->err, y->errlen, "%s:%d: part '%s': key '%s': %s", y->path, yline(n), part, key, what);
  else
    snprintf(y->err, y->errlen, "%s:%d: key '%s': %s", y->path, yline(n), key, what);
  return DR_BAD_INPUT;
}

static int parse_num(const char *t, double *v) {
  char *end;
  errno = 0;
  *v = strtod(t, &end);
  return end != t && *end == '\0' && errno != ERANGE && isfinite(*v) ? 0 : -1;
}

/* a number, or a sequence of n numbers (nmin..nmax) into v; returns the count or -1 */
static int ynums(const yctx *y, const yaml_node_t *n, int nmin, int nmax, double *v) {
  if (n->type == YAML_SCALAR_NODE) return nmin <= 1 && parse_num(ytext(n), v) == 0 ? 1 : -1;
  if (n->type != YAML_SEQUENCE_NODE) return -1;
  int c = 0;
  for (yaml_node_item_t *it = n->data.sequence.items.start; it < n->data.sequence.items.top; it++) {
    yaml_node_t *e = yaml_document_get_node(y->d, *it);
    if (!e || e->type != YAML_SCALAR_NODE || c >= nmax || parse_num(ytext(e), &v[c]) != 0) return -1;
    c++;
  }
  return c >= nmin ? c : -1;
}

static void node_text(const yaml_node_t *n, char *buf, size_t len) {
  if (n->type == YAML_SCALAR_NODE) snprintf(buf, len, "%.60s", ytext(n));
  else snprintf(buf, len, "%s", n->type == YAML_SEQUENCE_NODE ? "(a list)" : "(a mapping)");
}

/* one part's keys, checked; fills v->parts[v->n_parts] (or marks the guide's place) */
static dr_rc yaml_part(const yctx *y, const yaml_node_t *pn, int index, dr_vehicle *v) {
  char pname[16], what[256], val[80];
  snprintf(pname, sizeof pname, "#%d", index + 1);
  if (pn->type != YAML_MAPPING_NODE) return yfail(y, pn, pname, "parts", "each part is a mapping (name:, class:, shape:, ...)");
  const yaml_node_t *nodes[16] = {0};
  static const char *const keys[] = {"name", "class", "shape", "size", "radius", "length", "mass", "xyz", "rpy",
                                     "arm", "leg", "root", "inertia", "mesh", "device", NULL};
  enum { K_NAME, K_CLASS, K_SHAPE, K_SIZE, K_RADIUS, K_LENGTH, K_MASS, K_XYZ, K_RPY, K_ARM, K_LEG, K_ROOT,
         K_INERTIA, K_MESH, K_DEVICE };
  const yaml_node_t *unknown = NULL, *twice = NULL;
  for (yaml_node_pair_t *pr = pn->data.mapping.pairs.start; pr < pn->data.mapping.pairs.top; pr++) {
    yaml_node_t *k = yaml_document_get_node(y->d, pr->key), *vn = yaml_document_get_node(y->d, pr->value);
    if (!k || !vn || k->type != YAML_SCALAR_NODE) return yfail(y, pn, pname, "?", "keys are plain names");
    int found = -1;
    for (int i = 0; keys[i]; i++)
      if (!strcmp(keys[i], ytext(k))) found = i;
    if (found < 0 && !unknown) unknown = k;
    else if (found >= 0 && nodes[found] && !twice) twice = k;
    else if (found >= 0) nodes[found] = vn;
  }
  /* the name first, so that every message can say which part */
  if (nodes[K_NAME] && nodes[K_NAME]->type == YAML_SCALAR_NODE && strlen(ytext(nodes[K_NAME])) < sizeof pname &&
      ytext(nodes[K_NAME])[0])
    snprintf(pname, sizeof pname, "%s", ytext(nodes[K_NAME]));
  if (unknown)
    return yfail(y, unknown, pname, ytext(unknown), "unknown key (a part takes name, class, shape, size, radius, length, "
                 "mass, xyz, rpy, arm, leg, root, inertia, mesh; the guide's place: device: guide)");
  if (twice) return yfail(y, twice, pname, ytext(twice), "given twice");
  if (nodes[K_NAME]) {
    if (nodes[K_NAME]->type != YAML_SCALAR_NODE || !ytext(nodes[K_NAME])[0] ||
        strlen(ytext(nodes[K_NAME])) >= sizeof v->parts[0].name)
      return yfail(y, nodes[K_NAME], pname, "name", "a name of 1 to 15 characters");
    snprintf(pname, sizeof pname, "%s", ytext(nodes[K_NAME]));
    for (int k = 0; k < v->n_parts; k++)
      if (!strcmp(v->parts[k].name, pname)) return yfail(y, nodes[K_NAME], pname, "name", "a second part of this name");
  }
  if (nodes[K_DEVICE]) {
    if (nodes[K_DEVICE]->type != YAML_SCALAR_NODE || strcmp(ytext(nodes[K_DEVICE]), "guide"))
      return yfail(y, nodes[K_DEVICE], pname, "device", "the only value is 'guide' (the device's guide frame goes here)");
    for (int i = 0; keys[i]; i++)
      if (nodes[i] && i != K_DEVICE && i != K_NAME && i != K_CLASS)
        return yfail(y, nodes[i], pname, keys[i], "the device's guide takes its size and mass from rig.stage_size and rig.stage_mass");
    if (v->guide_at >= 0) return yfail(y, nodes[K_DEVICE], pname, "device", "a second place for the guide");
    v->guide_at = v->n_parts;
    if (nodes[K_NAME]) snprintf(v->guide_name, sizeof v->guide_name, "%s", pname);
    return DR_OK;
  }
  if (v->n_parts >= DR_MAX_PARTS - DR_VEHICLE_DEVICE_PARTS)
    return yfail(y, pn, pname, "parts", "too many parts (this build holds DR_MAX_PARTS = 24 with the device's 4)");
  dr_part *p = &v->parts[v->n_parts];
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", nodes[K_NAME] ? pname : "");
  if (!nodes[K_NAME]) snprintf(p->name, sizeof p->name, "part_%d", v->n_parts);
  snprintf(v->origin[v->n_parts], sizeof v->origin[0], "line %d", yline(pn));
  p->body = DR_BODY_FRAME;
  p->arm = -1;
  /* class */
  if (!nodes[K_CLASS]) return yfail(y, pn, pname, "class", "missing");
  char classes[128];
  class_list(classes, sizeof classes);
  p->cls = nodes[K_CLASS]->type == YAML_SCALAR_NODE ? dr_vehicle_class(ytext(nodes[K_CLASS])) : -1;
  if (p->cls < 0) {
    node_text(nodes[K_CLASS], val, sizeof val);
    snprintf(what, sizeof what, "value '%s' is not a part class (%s)", val, classes);
    return yfail(y, nodes[K_CLASS], pname, "class", what);
  }
  /* index: arm for the arm set's parts, leg for the gear */
  int want = p->cls == DR_CLASS_ARM || p->cls == DR_CLASS_MOTOR || p->cls == DR_CLASS_PROP ? K_ARM
             : p->cls == DR_CLASS_GEAR                                                      ? K_LEG
                                                                                           : -1;
  for (int k = K_ARM; k <= K_LEG; k++) {
    if (k != want && nodes[k]) return yfail(y, nodes[k], pname, keys[k], "only parts of class arm, motor, prop (arm:) or gear (leg:) take an index");
    if (k != want) continue;
    double a;
    if (!nodes[k]) {
      snprintf(what, sizeof what, "missing: a %s part needs its %s index 0..%d", dr_class_names[p->cls], keys[k], DR_NARM - 1);
      return yfail(y, pn, pname, keys[k], what);
    }
    if (ynums(y, nodes[k], 1, 1, &a) != 1 || a != floor(a) || a < 0 || a > DR_NARM - 1) {
      node_text(nodes[k], val, sizeof val);
      snprintf(what, sizeof what, "value '%s' is not an index 0..%d (this build has DR_NARM = %d arm sets)", val,
               DR_NARM - 1, DR_NARM);
      return yfail(y, nodes[k], pname, keys[k], what);
    }
    p->arm = (int)a;
  }
  /* mass: a prop disc may be massless (its motor carries it, as in the parametric rig) */
  if (!nodes[K_MASS]) return yfail(y, pn, pname, "mass", "missing (kg)");
  if (ynums(y, nodes[K_MASS], 1, 1, &p->mass) != 1 || !(p->cls == DR_CLASS_PROP ? p->mass >= 0 : p->mass > 0) ||
      p->mass > 1e3) {
    node_text(nodes[K_MASS], val, sizeof val);
    snprintf(what, sizeof what, "value '%s' kg: the mass must be %s and at most 1000 kg", val,
             p->cls == DR_CLASS_PROP ? ">= 0 (a prop disc may be massless)" : "> 0");
    return yfail(y, nodes[K_MASS], pname, "mass", what);
  }
  /* shape and size */
  if (nodes[K_MESH]) {
    char mesh[1024], dir[512];
    if (nodes[K_MESH]->type != YAML_SCALAR_NODE) return yfail(y, nodes[K_MESH], pname, "mesh", "a file name");
    snprintf(dir, sizeof dir, "%s", y->path);
    char *slash = strrchr(dir, '/');
    if (slash) slash[1] = '\0';
    else dir[0] = '\0';
    snprintf(mesh, sizeof mesh, "%s%s", ytext(nodes[K_MESH])[0] == '/' ? "" : dir, ytext(nodes[K_MESH]));
    struct stat st;
    snprintf(what, sizeof what, stat(mesh, &st) != 0 ? "mesh file '%.200s' not found"
                                                     : "mesh '%.200s': convex meshes are not supported in this build (docs/vehicles.md)",
             mesh);
    return yfail(y, nodes[K_MESH], pname, "mesh", what);
  }
  if (!nodes[K_SHAPE] || nodes[K_SHAPE]->type != YAML_SCALAR_NODE)
    return yfail(y, nodes[K_SHAPE] ? nodes[K_SHAPE] : pn, pname, "shape", "missing: box, cylinder, capsule or sphere");
  const char *shape = ytext(nodes[K_SHAPE]);
  double size[3], r = 0, len = 0;
  int is_box = !strcmp(shape, "box"), is_sphere = !strcmp(shape, "sphere");
  int is_cyl = !strcmp(shape, "cylinder"), is_cap = !strcmp(shape, "capsule");
  if (!is_box && !is_sphere && !is_cyl && !is_cap) {
    snprintf(what, sizeof what, "value '%.60s' is not box, cylinder, capsule or sphere (a convex mesh: mesh: FILE)", shape);
    return yfail(y, nodes[K_SHAPE], pname, "shape", what);
  }
  int need[3] = {is_box, !is_box, is_cyl || is_cap}; /* size, radius, length */
  for (int k = 0; k < 3; k++) {
    const yaml_node_t *n = nodes[K_SIZE + k];
    if (!need[k] && n) {
      snprintf(what, sizeof what, "a %s takes %s", shape, is_box ? "size: [x, y, z]" : is_sphere ? "radius:" : "radius: and length:");
      return yfail(y, n, pname, keys[K_SIZE + k], what);
    }
    if (!need[k]) continue;
    if (!n) {
      snprintf(what, sizeof what, "missing: a %s takes %s", shape, is_box ? "size: [x, y, z] (m, full size)" : k == 1 ? "radius: (m)" : "length: (m, end to end)");
      return yfail(y, pn, pname, keys[K_SIZE + k], what);
    }
    double *dst = k == 0 ? size : k == 1 ? &r : &len;
    int cnt = k == 0 ? 3 : 1;
    if (ynums(y, n, cnt, cnt, dst) != cnt) {
      node_text(n, val, sizeof val);
      snprintf(what, sizeof what, "value '%s' is not %s", val, cnt == 3 ? "three lengths [x, y, z] (m)" : "a length (m)");
      return yfail(y, n, pname, keys[K_SIZE + k], what);
    }
    for (int c = 0; c < cnt; c++)
      if (!(dst[c] > 0 && dst[c] <= 10)) {
        node_text(n, val, sizeof val);
        snprintf(what, sizeof what, "value '%s' m: every length must be in (0, 10] m", val);
        return yfail(y, n, pname, keys[K_SIZE + k], what);
      }
  }
  if (is_box) {
    p->shape = DR_SHAPE_BOX;
    v3_set(p->half, 0.5 * size[0], 0.5 * size[1], 0.5 * size[2]);
  } else if (is_cyl) {
    p->shape = DR_SHAPE_CYLINDER;
    v3_set(p->half, r, r, 0.5 * len);
  } else {
    /* a capsule's length is end to end (the parametric leg's rig.gear_length); a sphere is a
       capsule of no cylinder */
    double half_cyl = is_cap ? 0.5 * len - r : 0;
    if (half_cyl < 0) {
      snprintf(what, sizeof what, "value '%g' m is shorter than the capsule's diameter %g m", len, 2 * r);
      return yfail(y, nodes[K_LENGTH], pname, "length", what);
    }
    p->shape = DR_SHAPE_CAPSULE;
    v3_set(p->half, r, r, half_cyl);
    if (is_sphere) sphere_inertia(p);
  }
  /* pose */
  double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
  if (nodes[K_XYZ] && ynums(y, nodes[K_XYZ], 3, 3, xyz) != 3) return yfail(y, nodes[K_XYZ], pname, "xyz", "not [x, y, z] (m)");
  if (nodes[K_RPY] && ynums(y, nodes[K_RPY], 3, 3, rpy) != 3)
    return yfail(y, nodes[K_RPY], pname, "rpy", "not [roll, pitch, yaw] (deg)");
  for (int c = 0; c < 3; c++) {
    if (fabs(xyz[c]) > 10) return yfail(y, nodes[K_XYZ], pname, "xyz", "every coordinate must be within 10 m of the origin");
    if (fabs(rpy[c]) > 360) return yfail(y, nodes[K_RPY], pname, "rpy", "every angle must be within [-360, 360] deg");
  }
  v3_copy(p->pos, xyz);
  rpy_rot(p->rot, rpy[0] * DR_DEG, rpy[1] * DR_DEG, rpy[2] * DR_DEG);
  if (nodes[K_ROOT]) {
    if (p->cls != DR_CLASS_ARM) return yfail(y, nodes[K_ROOT], pname, "root", "only an arm has a root point");
    if (ynums(y, nodes[K_ROOT], 3, 3, v->root[v->n_parts]) != 3) return yfail(y, nodes[K_ROOT], pname, "root", "not [x, y, z] (m)");
    v->has_root[v->n_parts] = 1;
  }
  if (nodes[K_INERTIA]) {
    double in[6];
    int c = ynums(y, nodes[K_INERTIA], 3, 6, in);
    if (c != 3 && c != 6)
      return yfail(y, nodes[K_INERTIA], pname, "inertia", "not [ixx, iyy, izz] or [ixx, iyy, izz, ixy, ixz, iyz] (kg m^2, about the part centre, part axes)");
    if (c == 3) in[3] = in[4] = in[5] = 0;
    /* a physical inertia: positive moments that obey the triangle inequality */
    if (!(in[0] > 0 && in[1] > 0 && in[2] > 0) || in[0] + in[1] < in[2] || in[1] + in[2] < in[0] || in[0] + in[2] < in[1])
      return yfail(y, nodes[K_INERTIA], pname, "inertia", "the moments must be > 0 and each at most the sum of the other two");
    double I[9] = {in[0], in[3], in[4], in[3], in[1], in[5], in[4], in[5], in[2]};
    memcpy(p->inertia, I, sizeof I);
    p->inertia_given = 1;
  }
  v->n_parts++;
  return DR_OK;
}

static dr_rc yaml_device(const yctx *y, const yaml_node_t *n, dr_vehicle *v) {
  if (n->type == YAML_SCALAR_NODE && !strcmp(ytext(n), "none"))
    return yfail(y, n, NULL, "device", "value 'none': a vehicle without the CoM device is not supported in this build "
                 "(the simulation always carries the two carriages; docs/vehicles.md)");
  if (n->type != YAML_MAPPING_NODE) return yfail(y, n, NULL, "device", "a mapping (mount_under: [x, y, z], mount_over: [x, y, z])");
  for (yaml_node_pair_t *pr = n->data.mapping.pairs.start; pr < n->data.mapping.pairs.top; pr++) {
    yaml_node_t *k = yaml_document_get_node(y->d, pr->key), *vn = yaml_document_get_node(y->d, pr->value);
    if (!k || !vn || k->type != YAML_SCALAR_NODE) return yfail(y, n, NULL, "device", "keys are plain names");
    int w = !strcmp(ytext(k), "mount_under") ? DR_MOUNT_UNDER : !strcmp(ytext(k), "mount_over") ? DR_MOUNT_OVER : -1;
    char key[64];
    snprintf(key, sizeof key, "device.%.40s", ytext(k));
    if (w < 0) return yfail(y, k, NULL, key, "unknown key (device takes mount_under and mount_over)");
    if (ynums(y, vn, 3, 3, v->mount[w]) != 3) return yfail(y, vn, NULL, key, "not [x, y, z] (m)");
    for (int c = 0; c < 3; c++)
      if (fabs(v->mount[w][c]) > 10) return yfail(y, vn, NULL, key, "every coordinate must be within 10 m of the origin");
    v->has_mount[w] = 1;
  }
  return DR_OK;
}

dr_rc dr_vehicle_load(const char *path, dr_vehicle *v, char *err, size_t errlen) {
  memset(v, 0, sizeof *v);
  v->guide_at = -1;
  snprintf(v->source, sizeof v->source, "%s", path);
  char *text;
  size_t len;
  dr_rc rc = dr_read_text_file(path, "vehicle file", &text, &len, err, errlen);
  if (rc) return rc;
  yaml_parser_t parser;
  yaml_document_t doc;
  if (!yaml_parser_initialize(&parser)) {
    free(text);
    snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  }
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  if (!yaml_parser_load(&parser, &doc)) {
    snprintf(err, errlen, "%s:%d: not valid YAML: %s", path, (int)parser.problem_mark.line + 1,
             parser.problem ? parser.problem : "?");
    yaml_parser_delete(&parser);
    free(text);
    return DR_BAD_INPUT;
  }
  yctx y = {&doc, path, err, errlen};
  yaml_node_t *root = yaml_document_get_root_node(&doc);
  const yaml_node_t *parts = NULL;
  rc = DR_OK;
  if (!root || root->type != YAML_MAPPING_NODE) {
    snprintf(err, errlen, "%s:1: a vehicle file is a mapping with a parts: list", path);
    rc = DR_BAD_INPUT;
  }
  for (yaml_node_pair_t *pr = rc ? NULL : root->data.mapping.pairs.start; pr && pr < root->data.mapping.pairs.top && !rc; pr++) {
    yaml_node_t *k = yaml_document_get_node(&doc, pr->key), *vn = yaml_document_get_node(&doc, pr->value);
    if (!k || !vn || k->type != YAML_SCALAR_NODE) {
      snprintf(err, errlen, "%s:%d: keys are plain names", path, root ? yline(root) : 1);
      rc = DR_BAD_INPUT;
    } else if (!strcmp(ytext(k), "parts")) {
      parts = vn;
    } else if (!strcmp(ytext(k), "device")) {
      rc = yaml_device(&y, vn, v);
    } else if (strcmp(ytext(k), "vehicle")) {
      rc = yfail(&y, k, NULL, ytext(k), "unknown key (a vehicle file has vehicle:, device: and parts:)");
    }
  }
  if (!rc && (!parts || parts->type != YAML_SEQUENCE_NODE || parts->data.sequence.items.top == parts->data.sequence.items.start)) {
    snprintf(err, errlen, "%s:%d: key 'parts': missing or empty: a vehicle with no part cannot touch the ground", path,
             parts ? yline(parts) : 1);
    rc = DR_BAD_INPUT;
  }
  int idx = 0;
  for (yaml_node_item_t *it = rc ? NULL : parts->data.sequence.items.start; it && it < parts->data.sequence.items.top && !rc; it++)
    rc = yaml_part(&y, yaml_document_get_node(&doc, *it), idx++, v);
  if (!rc && v->guide_at < 0) v->guide_at = v->n_parts;
  yaml_document_delete(&doc);
  yaml_parser_delete(&parser);
  free(text);
  return rc;
}

/* ---- URDF ---- */

/* the class of a link: rig.urdf_classes' patterns first ("[pat=class, ...]", fnmatch), then
 * base_link / hub* -> hub, arm* -> arm, motor* -> motor, prop* -> prop, leg* / gear* / skid*
 * -> gear, stage* -> stage (the device's mount, or the stage's prismatic joint), anything else
 * -> hub. -1 with err on a bad pattern list. */
static int link_class(const char *name, const char *classes, char *err, size_t errlen) {
  if (classes && classes[0]) {
    char buf[DR_SPEC_TEXT_MAX];
    snprintf(buf, sizeof buf, "%s", classes);
    char *p = buf, *save = NULL;
    if (*p == '[') p++;
    char *close = strrchr(p, ']');
    if (close) *close = '\0';
    for (char *tok = strtok_r(p, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      while (*tok == ' ') tok++;
      char *eq = strchr(tok, '=');
      char *end = tok + strlen(tok);
      while (end > tok && end[-1] == ' ') *--end = '\0';
      if (!eq || eq == tok) {
        snprintf(err, errlen, "key 'rig.urdf_classes': entry '%s' is not pattern=class", tok);
        return -1;
      }
      *eq = '\0';
      int c = dr_vehicle_class(eq + 1);
      if (c < 0) {
        char list[128];
        class_list(list, sizeof list);
        snprintf(err, errlen, "key 'rig.urdf_classes': entry '%s=%s': '%s' is not a part class (%s)", tok, eq + 1, eq + 1, list);
        return -1;
      }
      if (fnmatch(tok, name, 0) == 0) return c;
    }
  }
  static const struct { const char *pat; int cls; } rules[] = {
      {"base_link", DR_CLASS_HUB}, {"hub*", DR_CLASS_HUB},     {"arm*", DR_CLASS_ARM},   {"motor*", DR_CLASS_MOTOR},
      {"prop*", DR_CLASS_PROP},    {"leg*", DR_CLASS_GEAR},    {"gear*", DR_CLASS_GEAR}, {"skid*", DR_CLASS_GEAR},
      {"stage*", DR_CLASS_STAGE},
  };
  for (size_t i = 0; i < sizeof rules / sizeof rules[0]; i++)
    if (fnmatch(rules[i].pat, name, 0) == 0) return rules[i].cls;
  return DR_CLASS_HUB;
}

/* the angle of a point about body z, counter-clockwise from +x, in [0, 2 pi): the order that
 * numbers the motors (0 front-left at 45 deg in the X layout, as failure.motors counts them) */
static double azimuth(const double p[3]) {
  double a = atan2(p[1], p[0]);
  return a < 0 ? a + 2 * DR_PI : a;
}

static dr_rc urdf_fail(char *err, size_t errlen, const char *path, const char *link, const char *what) {
  snprintf(err, errlen, "%s: link '%s': %s", path, link, what);
  return DR_BAD_INPUT;
}

dr_rc dr_vehicle_load_urdf(const char *path, const char *classes, dr_vehicle *v, char *err, size_t errlen) {
  memset(v, 0, sizeof *v);
  snprintf(v->source, sizeof v->source, "%s", path);
  dr_urdf *u = malloc(sizeof *u);
  if (!u) {
    snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  }
  dr_rc rc = dr_urdf_read(path, u, err, errlen);
  char what[700], inner[512];
  int skip[DR_URDF_MAX_LINKS] = {0};
  for (int i = 0; i < u->n_links && !rc; i++) {
    const dr_urdf_link *l = &u->link[i];
    if (l->parent >= 0 && skip[l->parent]) {
      skip[i] = 1;
      continue;
    }
    int cls = link_class(l->name, classes, inner, sizeof inner);
    if (cls < 0) {
      snprintf(err, errlen, "%s: %s", path, inner);
      rc = DR_BAD_INPUT;
      break;
    }
    if (l->parent >= 0 && l->joint_type != DR_URDF_JOINT_FIXED) {
      /* the stage: a prismatic joint to a link of class stage; the device module of the stage.*
         keys stands in for it and everything it carries */
      if (cls == DR_CLASS_STAGE && l->joint_type == DR_URDF_JOINT_PRISMATIC) {
        skip[i] = 1;
        continue;
      }
      static const char *const jt[] = {"unknown", "revolute", "continuous", "prismatic", "floating", "planar", "fixed"};
      snprintf(what, sizeof what, "joint '%s' is %s: only fixed joints merge into the frame (the stage's prismatic "
               "joint to a link of class stage is replaced by the device module)", l->joint,
               l->joint_type >= 0 && l->joint_type <= 6 ? jt[l->joint_type] : "?");
      rc = urdf_fail(err, errlen, path, l->name, what);
      break;
    }
    if (l->has_inertial && !(l->mass >= 0 && isfinite(l->mass))) {
      snprintf(what, sizeof what, "inertial mass '%g' kg is negative", l->mass);
      rc = urdf_fail(err, errlen, path, l->name, what);
      break;
    }
    double mass = l->has_inertial ? l->mass : 0;
    if (l->n_geom_file > l->n_geom) {
      snprintf(what, sizeof what, "%d collision geometries, at most %d per link", l->n_geom_file, DR_URDF_MAX_GEOMS);
      rc = urdf_fail(err, errlen, path, l->name, what);
      break;
    }
    if (l->n_geom == 0) {
      if (mass > 0) {
        snprintf(what, sizeof what, "mass %g kg but no collision geometry: give it a <collision> (the frame's mass must sit on a part)", mass);
        rc = urdf_fail(err, errlen, path, l->name, what);
        break;
      }
      continue; /* a pure frame (a CoM marker, a mount point) */
    }
    if (!(mass > 0) && cls != DR_CLASS_PROP) {
      snprintf(what, sizeof what, "mass %g kg: a link with collision geometry needs an <inertial> mass > 0 (only a prop may be massless)", mass);
      rc = urdf_fail(err, errlen, path, l->name, what);
      break;
    }
    /* the mass and inertia sit on the geometry centred at the inertial origin */
    int carrier = -1;
    for (int g = 0; g < l->n_geom; g++) {
      double d[3];
      v3_sub(d, l->geom[g].pos, l->com);
      if (carrier < 0 && v3_norm(d) < 1e-6) carrier = g;
    }
    if (mass > 0 && carrier < 0) {
      snprintf(what, sizeof what, "the inertial origin [%g %g %g] is not the centre of any of its collision geometries "
               "(this build puts a link's mass on one of them)", l->com[0], l->com[1], l->com[2]);
      rc = urdf_fail(err, errlen, path, l->name, what);
      break;
    }
    for (int g = 0; g < l->n_geom && !rc; g++) {
      const dr_urdf_geom *ge = &l->geom[g];
      if (ge->type == DR_URDF_MESH) {
        char mesh[1024], dir[512];
        const char *f = ge->mesh;
        if (!strncmp(f, "file://", 7)) f += 7;
        snprintf(dir, sizeof dir, "%s", path);
        char *slash = strrchr(dir, '/');
        if (slash) slash[1] = '\0';
        else dir[0] = '\0';
        snprintf(mesh, sizeof mesh, "%s%s", f[0] == '/' ? "" : dir, f);
        struct stat st;
        snprintf(what, sizeof what, stat(mesh, &st) != 0 ? "mesh file '%.300s' not found"
                                                         : "mesh '%.300s': convex meshes are not supported in this build (docs/vehicles.md)",
                 mesh);
        rc = urdf_fail(err, errlen, path, l->name, what);
        break;
      }
      if (v->n_parts >= DR_MAX_PARTS - DR_VEHICLE_DEVICE_PARTS) {
        rc = urdf_fail(err, errlen, path, l->name, "too many collision geometries (this build holds DR_MAX_PARTS = 24 parts with the device's 4)");
        break;
      }
      double s0 = ge->size[0], s1 = ge->size[1], s2 = ge->size[2];
      int nsz = ge->type == DR_URDF_BOX ? 3 : ge->type == DR_URDF_CYLINDER ? 2 : 1;
      for (int c = 0; c < nsz; c++)
        if (!(ge->size[c] > 0 && ge->size[c] <= 10)) {
          snprintf(what, sizeof what, "collision geometry %d: size %g m must be in (0, 10] m", g + 1, ge->size[c]);
          rc = urdf_fail(err, errlen, path, l->name, what);
        }
      if (!(fabs(ge->pos[0]) <= 10 && fabs(ge->pos[1]) <= 10 && fabs(ge->pos[2]) <= 10)) {
        rc = urdf_fail(err, errlen, path, l->name, "a collision geometry more than 10 m from the base");
      }
      if (rc) break;
      dr_part *p = &v->parts[v->n_parts];
      memset(p, 0, sizeof *p);
      if (l->n_geom > 1) snprintf(p->name, sizeof p->name, "%.12s_%d", l->name, g);
      else snprintf(p->name, sizeof p->name, "%.15s", l->name);
      snprintf(v->origin[v->n_parts], sizeof v->origin[0], "link %.50s", l->name);
      p->cls = cls;
      p->arm = -1;
      p->body = DR_BODY_FRAME;
      v3_copy(p->pos, ge->pos);
      memcpy(p->rot, ge->rot, sizeof p->rot);
      if (ge->type == DR_URDF_BOX) {
        p->shape = DR_SHAPE_BOX;
        v3_set(p->half, 0.5 * s0, 0.5 * s1, 0.5 * s2);
      } else if (ge->type == DR_URDF_CYLINDER) {
        p->shape = DR_SHAPE_CYLINDER;
        v3_set(p->half, s0, s0, 0.5 * s1);
      } else {
        p->shape = DR_SHAPE_CAPSULE; /* a sphere: a capsule of no cylinder */
        v3_set(p->half, s0, s0, 0);
      }
      if (g == carrier) {
        p->mass = mass;
        /* the link's inertia about its CoM in part axes: R^T I R */
        double Rt[9], t[9];
        m3_transpose(Rt, p->rot);
        m3_mul(t, Rt, l->inertia);
        m3_mul(p->inertia, t, p->rot);
        p->inertia_given = 1;
        double *I = p->inertia;
        if (!(I[0] > 0 && I[4] > 0 && I[8] > 0) || I[0] + I[4] < I[8] * (1 - 1e-9) || I[4] + I[8] < I[0] * (1 - 1e-9) ||
            I[0] + I[8] < I[4] * (1 - 1e-9)) {
          snprintf(what, sizeof what, "inertia [ixx %g, iyy %g, izz %g]: the moments must be > 0 and each at most the sum of the other two", I[0], I[4], I[8]);
          rc = urdf_fail(err, errlen, path, l->name, what);
          break;
        }
      } else {
        p->mass = 0;
        p->inertia_given = 1; /* massless: no inertia */
      }
      v->n_parts++;
    }
  }
  if (!rc && v->n_parts == 0) {
    snprintf(err, errlen, "%s: no link has collision geometry: no part can touch the ground", path);
    rc = DR_BAD_INPUT;
  }
  /* indices: motors by azimuth; each arm and prop takes the nearest motor's; legs by azimuth */
  int order[DR_MAX_PARTS], n = 0;
  for (int pass = 0; pass < 2 && !rc; pass++) {
    int cls = pass == 0 ? DR_CLASS_MOTOR : DR_CLASS_GEAR;
    n = 0;
    for (int k = 0; k < v->n_parts; k++)
      if (v->parts[k].cls == cls) order[n++] = k;
    for (int a = 1; a < n; a++) /* insertion sort by azimuth (ties: file order) */
      for (int b = a; b > 0 && azimuth(v->parts[order[b]].pos) < azimuth(v->parts[order[b - 1]].pos); b--) {
        int t = order[b];
        order[b] = order[b - 1];
        order[b - 1] = t;
      }
    if (n > DR_NARM) {
      char names[300] = "";
      for (int i = 0; i < n; i++)
        snprintf(names + strlen(names), sizeof names - strlen(names), "%s'%s'", i ? ", " : "", v->origin[order[i]] + 5);
      snprintf(err, errlen, "%s: %d %s links (%s): this build has DR_NARM = %d %s", path, n, pass == 0 ? "motor" : "gear",
               names, DR_NARM, pass == 0 ? "arm sets" : "legs at most");
      rc = DR_BAD_INPUT;
      break;
    }
    for (int i = 0; i < n; i++) v->parts[order[i]].arm = i;
  }
  for (int k = 0; k < v->n_parts && !rc; k++) {
    dr_part *p = &v->parts[k];
    if (p->cls != DR_CLASS_ARM && p->cls != DR_CLASS_PROP) continue;
    double best = INFINITY;
    for (int j = 0; j < v->n_parts; j++) {
      const dr_part *q = &v->parts[j];
      if (q->cls != DR_CLASS_MOTOR) continue;
      /* an arm's motor sits at its outer end, a prop's on its axis: the nearest motor in plan */
      double d[3], end[3];
      v3_copy(end, p->pos);
      if (p->cls == DR_CLASS_ARM) {
        double ax[3] = {p->rot[0], p->rot[3], p->rot[6]};
        if (p->shape != DR_SHAPE_BOX) v3_set(ax, p->rot[2], p->rot[5], p->rot[8]);
        double hl = p->shape == DR_SHAPE_BOX ? p->half[0] : p->half[2];
        double e1[3], e2[3];
        v3_copy(e1, p->pos);
        v3_axpy(e1, hl, ax);
        v3_copy(e2, p->pos);
        v3_axpy(e2, -hl, ax);
        v3_copy(end, v3_norm(e1) > v3_norm(e2) ? e1 : e2);
      }
      v3_sub(d, q->pos, end);
      d[2] = 0;
      if (v3_norm(d) < best) {
        best = v3_norm(d);
        p->arm = q->arm;
      }
    }
    if (p->arm < 0) rc = urdf_fail(err, errlen, path, v->origin[k] + 5, "no motor link to give it an arm index");
  }
  /* the device: the origin of a link of class stage fixed to the frame (no geometry) is the
     guide's mount; else the face of the first hub box (rig.c's stacking) */
  for (int i = 0; i < u->n_links && !rc; i++) {
    const dr_urdf_link *l = &u->link[i];
    if (skip[i] || l->n_geom || link_class(l->name, classes, inner, sizeof inner) != DR_CLASS_STAGE) continue;
    for (int w = 0; w < 2; w++) {
      v3_copy(v->mount[w], l->pos);
      v->has_mount[w] = 1;
    }
    break;
  }
  v->guide_at = v->n_parts;
  free(u);
  return rc;
}

/* ---- the rules of this slice, and the parts into the model ---- */

/* the smallest |cos| between a compliant leg's axis and the body's z (phys_leg.cpp's kMinCos) */
#define DR_VEHICLE_LEG_MIN_COS 0.1

static int is_sphere(const dr_part *p) { return p->shape == DR_SHAPE_CAPSULE && p->half[2] == 0; }

/* a sphere leg's axes: the body's. Its shape and its inertia about its centre do not depend on
 * its axes, but a compliant leg strokes along its part z (phys_leg.cpp), and a sphere's z is
 * only that of the frame it was written in (a URDF link's, a file's rpy). The given inertia
 * (part axes) turns with it into the body axes: R I R^T. */
static void sphere_leg_axes(dr_part *p) {
  if (p->cls != DR_CLASS_GEAR || !is_sphere(p)) return;
  if (p->inertia_given) {
    double Rt[9], t[9];
    m3_transpose(Rt, p->rot);
    m3_mul(t, p->rot, p->inertia);
    m3_mul(p->inertia, t, Rt);
  }
  m3_rot_z(p->rot, 0);
}

dr_rc dr_vehicle_check(const dr_vehicle *v, const dr_spec *s, char *err, size_t errlen) {
  int arms[DR_NARM] = {0}, motors[DR_NARM] = {0}, props[DR_NARM] = {0}, legs[DR_NARM] = {0}, nlegs = 0;
  for (int k = 0; k < v->n_parts; k++) {
    const dr_part *p = &v->parts[k];
    int *cnt = p->cls == DR_CLASS_ARM ? arms : p->cls == DR_CLASS_MOTOR ? motors : p->cls == DR_CLASS_PROP ? props
               : p->cls == DR_CLASS_GEAR ? legs : NULL;
    if (!cnt) continue;
    if (p->arm < 0 || p->arm >= DR_NARM) {
      snprintf(err, errlen, "%s: part '%s' (%s): no index 0..%d", v->source, p->name, v->origin[k], DR_NARM - 1);
      return DR_BAD_INPUT;
    }
    if (cnt[p->arm]++ && p->cls != DR_CLASS_ARM) {
      snprintf(err, errlen, "%s: part '%s' (%s): a second %s with %s index %d", v->source, p->name, v->origin[k],
               dr_class_names[p->cls], p->cls == DR_CLASS_GEAR ? "leg" : "arm", p->arm);
      return DR_BAD_INPUT;
    }
    if (p->cls == DR_CLASS_GEAR) nlegs++;
  }
  for (int a = 0; a < DR_NARM; a++)
    if (!arms[a] || !motors[a]) {
      snprintf(err, errlen, "%s: arm set %d has no %s: this build flies DR_NARM = %d arm sets, each an arm and a motor (indices 0..%d)",
               v->source, a, !motors[a] ? "motor" : "arm", DR_NARM, DR_NARM - 1);
      return DR_BAD_INPUT;
    }
  for (int a = 0; a < DR_NARM; a++)
    if (arms[a] > 1) {
      snprintf(err, errlen, "%s: arm set %d has %d arm parts: one arm per set (its root moment is taken at one root)",
               v->source, a, arms[a]);
      return DR_BAD_INPUT;
    }
  if (s->gear_model == DR_GEAR_COMPLIANT && nlegs != DR_NARM) {
    snprintf(err, errlen, "%s: gear.model = compliant needs %d legs (class gear, leg 0..%d); the vehicle has %d",
             v->source, DR_NARM, DR_NARM - 1, nlegs);
    return DR_BAD_INPUT;
  }
  /* a compliant leg strokes along its axis, the part's z (phys_leg.cpp); a leg lying flat would
     stroke across the ground (phys_leg.cpp clamps |cos| at 0.1, 84 deg: the axis must be
     steeper). A sphere has no axis of its own: it strokes along the body's z (sphere_leg_axes). */
  for (int k = 0; k < v->n_parts && s->gear_model == DR_GEAR_COMPLIANT; k++) {
    const dr_part *p = &v->parts[k];
    if (p->cls != DR_CLASS_GEAR || is_sphere(p) || fabs(p->rot[8]) >= DR_VEHICLE_LEG_MIN_COS) continue;
    snprintf(err, errlen, "%s: part '%s' (%s): gear.model = compliant strokes a leg along its axis (the %s's z), "
             "here %.1f deg from the body's z: more than %.1f deg (a skid or a leg lying flat cannot stroke; "
             "use gear.model = rigid, or give the leg as an upright capsule, cylinder or sphere)",
             v->source, p->name, v->origin[k], p->shape == DR_SHAPE_BOX ? "box" : "tube", acos(fmin(1.0, fabs(p->rot[8]))) / DR_DEG,
             acos(DR_VEHICLE_LEG_MIN_COS) / DR_DEG);
    return DR_BAD_INPUT;
  }
  int w = s->stage_mount == DR_MOUNT_UNDER ? 0 : 1;
  int hub = -1;
  for (int k = 0; k < v->n_parts && hub < 0; k++)
    if (v->parts[k].cls == DR_CLASS_HUB && v->parts[k].shape == DR_SHAPE_BOX) hub = k;
  if (!v->has_mount[w] && (hub < 0 || v->parts[hub].rot[8] != 1.0)) {
    snprintf(err, errlen, "%s: no mount for the device (stage.mount = %s): give device.mount_%s: [x, y, z]%s", v->source,
             w ? "over" : "under", w ? "over" : "under",
             v->source[0] && strstr(v->source, ".urdf") ? " in a vehicle file, or a link of class stage with no geometry" : "");
    return DR_BAD_INPUT;
  }
  return DR_OK;
}

static dr_part *put_part(dr_model *m, const char *name, int body, double hx, double hy, double hz, double x, double y,
                         double z, double mass) {
  dr_part *p = &m->parts[m->n_parts++];
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", name);
  p->cls = DR_CLASS_STAGE;
  p->arm = -1;
  p->body = body;
  p->shape = DR_SHAPE_BOX;
  v3_set(p->half, hx, hy, hz);
  v3_set(p->pos, x, y, z);
  m3_rot_z(p->rot, 0);
  p->mass = mass;
  return p;
}

/* the last vehicle read, for the next model build: a campaign builds a model per trial (and
 * its threads at once), and reading the file again costs 1.6 M (YAML) to 4.1 M (URDF)
 * instructions. Valid while the file's device, inode, size and mtime are unchanged. */
static struct {
  int valid;
  char path[DR_SPEC_TEXT_MAX + 8], classes[DR_SPEC_TEXT_MAX];
  struct stat st;
  dr_vehicle v;
} vcache;
static pthread_mutex_t vcache_mu = PTHREAD_MUTEX_INITIALIZER;

static int same_file(const struct stat *a, const struct stat *b) {
  return a->st_dev == b->st_dev && a->st_ino == b->st_ino && a->st_size == b->st_size &&
         a->st_mtim.tv_sec == b->st_mtim.tv_sec && a->st_mtim.tv_nsec == b->st_mtim.tv_nsec;
}

static dr_rc load_cached(const dr_spec *s, dr_vehicle *v, char *err, size_t errlen) {
  const char *path = s->rig_vehicle[0] ? s->rig_vehicle : s->rig_urdf;
  const char *classes = s->rig_vehicle[0] ? "" : s->rig_urdf_classes;
  char key[DR_SPEC_TEXT_MAX + 8];
  snprintf(key, sizeof key, "%s:%s", s->rig_vehicle[0] ? "yaml" : "urdf", path);
  struct stat st;
  int have = stat(path, &st) == 0;
  pthread_mutex_lock(&vcache_mu);
  int hit = have && vcache.valid && !strcmp(vcache.path, key) && !strcmp(vcache.classes, classes) && same_file(&vcache.st, &st);
  if (hit) *v = vcache.v;
  pthread_mutex_unlock(&vcache_mu);
  if (hit) return DR_OK;
  dr_rc rc = s->rig_vehicle[0] ? dr_vehicle_load(path, v, err, errlen) : dr_vehicle_load_urdf(path, classes, v, err, errlen);
  if (rc || !have) return rc;
  pthread_mutex_lock(&vcache_mu);
  vcache.valid = 1;
  snprintf(vcache.path, sizeof vcache.path, "%s", key);
  snprintf(vcache.classes, sizeof vcache.classes, "%s", classes);
  vcache.st = st;
  vcache.v = *v;
  pthread_mutex_unlock(&vcache_mu);
  return DR_OK;
}

dr_rc dr_vehicle_parts(const dr_spec *s, dr_model *m, char *err, size_t errlen) {
  if (s->rig_vehicle[0] && s->rig_urdf[0]) {
    snprintf(err, errlen, "keys 'rig.vehicle' ('%s') and 'rig.urdf' ('%s'): give one of them", s->rig_vehicle, s->rig_urdf);
    return DR_BAD_INPUT;
  }
  dr_vehicle *v = malloc(sizeof *v);
  if (!v) {
    snprintf(err, errlen, "out of memory");
    return DR_FAIL;
  }
  dr_rc rc = load_cached(s, v, err, errlen);
  if (!rc) rc = dr_vehicle_check(v, s, err, errlen);
  if (rc) {
    free(v);
    return rc;
  }
  double sg = s->stage_mount == DR_MOUNT_UNDER ? -1.0 : 1.0;
  int w = s->stage_mount == DR_MOUNT_UNDER ? 0 : 1;
  double mount[3];
  if (v->has_mount[w]) {
    v3_copy(mount, v->mount[w]);
  } else { /* the hub box's bottom (under) or top (over) face, as the parametric rig */
    const dr_part *hub = NULL;
    for (int k = 0; k < v->n_parts && !hub; k++)
      if (v->parts[k].cls == DR_CLASS_HUB && v->parts[k].shape == DR_SHAPE_BOX) hub = &v->parts[k];
    v3_set(mount, hub->pos[0], hub->pos[1], hub->pos[2] + sg * hub->half[2]);
  }
  double h = 0.5 * s->rig_stage_size[2];
  m->n_parts = 0;
  for (int k = 0; k <= v->n_parts; k++) {
    if (k == v->guide_at)
      put_part(m, v->guide_name[0] ? v->guide_name : "stage", DR_BODY_FRAME, 0.5 * s->rig_stage_size[0], 0.5 * s->rig_stage_size[1], h, mount[0], mount[1],
               mount[2] + sg * h, s->rig_stage_mass);
    if (k == v->n_parts) break;
    const dr_part *p = &v->parts[k];
    if (p->cls == DR_CLASS_ARM) {
      /* the arm's axis: a box's x, a tube's z; its root: given, or the end nearer the origin */
      double ax[3] = {p->rot[0], p->rot[3], p->rot[6]}, hl = p->half[0];
      if (p->shape != DR_SHAPE_BOX) {
        v3_set(ax, p->rot[2], p->rot[5], p->rot[8]);
        hl = p->half[2];
      }
      double e1[3], e2[3];
      v3_copy(e1, p->pos);
      v3_axpy(e1, -hl, ax);
      v3_copy(e2, p->pos);
      v3_axpy(e2, hl, ax);
      int inner_is_e1 = v3_norm(e1) <= v3_norm(e2);
      if (!inner_is_e1) v3_scale(ax, ax, -1.0);
      v3_copy(m->arm_root[p->arm], v->has_root[k] ? v->root[k] : inner_is_e1 ? e1 : e2);
      v3_copy(m->arm_dir[p->arm], ax);
    }
    m->parts[m->n_parts] = *p;
    sphere_leg_axes(&m->parts[m->n_parts++]);
  }
  m->n_frame_parts = m->n_parts;
  /* the carriages and the battery stack away from the frame below (or above) the guide */
  double z = mount[2] + sg * 2 * h;
  double hc = 0.5 * s->rig_carriage_size[2];
  put_part(m, "carriage_x", DR_BODY_CARRIAGE_X, 0.5 * s->rig_carriage_size[0], 0.5 * s->rig_carriage_size[1], hc,
           mount[0], mount[1], z + sg * hc, s->rig_carriage_mass);
  z += sg * 2 * hc;
  put_part(m, "carriage_y", DR_BODY_CARRIAGE_Y, 0.5 * s->rig_carriage_size[0], 0.5 * s->rig_carriage_size[1], hc,
           mount[0], mount[1], z + sg * hc, s->rig_carriage_mass);
  z += sg * 2 * hc;
  double hb = 0.5 * s->battery_size[2];
  m->battery_part = m->n_parts;
  put_part(m, "battery", DR_BODY_CARRIAGE_Y, 0.5 * s->battery_size[0], 0.5 * s->battery_size[1], hb, mount[0], mount[1],
           z + sg * hb, s->battery_mass);
  free(v);
  return DR_OK;
}

/* ---- droprig rig ---- */

void dr_vehicle_print(const dr_model *m, FILE *f) {
  static const char *const shapes[] = {"box", "cylinder", "capsule"};
  fprintf(f, "vehicle: %s\n", dr_vehicle_wanted(&m->spec) ? dr_vehicle_source(&m->spec) : "parametric (rig.* keys)");
  fprintf(f, "parts (centre relative to O_B, body FLU, stage centred; inertia about the part centre, body axes):\n");
  fprintf(f, "  %-11s %-6s %5s %-8s %-10s %9s %9s %9s %9s %11s %11s %11s\n", "part", "class", "index", "shape", "body",
          "mass kg", "x m", "y m", "z m", "Ixx kg m^2", "Iyy kg m^2", "Izz kg m^2");
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    double Il[9], Rt[9], t[9];
    dr_part_inertia_local(p, Il);
    m3_transpose(Rt, p->rot);
    m3_mul(t, p->rot, Il);
    m3_mul(t, t, Rt);
    const char *shape = p->shape == DR_SHAPE_CAPSULE && p->half[2] == 0 ? "sphere" : shapes[p->shape];
    char idx[16];
    if (p->arm >= 0) snprintf(idx, sizeof idx, "%d", p->arm);
    else snprintf(idx, sizeof idx, "-");
    fprintf(f, "  %-11s %-6s %5s %-8s %-10s %9.4f %9.4f %9.4f %9.4f %11.4e %11.4e %11.4e\n", p->name, dr_class_names[p->cls],
            idx, shape, m->body[p->body].name, p->mass, p->pos[0], p->pos[1], p->pos[2], t[0], t[4], t[8]);
  }
  fprintf(f, "bodies (CoM relative to O_B; principal inertia about the body CoM):\n");
  for (int b = 0; b < DR_NBODY; b++) {
    const dr_body_model *bm = &m->body[b];
    fprintf(f, "  %-10s mass %.4f kg  com [%.4f %.4f %.4f] m  inertia [%.6f %.6f %.6f] kg m^2\n", bm->name, bm->mass,
            bm->com[0], bm->com[1], bm->com[2], bm->inertia[0], bm->inertia[1], bm->inertia[2]);
  }
  fprintf(f, "total mass %.4f kg\n", m->total_mass);
  fprintf(f, "system CoM [%.5f %.5f %.5f] m (relative to O_B, stage centred)\n", m->com[0], m->com[1], m->com[2]);
  fprintf(f, "system inertia about the CoM (kg m^2, body axes):\n");
  for (int r = 0; r < 3; r++)
    fprintf(f, "  [% .6f % .6f % .6f]\n", m->inertia[r * 3], m->inertia[r * 3 + 1], m->inertia[r * 3 + 2]);
}
