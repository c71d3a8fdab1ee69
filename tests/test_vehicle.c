/* test_vehicle.c: the frame as a YAML part list (rig.vehicle, src/vehicle.h).
 *
 * config/rig/quad7-parts.yaml must give the built-in parametric quad bit for bit: every part,
 * mass, CoM, inertia, arm root and drag entry of dr_model, under-slung and on top, and a
 * trial's JSON byte for byte (upright, inverted onto the props, compliant legs on a slope of
 * roll and pitch). A path is relative to the file that names it. Bad vehicle files exit 2
 * naming the file, the part and what is wrong, and write nothing. */
#define _POSIX_C_SOURCE 200809L
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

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

/* droprig with args, stdout into out (stderr appended after it when err_too) */
static int run(const char *args, int err_too) {
  const char *bin = getenv("DROPRIG_BIN");
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "%s %s > veh_out.txt %s", bin ? bin : "droprig", args, err_too ? "2>&1" : "2>/dev/null");
  int st = system(cmd);
  FILE *f = fopen("veh_out.txt", "r");
  size_t n = f ? fread(out, 1, sizeof out - 1, f) : 0;
  out[n] = '\0';
  if (f) fclose(f);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "cannot write %s\n", path);
    exit(3);
  }
  fputs(text, f);
  fclose(f);
}

/* every byte of the two models but the spec text that named the file */
static int models_equal(const dr_model *a, dr_model *b) {
  b->spec = a->spec;
  b->si = a->si;
  if (a->n_parts != b->n_parts) return fprintf(stderr, "   n_parts %d vs %d\n", a->n_parts, b->n_parts), 0;
  for (int k = 0; k < a->n_parts; k++) {
    const dr_part *p = &a->parts[k], *q = &b->parts[k];
    int same = !strcmp(p->name, q->name) && p->cls == q->cls && p->arm == q->arm && p->body == q->body &&
               p->shape == q->shape && !memcmp(p->half, q->half, sizeof p->half) && !memcmp(p->pos, q->pos, sizeof p->pos) &&
               !memcmp(p->rot, q->rot, sizeof p->rot) && p->mass == q->mass && p->inertia_given == q->inertia_given;
    if (!same) {
      fprintf(stderr, "   part %d: '%s' vs '%s' (pos %.17g %.17g %.17g vs %.17g %.17g %.17g)\n", k, p->name, q->name,
              p->pos[0], p->pos[1], p->pos[2], q->pos[0], q->pos[1], q->pos[2]);
      return 0;
    }
    b->parts[k] = *p; /* the padding too */
  }
  const unsigned char *x = (const unsigned char *)a, *y = (const unsigned char *)b;
  for (size_t i = 0; i < sizeof *a; i++)
    if (x[i] != y[i]) {
      fprintf(stderr, "   models differ at byte %zu (parts end at %zu, body at %zu, com at %zu, arm_root at %zu, drag at %zu)\n", i,
              offsetof(dr_model, parts) + sizeof a->parts, offsetof(dr_model, body), offsetof(dr_model, com),
              offsetof(dr_model, arm_root), offsetof(dr_model, drag));
      return 0;
    }
  return 1;
}

static void quad7_file_is_the_builtin(void) {
  char vset[1200];
  snprintf(vset, sizeof vset, "rig.vehicle=%s/config/rig/quad7-parts.yaml", src_dir());
  for (int over = 0; over < 2; over++) {
    const char *a_sets[] = {over ? "stage.mount=over" : "stage.mount=under"};
    const char *b_sets[] = {a_sets[0], vset};
    dr_model *a = tu_build(a_sets, 1), *b = tu_build(b_sets, 2);
    fprintf(stderr, "   %s: %d parts, total %.4f kg, CoM z %.6f m, Ixx %.6e kg m^2 (file: %.4f kg, %.6f m, %.6e)\n",
            a_sets[0], a->n_parts, a->total_mass, a->com[2], a->inertia[0], b->total_mass, b->com[2], b->inertia[0]);
    ENSURE(b->total_mass == a->total_mass && b->com[2] == a->com[2] && b->inertia[0] == a->inertia[0] &&
           b->inertia[8] == a->inertia[8]);
    ENSURE(models_equal(a, b));
    free(a);
    free(b);
  }
}

/* the vehicle file's mass moved off-centre and given inertias reach the model */
static void parts_sum_by_parallel_axis(void) {
  write_file("veh_two.yaml",
             "vehicle: two boxes and a sphere\n"
             "device: {mount_under: [0, 0, -0.02]}\n"
             "parts:\n"
             "  - {name: hub, class: hub, shape: box, size: [0.1, 0.06, 0.04], mass: 0.5}\n"
             "  - {name: ball, class: hub, shape: sphere, radius: 0.02, mass: 0.1, xyz: [0, 0, 0.05]}\n"
             "  - {name: slab, class: hub, shape: box, size: [0.02, 0.02, 0.02], mass: 0.2, xyz: [0, 0, -0.05],\n"
             "     inertia: [1e-4, 1e-4, 1e-4]}\n"
             "  - {name: arm_0, class: arm, arm: 0, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [0.1, 0.1, 0], rpy: [0, 0, 45]}\n"
             "  - {name: arm_1, class: arm, arm: 1, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [-0.1, 0.1, 0], rpy: [0, 0, 135]}\n"
             "  - {name: arm_2, class: arm, arm: 2, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [-0.1, -0.1, 0], rpy: [0, 0, 225]}\n"
             "  - {name: arm_3, class: arm, arm: 3, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [0.1, -0.1, 0], rpy: [0, 0, 315]}\n"
             "  - {name: m0, class: motor, arm: 0, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [0.14, 0.14, 0]}\n"
             "  - {name: m1, class: motor, arm: 1, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [-0.14, 0.14, 0]}\n"
             "  - {name: m2, class: motor, arm: 2, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [-0.14, -0.14, 0]}\n"
             "  - {name: m3, class: motor, arm: 3, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [0.14, -0.14, 0]}\n");
  const char *sets[] = {"rig.vehicle=veh_two.yaml"};
  dr_model *m = tu_build(sets, 1);
  const dr_body_model *f = &m->body[DR_BODY_FRAME];
  /* hand sums: masses, CoM z, and Izz about the frame CoM */
  double M = 0.5 + 0.1 + 0.2 + 4 * 0.01 + 4 * 0.01 + m->spec.rig_stage_mass;
  double hz = -0.02 - 0.5 * m->spec.rig_stage_size[2];
  double zc = (0.1 * 0.05 + 0.2 * -0.05 + m->spec.rig_stage_mass * hz) / M;
  double sa = m->spec.rig_stage_size[0], sb = m->spec.rig_stage_size[1], sc = m->spec.rig_stage_size[2];
  double Izz = 0.5 * (0.01 + 0.0036) / 12 + 0.4 * 0.1 * 0.0004 + 1e-4 +
               4 * 0.01 * ((0.01 + 0.0001) / 12 + 2 * 0.01) + 4 * 0.01 * (0.0001 / 2 + 2 * 0.0196) +
               m->spec.rig_stage_mass * (sa * sa + sb * sb) / 12;
  double Ixx = 0.5 * ((0.0036 + 0.0016) / 12 + zc * zc) + 0.1 * (0.4 * 0.0004 + (0.05 - zc) * (0.05 - zc)) +
               1e-4 + 0.2 * (0.05 + zc) * (0.05 + zc) +
               4 * 0.01 * (0.5 * (0.01 + 0.0001 + 2 * 0.000025) / 12 + 0.01 + zc * zc) +
               4 * 0.01 * ((3 * 0.0001 + 0.0004) / 12 + 0.0196 + zc * zc) +
               m->spec.rig_stage_mass * ((sb * sb + sc * sc) / 12 + (hz - zc) * (hz - zc));
  fprintf(stderr, "   frame %.6f kg (hand %.6f), CoM z %.6f (hand %.6f), Ixx %.6e (hand %.6e), Izz %.6e (hand %.6e)\n", f->mass, M,
          f->com[2], zc, f->inertia[0], Ixx, f->inertia[2], Izz);
  ENSURE_NEAR(f->mass, M, 1e-12);
  ENSURE_NEAR(f->com[2], zc, 1e-12);
  ENSURE_NEAR(f->inertia[0], Ixx, 1e-9 * Ixx);
  ENSURE_NEAR(f->inertia[2], Izz, 1e-9 * Izz);
  /* the arm root: the inner end of the arm box, on the diagonal */
  ENSURE_NEAR(m->arm_root[0][0], 0.1 - 0.05 * cos(45 * DR_DEG), 1e-12);
  ENSURE_NEAR(m->arm_dir[2][0], -cos(45 * DR_DEG), 1e-12);
  ENSURE(m->gear_part[0] == -1);
  free(m);
  /* the model build keeps the last file read (src/vehicle.c): an edited file is read again */
  FILE *fp = fopen("veh_two.yaml", "r");
  static char text[8192];
  size_t n = fp ? fread(text, 1, sizeof text - 1, fp) : 0;
  text[n] = '\0';
  if (fp) fclose(fp);
  char *hub = strstr(text, "mass: 0.5}");
  ENSURE(hub != NULL);
  if (!hub) return;
  memmove(hub + 9, hub + 8, strlen(hub + 8) + 1);
  memcpy(hub, "mass: 0.55}", 11);
  write_file("veh_two.yaml", text);
  m = tu_build(sets, 1);
  ENSURE_NEAR(m->body[DR_BODY_FRAME].mass, M + 0.05, 1e-12);
  free(m);
}

/* the same trial, byte for byte, from the built-in rig and from the part list */
static void trial_json_is_identical(void) {
  static const char *const cases[] = {
      "",
      "--set release.roll=170 --set release.height=3",
      "--set release.roll=20 --set release.pitch=-15 --set gear.model=compliant --set release.height=5",
  };
  char cmd[4096];
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    snprintf(cmd, sizeof cmd, "trial --json %s", cases[i]);
    ENSURE(run(cmd, 0) == 0);
    char *a = strdup(out);
    snprintf(cmd, sizeof cmd, "trial --json --set rig.vehicle=%s/config/rig/quad7-parts.yaml %s", src_dir(), cases[i]);
    ENSURE(run(cmd, 0) == 0);
    int same = !strcmp(a, out) && strlen(out) > 100;
    fprintf(stderr, "   '%s': %zu bytes of JSON, %s\n", cases[i], strlen(a), same ? "identical" : "DIFFERENT");
    ENSURE(same);
    free(a);
  }
}

/* rig.vehicle relative to the scenario file that names it, not to the working directory */
static void path_relative_to_the_naming_file(void) {
  mkdir("veh_dir", 0755);
  char path[1200], text[200];
  snprintf(path, sizeof path, "%s/config/rig/quad7-parts.yaml", src_dir());
  FILE *f = fopen(path, "r");
  size_t n = f ? fread(out, 1, sizeof out - 1, f) : 0;
  out[n] = '\0';
  if (f) fclose(f);
  write_file("veh_dir/q.yaml", out);
  snprintf(text, sizeof text, "rig:\n  vehicle: q.yaml\n");
  write_file("veh_dir/scn.yaml", text);
  remove("q.yaml");
  ENSURE(run("rig -c veh_dir/scn.yaml", 1) == 0);
  ENSURE(strstr(out, "veh_dir/q.yaml") != NULL && strstr(out, "total mass 1.0800 kg") != NULL);
  ENSURE(run("config -c veh_dir/scn.yaml", 1) == 0);
  const char *line = strstr(out, "rig.vehicle: \"/");
  fprintf(stderr, "   %.*s\n", line ? (int)strcspn(line, "#") : 4, line ? line : "none");
  ENSURE(line != NULL && strstr(line, "veh_dir/q.yaml\"") != NULL);
}

/* each bad file exits 2, names the file, the part and the fault, and writes nothing */
static void bad_vehicle_files(void) {
  static const char *const head = "parts:\n  - {name: hub, class: hub, shape: box, size: [0.1, 0.06, 0.04], mass: 0.2}\n";
  static const char *const arms =
      "  - {name: a0, class: arm, arm: 0, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [0.1, 0.1, 0], rpy: [0, 0, 45]}\n"
      "  - {name: a1, class: arm, arm: 1, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [-0.1, 0.1, 0], rpy: [0, 0, 135]}\n"
      "  - {name: a2, class: arm, arm: 2, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [-0.1, -0.1, 0], rpy: [0, 0, 225]}\n"
      "  - {name: a3, class: arm, arm: 3, shape: box, size: [0.1, 0.01, 0.005], mass: 0.01, xyz: [0.1, -0.1, 0], rpy: [0, 0, 315]}\n"
      "  - {name: m0, class: motor, arm: 0, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [0.14, 0.14, 0]}\n"
      "  - {name: m1, class: motor, arm: 1, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [-0.14, 0.14, 0]}\n"
      "  - {name: m2, class: motor, arm: 2, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [-0.14, -0.14, 0]}\n";
  static const char *const m3 =
      "  - {name: m3, class: motor, arm: 3, shape: cylinder, radius: 0.01, length: 0.02, mass: 0.01, xyz: [0.14, -0.14, 0]}\n";
  static const struct { const char *extra, *needle1, *needle2; int no_m3; } cases[] = {
      {"  - {name: bad, class: hub, shape: box, size: [0.01, 0.01, 0.01], mass: 0}\n", "part 'bad'", "mass must be > 0", 0},
      {"  - {name: bad, class: hub, shape: box, size: [0.01, 0.01, 0.01], mass: -0.1}\n", "part 'bad'", "'-0.1' kg", 0},
      {"  - {name: bad, class: wing, shape: box, size: [0.01, 0.01, 0.01], mass: 0.1}\n", "part 'bad'", "'wing' is not a part class", 0},
      {"  - {name: bad, class: hub, mesh: nowhere.stl, mass: 0.1}\n", "part 'bad'", "nowhere.stl' not found", 0},
      {"  - {name: bad, class: hub, shape: cone, size: [0.01, 0.01, 0.01], mass: 0.1}\n", "part 'bad'", "'cone' is not box", 0},
      {"  - {name: bad, class: gear, shape: capsule, radius: 0.01, length: 0.1, mass: 0.1}\n", "part 'bad'", "leg index", 0},
      {"  - {name: bad, class: motor, arm: 7, shape: cylinder, radius: 0.01, length: 0.01, mass: 0.1}\n", "part 'bad'", "'7' is not an index", 0},
      {"  - {name: bad, class: hub, shape: box, size: [0.01, 0.01], mass: 0.1}\n", "part 'bad'", "key 'size'", 0},
      {"  - {name: bad, class: hub, shape: box, size: [0.01, 0.01, 0.01], mass: 0.1, colour: red}\n", "part 'bad'", "key 'colour': unknown", 0},
      {"", "arm set 3 has no motor", "DR_NARM", 1},
      {"  - {name: m0, class: hub, shape: box, size: [0.01, 0.01, 0.01], mass: 0.1}\n", "part 'm0'", "a second part of this name", 0},
      {"  - {name: bad, class: hub, shape: box, size: [0.01, 0.01, 0.01], mass: 0.1, inertia: [1, 1, 5]}\n", "part 'bad'", "sum of the other two", 0},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char text[8192];
    snprintf(text, sizeof text, "%s%s%s%s", head, arms, cases[i].no_m3 ? "" : m3, cases[i].extra);
    write_file("veh_bad.yaml", text);
    remove("veh_bad.json");
    int st = run("trial --set rig.vehicle=veh_bad.yaml -o veh_bad.json", 1);
    struct stat sb;
    int written = stat("veh_bad.json", &sb) == 0;
    fprintf(stderr, "   [%d] %s", st, out);
    ENSURE(st == 2 && !written);
    ENSURE(strstr(out, "veh_bad.yaml") != NULL);
    ENSURE(strstr(out, cases[i].needle1) != NULL && strstr(out, cases[i].needle2) != NULL);
  }
  /* no parts at all: nothing can touch the ground; a device of none is not in this build */
  write_file("veh_bad.yaml", "vehicle: nothing\nparts: []\n");
  ENSURE(run("rig --set rig.vehicle=veh_bad.yaml", 1) == 2 && strstr(out, "cannot touch the ground"));
  write_file("veh_bad.yaml", "device: none\nparts: []\n");
  ENSURE(run("rig --set rig.vehicle=veh_bad.yaml", 1) == 2 && strstr(out, "device") && strstr(out, "not supported"));
  ENSURE(run("rig --set rig.vehicle=veh_missing.yaml", 1) == 2 && strstr(out, "veh_missing.yaml") && strstr(out, "No such file"));
  /* a compliant gear needs its four legs */
  char text[8192];
  snprintf(text, sizeof text, "%s%s%s", head, arms, m3);
  write_file("veh_bad.yaml", text);
  ENSURE(run("rig --set rig.vehicle=veh_bad.yaml", 1) == 0);
  ENSURE(run("rig --set rig.vehicle=veh_bad.yaml --set gear.model=compliant", 1) == 2 && strstr(out, "needs 4 legs"));
  /* a compliant leg strokes along its axis (phys_leg.cpp): four legs lying flat (rolled 90 deg)
     are refused, rigid they run; upright (as given, or splayed 30 deg) they run */
  for (int tilt = 0; tilt < 3; tilt++) {
    static const char *const roll[] = {"90", "0", "30"};
    snprintf(text, sizeof text, "%s%s%s", head, arms, m3);
    for (int i = 0; i < 4; i++)
      snprintf(text + strlen(text), sizeof text - strlen(text),
               "  - {name: leg%d, class: gear, leg: %d, shape: capsule, radius: 0.005, length: 0.06, mass: 0.01, "
               "xyz: [%s0.06, %s0.06, -0.06], rpy: [%s%s, 0, 0]}\n", i, i, i == 1 || i == 2 ? "-" : "", i >= 2 ? "-" : "",
               i >= 2 ? "-" : "", roll[tilt]); /* splayed out to either side: mirror-symmetric */
    write_file("veh_bad.yaml", text);
    int st = run("rig --set rig.vehicle=veh_bad.yaml --set gear.model=compliant", 1);
    fprintf(stderr, "   legs rolled %s deg, compliant: exit %d %s%s", roll[tilt], st, st ? out : "", st ? "" : "\n");
    ENSURE(st == (tilt == 0 ? 2 : 0));
    if (tilt == 0) ENSURE(strstr(out, "veh_bad.yaml") && strstr(out, "part 'leg0'") && strstr(out, "cannot stroke"));
    ENSURE(run("rig --set rig.vehicle=veh_bad.yaml", 1) == 0);
  }
}

/* the shipped 5-inch racer: its part masses add up, the device rides on top, a drop runs */
static void racer5_ships(void) {
  char text[1200];
  snprintf(text, sizeof text, "include: %s/config/rig/racer5-keys.yaml\n", src_dir());
  write_file("veh_r5.yaml", text);
  ENSURE(run("rig -c veh_r5.yaml", 1) == 0);
  /* hub 0.120 + arms 4 x 0.012 + motors 4 x 0.037 + guide 0.012; carriages 2 x 0.035, pack 0.18 */
  ENSURE(strstr(out, "frame      mass 0.3280 kg") != NULL && strstr(out, "total mass 0.5780 kg") != NULL);
  ENSURE(strstr(out, "racer5.yaml") != NULL);
  ENSURE(run("trial -c veh_r5.yaml --set release.height=5 --set release.roll=30 --json", 0) == 0);
  ENSURE(strstr(out, "\"status\":\"ok\"") != NULL);
}

/* a campaign stores the vehicle's absolute path: a replay from another directory finds it and
 * reproduces the trial bit for bit; a text key cannot be dispersed */
static void campaign_and_replay(void) {
  char text[1500], cwd[1024], cmd[4096];
  snprintf(text, sizeof text,
           "include: %s/config/rig/racer5-keys.yaml\nrelease: {height: 4}\ncampaign: {trials: 4, seed: 3}\n"
           "dispersions:\n  release.roll: uniform(-60, 60)\n  battery.mass: uniform(0.15, 0.2)\n", src_dir());
  write_file("veh_camp.yaml", text);
  remove("veh_camp.h5");
  ENSURE(run("campaign -c veh_camp.yaml -o veh_camp.h5", 1) == 0);
  ENSURE(getcwd(cwd, sizeof cwd) != NULL);
  const char *bin = getenv("DROPRIG_BIN");
  snprintf(cmd, sizeof cmd, "cd / && %s replay %s/veh_camp.h5 --trial 3 > %s/veh_out.txt 2>&1", bin ? bin : "droprig", cwd, cwd);
  int st = system(cmd);
  FILE *f = fopen("veh_out.txt", "r");
  size_t n = f ? fread(out, 1, sizeof out - 1, f) : 0;
  out[n] = '\0';
  if (f) fclose(f);
  fprintf(stderr, "   %s", out);
  ENSURE(WIFEXITED(st) && WEXITSTATUS(st) == 0 && strstr(out, "reproduced bit for bit"));
  write_file("veh_camp_bad.yaml", "campaign: {trials: 2, seed: 1}\ndispersions:\n  rig.vehicle: uniform(0, 1)\n");
  remove("veh_camp_bad.h5");
  struct stat sb;
  ENSURE(run("campaign -c veh_camp_bad.yaml -o veh_camp_bad.h5", 1) == 2 && strstr(out, "a text key cannot be dispersed") &&
         stat("veh_camp_bad.h5", &sb) != 0);
}

/* droprig with args, stderr after stdout in out (vf_fuzz_rig) */
static int run_rig(const char *args) { return run(args, 1); }

/* seeded mutations of quad7-parts.yaml (vehicle_fuzz.h): exit 0 or 2 naming the file, never a signal */
static void fuzzed_part_lists(void) {
  char path[1200];
  snprintf(path, sizeof path, "%s/config/rig/quad7-parts.yaml", src_dir());
  vf_fuzz_rig(path, 0x2545F4914F6CDD1Dull, "veh_fuzz.yaml", "rig.vehicle", run_rig, out);
}

int main(void) {
  RUN_TEST(fuzzed_part_lists);
  RUN_TEST(campaign_and_replay);
  RUN_TEST(racer5_ships);
  RUN_TEST(quad7_file_is_the_builtin);
  RUN_TEST(parts_sum_by_parallel_axis);
  RUN_TEST(trial_json_is_identical);
  RUN_TEST(path_relative_to_the_naming_file);
  RUN_TEST(bad_vehicle_files);
  return TEST_SUMMARY();
}
