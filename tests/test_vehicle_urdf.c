/* test_vehicle_urdf.c: the frame from a URDF file (rig.urdf, src/urdf.h through liburdfdom).
 *
 * config/rig/x500.urdf's mass, CoM and inertia against hand sums of its links; the classes
 * from link names and rig.urdf_classes; arm and leg indices by azimuth. The hostile corpus
 * (tests/hostile/urdf/) and 300 seeded mutations of x500.urdf exit 2 naming the file and what
 * is wrong (or run, when a mutation stays valid), never crash, and write nothing. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <droprig/model.h>

#include "dr_test.h"
#include "mathx.h"
#include "trial_util.h"
#include "vehicle.h"
#include "vehicle_fuzz.h"

static const char *src_dir(void) {
  const char *d = getenv("DROPRIG_SOURCE_DIR");
  return d ? d : "..";
}

static char out[65536];

static int run(const char *args) {
  const char *bin = getenv("DROPRIG_BIN");
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "%s %s > urdf_out.txt 2>&1", bin ? bin : "droprig", args);
  int st = system(cmd);
  FILE *f = fopen("urdf_out.txt", "r");
  size_t n = f ? fread(out, 1, sizeof out - 1, f) : 0;
  out[n] = '\0';
  if (f) fclose(f);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

/* the numbers written in x500.urdf's comments, summed by hand */
static void x500_against_hand_sums(void) {
  char set[1200];
  snprintf(set, sizeof set, "rig.urdf=%s/config/rig/x500.urdf", src_dir());
  const char *sets[] = {set};
  dr_model *m = tu_build(sets, 1);
  const dr_spec *s = &m->spec;
  /* base box 0.45 kg; arm tubes 0.035 kg at r 0.16; motors 0.075 kg at r 0.25, z 0.023;
     skids 0.04 kg at y +-0.10, z -0.18; the device's guide under the base (z -0.025) */
  double mb = 0.45, ma = 0.035, mm = 0.075, ms = 0.04, mg = s->rig_stage_mass;
  double gz = -0.025 - 0.5 * s->rig_stage_size[2];
  double M = mb + 4 * ma + 4 * mm + 2 * ms + mg;
  double zc = (4 * mm * 0.023 + 2 * ms * -0.18 + mg * gz) / M;
  double ra = 0.008, La = 0.18, ia = ma * ra * ra / 2, it = ma * (3 * ra * ra + La * La) / 12;
  double rm = 0.014, hm = 0.03, im = mm * (3 * rm * rm + hm * hm) / 12, izm = mm * rm * rm / 2;
  double rs = 0.006, Ls = 0.26, isa = ms * rs * rs / 2, ist = ms * (3 * rs * rs + Ls * Ls) / 12;
  double ga = s->rig_stage_size[0], gb = s->rig_stage_size[1], gc = s->rig_stage_size[2];
  double xa = 0.16 / sqrt(2.0), xm = 0.25 / sqrt(2.0);
  double Ixx = mb * ((0.14 * 0.14 + 0.05 * 0.05) / 12 + zc * zc) + 4 * (0.5 * (ia + it) + ma * (xa * xa + zc * zc)) +
               4 * (im + mm * (xm * xm + (0.023 - zc) * (0.023 - zc))) + 2 * (isa + ms * (0.01 + (0.18 + zc) * (0.18 + zc))) +
               mg * ((gb * gb + gc * gc) / 12 + (gz - zc) * (gz - zc));
  double Iyy = mb * ((0.14 * 0.14 + 0.05 * 0.05) / 12 + zc * zc) + 4 * (0.5 * (ia + it) + ma * (xa * xa + zc * zc)) +
               4 * (im + mm * (xm * xm + (0.023 - zc) * (0.023 - zc))) + 2 * (ist + ms * (0.18 + zc) * (0.18 + zc)) +
               mg * ((ga * ga + gc * gc) / 12 + (gz - zc) * (gz - zc));
  double Izz = mb * (2 * 0.14 * 0.14) / 12 + 4 * (it + ma * 0.16 * 0.16) + 4 * (izm + mm * 0.25 * 0.25) +
               2 * (ist + ms * 0.01) + mg * (ga * ga + gb * gb) / 12;
  const dr_body_model *f = &m->body[DR_BODY_FRAME];
  fprintf(stderr, "   frame %.6f kg (hand %.6f), CoM z %.6f m (hand %.6f)\n", f->mass, M, f->com[2], zc);
  fprintf(stderr, "   inertia [%.6e %.6e %.6e] kg m^2 (hand [%.6e %.6e %.6e])\n", f->inertia[0], f->inertia[1], f->inertia[2],
          Ixx, Iyy, Izz);
  ENSURE_NEAR(f->mass, M, 1e-12);
  ENSURE_NEAR(f->com[0], 0, 1e-12);
  ENSURE_NEAR(f->com[1], 0, 1e-12);
  ENSURE_NEAR(f->com[2], zc, 1e-9);
  ENSURE_NEAR(f->inertia[0], Ixx, 1e-6 * Ixx);
  ENSURE_NEAR(f->inertia[1], Iyy, 1e-6 * Iyy);
  ENSURE_NEAR(f->inertia[2], Izz, 1e-6 * Izz);
  ENSURE_NEAR(m->total_mass, M + 2 * s->rig_carriage_mass + s->battery_mass, 1e-12);
  /* indices: motor 0 front-left, counted counter-clockwise; each arm and prop its motor's; the
     skids legs 0 (left, 90 deg) and 1 (right, 270 deg) */
  int checked = 0;
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    if (p->cls == DR_CLASS_MOTOR || p->cls == DR_CLASS_ARM || p->cls == DR_CLASS_PROP) {
      double a = atan2(p->pos[1], p->pos[0]) / DR_DEG;
      if (a < 0) a += 360;
      ENSURE_NEAR(a, 45 + 90 * p->arm, 1e-9);
      checked++;
    }
  }
  ENSURE(checked == 12);
  ENSURE(m->gear_part[0] >= 0 && !strcmp(m->parts[m->gear_part[0]].name, "skid_left"));
  ENSURE(m->gear_part[1] >= 0 && !strcmp(m->parts[m->gear_part[1]].name, "skid_right"));
  ENSURE(m->gear_part[2] == -1 && m->gear_part[3] == -1);
  /* the arm root: the tube's inner end at r 0.07, along the diagonal */
  ENSURE_NEAR(m->arm_root[1][0], -0.07 / sqrt(2.0), 1e-12);
  ENSURE_NEAR(m->arm_dir[1][1], 1 / sqrt(2.0), 1e-12);
  free(m);
}

/* rig.urdf_classes goes first: the skids as hub parts leave the vehicle no legs */
static void class_patterns(void) {
  char set[1200];
  snprintf(set, sizeof set, "rig.urdf=%s/config/rig/x500.urdf", src_dir());
  const char *sets[] = {set, "rig.urdf_classes=[skid_l*=hub, stage_mount=hub]"};
  dr_model *m = tu_build(sets, 2);
  ENSURE(m->gear_part[0] >= 0 && !strcmp(m->parts[m->gear_part[0]].name, "skid_right"));
  ENSURE(m->gear_part[1] == -1);
  int hubs = 0;
  for (int k = 0; k < m->n_parts; k++) hubs += m->parts[k].cls == DR_CLASS_HUB;
  ENSURE(hubs == 2);
  /* stage_mount as a hub: the device falls back to the base box's bottom face, the same place */
  ENSURE_NEAR(m->parts[m->n_frame_parts - 1].pos[2], -0.025 - 0.5 * m->spec.rig_stage_size[2], 1e-12);
  free(m);
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "rig --set %s --set 'rig.urdf_classes=[skid*=wing]'", set);
  ENSURE(run(cmd) == 2 && strstr(out, "'wing' is not a part class"));
  snprintf(cmd, sizeof cmd, "rig --set %s --set 'rig.urdf_classes=[skid*]'", set);
  ENSURE(run(cmd) == 2 && strstr(out, "is not pattern=class"));
  snprintf(cmd, sizeof cmd, "rig --set %s --set rig.vehicle=%s/config/rig/quad7-parts.yaml", set, src_dir());
  ENSURE(run(cmd) == 2 && strstr(out, "give one of them"));
}

/* value of "key":[a, b, ...] (the n-th number) or "key":x after the text `after` in out */
static double json_num(const char *after, const char *key, int n) {
  const char *p = strstr(out, after);
  char pat[128];
  snprintf(pat, sizeof pat, "\"%s\":", key);
  p = p ? strstr(p, pat) : NULL;
  if (!p) return NAN;
  p += strlen(pat);
  if (*p == '[') p++;
  for (int i = 0; i < n && p; i++) p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL;
  return p ? strtod(p, NULL) : NAN;
}

/* an upright x500 drop lands on its two skids, which share it equally; inverted, on its props
 * and arms, all four arm sets loaded */
static void x500_drops(void) {
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "trial --json --set rig.urdf=%s/config/rig/x500.urdf --set release.height=5", src_dir());
  ENSURE(run(cmd) == 0);
  double share = json_num("\"loads\"", "gear_share", 0);
  double j0 = json_num("\"gear_leg\"", "impulse", 0), j1 = json_num("\"gear_leg\"", "impulse", 1);
  double j2 = json_num("\"gear_leg\"", "impulse", 2), j3 = json_num("\"gear_leg\"", "impulse", 3);
  fprintf(stderr, "   upright 5 m: gear share %.4f, skid impulses %.4f %.4f (%.3f %%), legs 2-3 %g %g N s\n", share, j0, j1,
          100 * (j1 - j0) / j0, j2, j3);
  ENSURE(share > 0.9);
  ENSURE(fabs(j1 - j0) < 0.01 * j0 && j2 == 0 && j3 == 0);
  ENSURE(strstr(out, "\"first_contact_part\":\"gear\"") != NULL);
  snprintf(cmd, sizeof cmd, "trial --json --set rig.urdf=%s/config/rig/x500.urdf --set release.height=5 --set release.roll=180",
           src_dir());
  ENSURE(run(cmd) == 0);
  double pk[4], lo = INFINITY, hi = 0;
  for (int a = 0; a < 4; a++) {
    pk[a] = json_num("\"per_arm\"", "peak_force", a);
    lo = fmin(lo, pk[a]);
    hi = fmax(hi, pk[a]);
  }
  fprintf(stderr, "   inverted 5 m: arm set peaks %.0f %.0f %.0f %.0f N, gear share %.3f\n", pk[0], pk[1], pk[2], pk[3],
          json_num("\"loads\"", "gear_share", 0));
  ENSURE(lo > 0.8 * hi && json_num("\"loads\"", "gear_share", 0) == 0);
}

/* x500.urdf with its skids replaced by four legs at r = 0.1 m on the diagonals, 0.175 m below the
 * base: `geom` is each leg's collision geometry with its origin's rpy `grpy`, `jrpy` the roll and
 * pitch of each leg's joint (the yaw is the leg's azimuth). Returns the file's name. */
static const char *four_legs(const char *name, const char *geom, const char *grpy, const char *jrpy) {
  static char text[65536], legs[8192];
  char path[1200];
  snprintf(path, sizeof path, "%s/config/rig/x500.urdf", src_dir());
  FILE *f = fopen(path, "r");
  size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
  text[n] = '\0';
  if (f) fclose(f);
  char *a = strstr(text, "  <link name=\"skid_left\">"), *b = strstr(text, "  <link name=\"stage_mount\"/>");
  ENSURE(a && b && a < b);
  if (!a || !b) return "";
  legs[0] = '\0';
  for (int i = 0; i < 4; i++) {
    double az = (45.0 + 90.0 * i) * DR_DEG;
    snprintf(legs + strlen(legs), sizeof legs - strlen(legs),
             "  <link name=\"leg_%d\">\n"
             "    <inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"0.02\"/>\n"
             "      <inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial>\n"
             "    <collision><origin xyz=\"0 0 0\" rpy=\"%s\"/><geometry>%s</geometry></collision>\n"
             "  </link>\n"
             "  <joint name=\"base_to_leg_%d\" type=\"fixed\">\n"
             "    <parent link=\"base_link\"/><child link=\"leg_%d\"/>\n"
             "    <origin xyz=\"%.17g %.17g -0.175\" rpy=\"%s %.17g\"/>\n"
             "  </joint>\n",
             i, grpy, geom, i, i, 0.1 * cos(az), 0.1 * sin(az), jrpy, az);
  }
  FILE *g = fopen(name, "w");
  ENSURE(g != NULL);
  if (!g) return "";
  fwrite(text, 1, (size_t)(a - text), g);
  fputs(legs, g);
  fputs(b, g);
  fclose(g);
  return name;
}

/* landing's per-part data reaches a URDF vehicle as it reaches the built-in rig: each prop disc
 * is its own breakable part (prop_child names the disc, so a broken prop carries nothing
 * more), and each compliant leg strokes along its own axis: a sphere foot along the body's z
 * whatever frame its link was written in, a leg lying flat refused */
static void landing_data(void) {
  char set[1200];
  snprintf(set, sizeof set, "rig.urdf=%s/config/rig/x500.urdf", src_dir());
  const char *sets[] = {set};
  dr_model *m = tu_build(sets, 1);
  for (int i = 0; i < 4; i++) {
    int k = m->prop_child[i];
    ENSURE(k >= 0 && k < m->n_frame_parts && m->parts[k].cls == DR_CLASS_PROP && m->parts[k].arm == i);
    ENSURE(m->gear_child[i] == m->gear_part[i]);
  }
  free(m);
  /* inverted, the discs land first; broken at rig.prop_fail_force they pass the strike on to
     the motors and arms, unbroken (0: never) they carry it */
  char cmd[2048];
  double jp[2];
  int failed[2];
  for (int brk = 0; brk < 2; brk++) {
    snprintf(cmd, sizeof cmd, "trial --json --set %s --set release.height=5 --set release.roll=180 --set rig.prop_fail_force=%s",
             set, brk ? "35" : "0");
    ENSURE(run(cmd) == 0);
    jp[brk] = json_num("\"prop\":{\"impulse\"", "impulse", 0);
    failed[brk] = (int)json_num("\"prop_failed\"", "prop_failed", 0);
  }
  fprintf(stderr, "   x500 inverted 5 m: prop discs' impulse %.4f N s unbroken, %.4f N s breaking at 35 N (%d props broke)\n",
          jp[0], jp[1], failed[1]);
  ENSURE(failed[0] == 0 && failed[1] == 4);
  ENSURE(jp[0] > 1 && jp[1] < 0.25 * jp[0]);

  /* four sphere feet, their links level or turned (roll 40 deg, pitch -23 deg): the same vehicle */
  const char *level = four_legs("legs_level.urdf", "<sphere radius=\"0.012\"/>", "0 0 0", "0 0");
  const char *turned = four_legs("legs_turned.urdf", "<sphere radius=\"0.012\"/>", "0 0 0", "0.7 -0.4");
  char sl[1300], st[1300];
  snprintf(sl, sizeof sl, "rig.urdf=%s", level);
  snprintf(st, sizeof st, "rig.urdf=%s", turned);
  const char *s1[] = {sl, "gear.model=compliant"}, *s2[] = {st, "gear.model=compliant"};
  dr_model *a = tu_build(s1, 2), *b = tu_build(s2, 2);
  for (int i = 0; i < 4; i++) {
    const dr_part *p = &b->parts[b->gear_part[i]];
    ENSURE(b->gear_child[i] >= 0 && p->cls == DR_CLASS_GEAR && p->arm == i);
    ENSURE(p->rot[8] == 1.0 && p->rot[2] == 0 && p->rot[5] == 0); /* its stroke axis: the body's z */
  }
  for (int c = 0; c < 3; c++) ENSURE_NEAR(b->body[0].inertia[c], a->body[0].inertia[c], 1e-12 * a->body[0].inertia[c]);
  free(a);
  free(b);
  /* 0.6 m: the legs stroke 9 mm of their 15, short of the stop (where any axis would read 15) */
  double stroke[2], leg[2][4];
  for (int t = 0; t < 2; t++) {
    snprintf(cmd, sizeof cmd, "trial --json --set %s --set gear.model=compliant --set release.height=0.6", t ? st : sl);
    ENSURE(run(cmd) == 0);
    stroke[t] = json_num("\"gear_max_stroke\"", "gear_max_stroke", 0);
    ENSURE(json_num("\"gear_bottomed\"", "gear_bottomed", 0) == 0);
    for (int i = 0; i < 4; i++) leg[t][i] = json_num("\"gear_leg\"", "impulse", i);
  }
  fprintf(stderr, "   four sphere feet, 0.6 m level drop, compliant: stroke %.6f mm (links level) %.6f mm (turned), "
          "leg impulses %.4f %.4f %.4f %.4f N s\n", 1e3 * stroke[0], 1e3 * stroke[1], leg[1][0], leg[1][1], leg[1][2], leg[1][3]);
  ENSURE(stroke[0] > 1e-3 && stroke[0] < 0.9 * 0.015 && fabs(stroke[1] - stroke[0]) < 1e-6 * stroke[0]);
  for (int i = 0; i < 4; i++) ENSURE(fabs(leg[1][i] - leg[0][0]) < 0.01 * leg[0][0]);

  /* tubes lying flat (skids) cannot stroke: refused with compliant legs, run with rigid ones */
  const char *flat = four_legs("legs_flat.urdf", "<cylinder radius=\"0.006\" length=\"0.06\"/>", "0 1.5707963267948966 0", "0 0");
  snprintf(cmd, sizeof cmd, "rig --set rig.urdf=%s --set gear.model=compliant", flat);
  ENSURE(run(cmd) == 2 && strstr(out, "legs_flat.urdf") && strstr(out, "'leg_0'") && strstr(out, "cannot stroke"));
  fprintf(stderr, "   flat legs, compliant: %.400s%s", out, strchr(out, '\n') ? "" : "\n");
  snprintf(cmd, sizeof cmd, "rig --set rig.urdf=%s", flat);
  ENSURE(run(cmd) == 0);
}

static void hostile_corpus(void) {
  static const struct { const char *file, *needle; } cases[] = {
      {"mesh_missing", "meshes/base_plate.stl' not found"},
      {"mesh_present", "convex meshes are not supported"},
      {"zero_mass", "link 'motor_2': mass 0 kg"},
      {"negative_mass", "link 'arm_1': inertial mass '-0.035' kg is negative"},
      {"spinning_prop", "link 'prop_3': joint 'motor_3_to_prop_3' is continuous"},
      {"disconnected", "Two root links found: [base_link] and [camera]"},
      {"no_collision", "no part can touch the ground"},
      {"not_xml", "not a valid URDF"},
      {"five_motors", "5 motor links"},
      {"offset_inertial", "link 'base_link': the inertial origin"},
      {"lopsided", "products of inertia"},
      {"loop", "not a valid tree"},
      {"missing_parent", "parent link [chassis]"},
  };
  char cmd[2048];
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    remove("urdf_bad.json");
    snprintf(cmd, sizeof cmd, "trial --set rig.urdf=%s/tests/hostile/urdf/%s.urdf -o urdf_bad.json", src_dir(), cases[i].file);
    int st = run(cmd);
    struct stat sb;
    int written = stat("urdf_bad.json", &sb) == 0;
    fprintf(stderr, "   [%d] %.300s%s", st, out, strlen(out) > 300 ? "...\n" : "");
    char name[128];
    snprintf(name, sizeof name, "%s.urdf", cases[i].file);
    ENSURE(st == 2 && !written);
    ENSURE(strstr(out, name) != NULL && strstr(out, cases[i].needle) != NULL);
  }
  /* the stage's carriage on a prismatic joint is the device: it runs */
  snprintf(cmd, sizeof cmd, "rig --set rig.urdf=%s/tests/hostile/urdf/stage_prismatic.urdf", src_dir());
  ENSURE(run(cmd) == 0 && strstr(out, "total mass 1.4700 kg"));
}

/* seeded mutations of x500.urdf (vehicle_fuzz.h): exit 0 or 2, never a signal */
static void fuzzed_corpus(void) {
  char path[1200];
  snprintf(path, sizeof path, "%s/config/rig/x500.urdf", src_dir());
  vf_fuzz_rig(path, 0x9E3779B97F4A7C15ull, "urdf_fuzz.urdf", "rig.urdf", run, out);
}

int main(void) {
  RUN_TEST(x500_against_hand_sums);
  RUN_TEST(class_patterns);
  RUN_TEST(x500_drops);
  RUN_TEST(landing_data);
  RUN_TEST(hostile_corpus);
  RUN_TEST(fuzzed_corpus);
  return TEST_SUMMARY();
}
