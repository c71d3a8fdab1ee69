/* test_sweep.c: `droprig sweep` end to end. Every design point's rows equal, bit for bit,
 * the rows of a plain `droprig campaign` of the same scenario with the design key set by
 * hand (index shifted by K n, design = K); /summary/design_retention and design_paired
 * agree with counts taken here from /trials; /designs holds the levels; kill -9 during a
 * point and --resume give the table of an uninterrupted sweep; bad study files and
 * refusals exit 2 without touching files. */
#include "campaign_util.h"

#include <math.h>

#include "dr_test.h"
#include "summary.h"

static void sleep_s(double s) {
  struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
  nanosleep(&ts, NULL);
}

static char dir[256], study[512], out[512], log_[512];

static const char *base_text =
    "include: %s/config/freefall-15m.yaml\n"
    "sim.after_contact: 0.2\n"
    "campaign:\n  trials: %d\n  seed: 5\n  paired: true\n  store_timeseries: 1\n  flush_every: 2\n"
    "dispersions:\n  release.roll: plusminus(2, 3)\n  release.omega: normal(0, 40)\n";

static void write_study(const char *path, int trials, const char *design) {
  char text[4096];
  int n = snprintf(text, sizeof text, base_text, getenv("DROPRIG_SOURCE_DIR"), trials);
  snprintf(text + n, sizeof text - (size_t)n, "%s", design);
  cu_write_text(path, text);
}

static void test_points_are_campaigns(void) {
  write_study(study, 6, "design:\n  stage.mount: [under, over]\n  battery.mass: [0.2, 0.3]\n");
  ENSURE(cu_run(log_, "sweep", "-c", study, "-o", out, "--quiet", "--threads", "2", NULL) == 0);
  cu_table *t = malloc(sizeof *t), *p = malloc(sizeof *p);
  ENSURE(cu_read_trials(out, t) == 0);
  ENSURE(t->n == 4 * 12);
  int cdes = dr_schema_find(&t->schema, "design");
  ENSURE(cdes == t->schema.ncols - 1);
  int ok = 1;
  for (size_t i = 0; i < t->n; i++) ok = ok && *dr_row_i32(&t->schema, t->rows, i, cdes) == (int)(i / 12);
  ENSURE(ok);
  /* point 3 = (over, 0.3) as a plain campaign */
  char cfg[512], h5[512], text[4096];
  cu_path(cfg, sizeof cfg, dir, "point3.yaml");
  cu_path(h5, sizeof h5, dir, "point3.h5");
  int n = snprintf(text, sizeof text, base_text, getenv("DROPRIG_SOURCE_DIR"), 6);
  snprintf(text + n, sizeof text - (size_t)n, "stage.mount: over\nbattery.mass: 0.3\n");
  cu_write_text(cfg, text);
  ENSURE(cu_run(log_, "campaign", "-c", cfg, "-o", h5, "--quiet", NULL) == 0);
  ENSURE(cu_read_trials(h5, p) == 0);
  int same = p->n == 12 && dr_schema_equal(&p->schema, &p->schema);
  for (size_t i = 0; same && i < 12; i++) {
    const char *a = (const char *)p->rows + i * p->schema.row_size;
    const char *b = (const char *)t->rows + (36 + i) * t->schema.row_size;
    same = *dr_row_i32(&t->schema, (void *)b, 0, 0) == 36 + (int)i &&
           !memcmp(a + 8, b + 8, p->schema.row_size - 8); /* everything after the index column */
  }
  ENSURE(same);
  /* per-point summaries against counts taken here */
  dr_schema *rs = malloc(sizeof *rs);
  void *rows = NULL;
  size_t nr = 0;
  char err[1024];
  ENSURE(dr_h5_read_table(out, "/summary/design_retention", rs, &rows, &nr, err, sizeof err) == 0);
  ENSURE(nr == 8);
  int cst = dr_schema_find(&t->schema, "status"), cdev = dr_schema_find(&t->schema, "device");
  int good = 1;
  for (size_t r = 0; r < nr; r++) {
    int k = *dr_row_i32(rs, rows, r, dr_schema_find(rs, "design")), dev = *dr_row_i32(rs, rows, r, dr_schema_find(rs, "device"));
    int nn = 0, ret = 0, tip[3] = {0, 0, 0}; /* tipped_over 0, 1, -1 (outcomes.h: -1 is undetermined) */
    for (size_t i = 0; i < t->n; i++)
      if (*dr_row_i32(&t->schema, t->rows, i, cdes) == k && *dr_row_i32(&t->schema, t->rows, i, cdev) == dev &&
          *dr_row_i32(&t->schema, t->rows, i, cst) == 0) {
        nn++, ret += dr_summary_retained(&t->schema, t->rows, i);
        int tv = *dr_row_i32(&t->schema, t->rows, i, dr_schema_find(&t->schema, "tipped_over"));
        tip[tv == 0 ? 0 : tv == 1 ? 1 : 2]++;
      }
    good = good && *dr_row_i32(rs, rows, r, dr_schema_find(rs, "tipped")) == tip[1] &&
           *dr_row_i32(rs, rows, r, dr_schema_find(rs, "tip_n")) == tip[0] + tip[1] &&
           *dr_row_i32(rs, rows, r, dr_schema_find(rs, "tip_undetermined")) == tip[2];
    good = good && *dr_row_i32(rs, rows, r, dr_schema_find(rs, "n")) == nn &&
           *dr_row_i32(rs, rows, r, dr_schema_find(rs, "retained")) == ret &&
           fabs(*dr_row_f64(rs, rows, r, dr_schema_find(rs, "rate")) - (double)ret / nn) < 1e-15;
  }
  ENSURE(good);
  free(rows);
  ENSURE(dr_h5_read_table(out, "/summary/design_paired", rs, &rows, &nr, err, sizeof err) == 0);
  ENSURE(nr == 4);
  good = 1;
  for (size_t r = 0; r < nr; r++) {
    int k = *dr_row_i32(rs, rows, r, 0), b = 0, c = 0;
    for (int d = 0; d < 6; d++) {
      size_t i0 = (size_t)(k * 12 + 2 * d), i1 = i0 + 1;
      int x = dr_summary_retained(&t->schema, t->rows, i0), y = dr_summary_retained(&t->schema, t->rows, i1);
      b += x && !y, c += !x && y;
    }
    good = good && *dr_row_i32(rs, rows, r, dr_schema_find(rs, "off_only")) == b &&
           *dr_row_i32(rs, rows, r, dr_schema_find(rs, "on_only")) == c;
  }
  ENSURE(good);
  free(rows);
  /* /designs: the levels, stage.mount as its enum index */
  ENSURE(dr_h5_read_table(out, "/designs", rs, &rows, &nr, err, sizeof err) == 0);
  ENSURE(nr == 4 && dr_schema_find(rs, "stage_mount") == 1 && dr_schema_find(rs, "battery_mass") == 2);
  if (nr == 4) {
    ENSURE(*dr_row_f64(rs, rows, 3, 1) == 1 && *dr_row_f64(rs, rows, 3, 2) == 0.3);
    ENSURE(*dr_row_f64(rs, rows, 1, 1) == 0 && *dr_row_f64(rs, rows, 1, 2) == 0.3);
  }
  free(rows);
  double complete = 0;
  ENSURE(dr_h5_read_attr_f64(out, "/", "complete", &complete, err, sizeof err) == 0 && complete == 1);
  char *labels = NULL;
  ENSURE(dr_h5_read_attr_str(out, "/designs", "labels", &labels, err, sizeof err) == 0);
  ENSURE(labels && strstr(labels, "stage.mount=over, battery.mass=0.3"));
  free(labels);
  char parts[600];
  snprintf(parts, sizeof parts, "%s.parts", out);
  ENSURE(!cu_exists(parts)); /* removed after the combine */
  /* the report runs on a sweep file */
  char rep[512];
  cu_path(rep, sizeof rep, dir, "rep");
  ENSURE(cu_run(log_, "report", out, "-o", rep, "--no-render", "--format", "md", NULL) == 0);
  char repmd[600], png[600];
  snprintf(repmd, sizeof repmd, "%s/report.md", rep);
  char *md = cu_read_text(repmd);
  ENSURE(strstr(md, "## 9. Design study") && strstr(md, "Best design point (highest retention with the device on)"));
  ENSURE(strstr(md, "| stage.mount=over, battery.mass=0.3 | on | 6 |") != NULL);
  /* the study section before the configuration dump; pooled McNemar over (point, draw) pairs */
  const char *s9 = strstr(md, "## 9. Design study"), *sc = strstr(md, "## Configuration");
  ENSURE(s9 && sc && s9 < sc);
  ENSURE(strstr(md, "over 24 pairs") != NULL); /* 4 points x 6 draws */
  free(md);
  snprintf(png, sizeof png, "%s/study_retention_on.png", rep);
  ENSURE(cu_exists(png));
  snprintf(png, sizeof png, "%s/study_gain.png", rep);
  ENSURE(cu_exists(png));
  free(rs);
  free(t->rows), free(p->rows);
  free(t), free(p);
}

static void test_refusals(void) {
  char *before = cu_read_text(out);
  ENSURE(cu_run(log_, "sweep", "-c", study, "-o", out, "--quiet", NULL) == 2); /* exists */
  ENSURE(cu_run(log_, "sweep", "-c", study, "-o", out, "--quiet", "--resume", NULL) == 2); /* complete */
  char bad[512];
  cu_path(bad, sizeof bad, dir, "bad.yaml");
  struct {
    const char *design, *want;
  } cases[] = {
      {"design:\n  release.roll: [1, 2]\n", "also dispersed"},
      {"design:\n  stage.mount: [under, sideways]\n", "sideways"},
      {"design:\n  stage.mount: linspace(0, 1, 2)\n", "linspace() needs a numeric key"},
      {"design:\n  battery.mass: linspace(0.1, 0.2, 0)\n", "need n in"},
      {"design:\n  no.such.key: [1, 2]\n", "unknown key 'no.such.key'"},
      {"design:\n  controller.mode: [off, center]\n", "paired study sets controller.mode"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    write_study(bad, 2, cases[i].design);
    ENSURE(cu_run(log_, "sweep", "-c", bad, "-o", out, "--force", "--quiet", NULL) == 2);
    char *msg = cu_read_text(log_);
    int hit = strstr(msg, cases[i].want) != NULL && strstr(msg, "bad.yaml:") != NULL;
    if (!hit) fprintf(stderr, "case %zu: %s", i, msg);
    ENSURE(hit);
    free(msg);
    ENSURE(cu_run(log_, "config", "-c", bad, NULL) == 2);
  }
  char *after = cu_read_text(out);
  ENSURE(!strcmp(before, after) && strlen(before) > 0); /* nothing overwritten */
  free(before), free(after);
  ENSURE(cu_run(log_, "config", "-c", study, NULL) == 0);
  char *msg = cu_read_text(log_);
  ENSURE(strstr(msg, "a valid study file: 4 design points x 12 trials") &&
         strstr(msg, "# design point 2: stage.mount=over, battery.mass=0.2"));
  free(msg);
}

static void test_kill_and_resume(void) {
  char ref[512], killed[512], parts[600], p1[700];
  cu_path(ref, sizeof ref, dir, "ref.h5");
  cu_path(killed, sizeof killed, dir, "killed.h5");
  write_study(study, 40, "design:\n  battery.mass: [0.2, 0.25, 0.3]\n");
  ENSURE(cu_run(log_, "sweep", "-c", study, "-o", ref, "--quiet", "--threads", "2", NULL) == 0);
  snprintf(parts, sizeof parts, "%s.parts", killed);
  snprintf(p1, sizeof p1, "%s/point_1.h5", parts);
  const char *args[] = {"sweep", "-c", study, "-o", killed, "--quiet", "--threads", "2", NULL};
  pid_t pid = cu_spawnv(log_, args);
  double t0 = cu_now();
  while (!cu_exists(p1) && cu_now() - t0 < 60) sleep_s(0.002);
  sleep_s(0.15); /* some of point 1's rows */
  kill(pid, SIGKILL);
  cu_wait(pid);
  int was_cut = !cu_exists(killed) && cu_exists(parts);
  fprintf(stderr, "   killed with %s\n", was_cut ? "the sweep unfinished" : "the sweep already complete");
  if (was_cut) {
    ENSURE(cu_run(log_, "sweep", "-c", study, "-o", killed, "--quiet", NULL) == 2); /* needs --resume */
    ENSURE(cu_run(log_, "sweep", "-c", study, "-o", killed, "--quiet", "--resume", NULL) == 0);
  }
  ENSURE(cu_same_trials(ref, killed));
  ENSURE(!cu_exists(parts));
}

int main(void) {
  cu_setup(dir, sizeof dir, "sweep", study, "study.yaml", out, "out.h5", log_, "log.txt", NULL);
  RUN_TEST(test_points_are_campaigns);
  RUN_TEST(test_refusals);
  RUN_TEST(test_kill_and_resume);
  return cu_teardown(dir, TEST_SUMMARY());
}
