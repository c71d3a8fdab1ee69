/* test_campaign_stored.c: the campaign keys are one list (DR_CAMPAIGN_KEYS) and the stored
 * campaign is read back through the campaign file's own reader; files written by main before
 * that list (77596ca) still replay, resume and merge.
 *  - campaign_resolved written for four campaign files equals, byte for byte, the text main
 *    wrote for them (pinned below): --resume and merge compare it byte for byte
 *  - a file holding main's texts and half of the rows is resumed to the table one fresh run
 *    writes; two such shard files merge to it; replay reproduces a trial of it
 *  - dr_campaign_load_stored gives every key of the table the value the campaign file gave
 *    it (the fixture sets every key away from its default: a new key must be added here)
 *  - a file whose texts lack keys added since (at their defaults in this run) resumes and
 *    merges; a stored value that differs is refused
 *  - errors in a stored text name the attribute and its line; `include:` is refused */
#include "campaign_util.h"

#include <droprig/droprig.h>

#include "campaign.h"
#include "dr_test.h"

static char dir[256], log_path[512];

typedef struct fixture {
  const char *name;
  const char *yaml;      /* campaign file */
  const char *main_text; /* campaign_resolved main wrote for it */
} fixture;

/* fixture 0 sets every campaign key away from its default */
static const fixture fixtures[] = {
    {"all_keys",
     "sim.after_contact: 0.1\n"
     "release.height: 1.2\n"
     "campaign:\n"
     "  trials: 2\n"
     "  seed: 18446744073709551615\n"
     "  sampling: lhs\n"
     "  paired: true\n"
     "  device_mode: center\n"
     "  store_timeseries: [3, 0]\n"
     "  flush_every: 3\n"
     "dispersions:\n"
     "  release.roll: uniform(-3, 3)\n"
     "  release.omega.y: normal(0, 2)\n"
     "  ground.enabled: choice([true, false])\n"
     "  rig.mass_scale: truncnormal(1, 0.05, 0.9, 1.1)\n",
     "# effective campaign settings and dispersions of this file (replay and merge read them)\n"
     "campaign.trials: 2\n"
     "campaign.seed: 18446744073709551615\n"
     "campaign.sampling: lhs\n"
     "campaign.paired: true\n"
     "campaign.device_mode: center\n"
     "campaign.store_timeseries: [3, 0]\n"
     "campaign.flush_every: 3\n"
     "dispersions.release.roll: uniform(-3, 3)\n"
     "dispersions.release.omega.y: normal(0, 2)\n"
     "dispersions.ground.enabled: choice([true, false])\n"
     "dispersions.rig.mass_scale: truncnormal(1, 0.05, 0.9, 1.1)\n"},
    {"saltelli",
     "sim.after_contact: 0.1\n"
     "campaign:\n"
     "  trials: 3\n"
     "  sampling: saltelli\n"
     "  store_timeseries: all\n"
     "dispersions:\n"
     "  release.roll: uniform(-3, 3)\n"
     "  release.pitch: plusminus(1, 2)\n",
     "# effective campaign settings and dispersions of this file (replay and merge read them)\n"
     "campaign.trials: 3\n"
     "campaign.seed: 1\n"
     "campaign.sampling: saltelli\n"
     "campaign.paired: false\n"
     "campaign.device_mode: roll_pitch\n"
     "campaign.store_timeseries: all\n"
     "campaign.flush_every: 8\n"
     "dispersions.release.roll: uniform(-3, 3)\n"
     "dispersions.release.pitch: plusminus(1, 2)\n"},
    {"defaults", "campaign: {trials: 5}\n",
     "# effective campaign settings and dispersions of this file (replay and merge read them)\n"
     "campaign.trials: 5\n"
     "campaign.seed: 1\n"
     "campaign.sampling: random\n"
     "campaign.paired: false\n"
     "campaign.device_mode: roll_pitch\n"
     "campaign.store_timeseries: 0\n"
     "campaign.flush_every: 8\n"},
    /* quoted values kept as written: a list written as a string, spaces in a distribution */
    {"odd",
     "campaign:\n"
     "  trials: 100000000\n"
     "  seed: 0\n"
     "  paired: yes\n"
     "  device_mode: roll_only\n"
     "  store_timeseries: \"[4,2]\"\n"
     "  flush_every: 1000000\n"
     "dispersions:\n"
     "  release.roll: \"uniform( -3 ,3 )\"\n"
     "  controller.law: constant(map)\n",
     "# effective campaign settings and dispersions of this file (replay and merge read them)\n"
     "campaign.trials: 100000000\n"
     "campaign.seed: 0\n"
     "campaign.sampling: random\n"
     "campaign.paired: true\n"
     "campaign.device_mode: roll_only\n"
     "campaign.store_timeseries: [4,2]\n"
     "campaign.flush_every: 1000000\n"
     "dispersions.release.roll: uniform( -3 ,3 )\n"
     "dispersions.controller.law: constant(map)\n"},
};
#define NFIX ((int)(sizeof fixtures / sizeof fixtures[0]))

static dr_campaign *load_fixture(int i, char *path, size_t n) {
  char name[64], err[2048];
  snprintf(name, sizeof name, "%s.yaml", fixtures[i].name);
  cu_path(path, n, dir, name);
  cu_write_text(path, fixtures[i].yaml);
  dr_campaign *c = NULL;
  if (dr_campaign_load(path, NULL, &c, err, sizeof err) != 0) fprintf(stderr, "  %s: %s\n", fixtures[i].name, err);
  return c;
}

/* a campaign file as main wrote it: its meta and texts (cfg_text NULL: c's), the rows of the
 * listed indices (run here), no `complete` attribute (unfinished); shard "K/N" or NULL */
static int write_file(const char *path, const dr_campaign *c, const char *cfg_text, const char *camp_text,
                      const char *shard, const int *idx, int n) {
  char err[2048];
  dr_h5_meta meta = {dr_version(), c->config_yaml, c->seed, c->n_trials, shard, NULL};
  dr_h5 *h = NULL;
  if (dr_h5_create(path, 1, &meta, &c->schema, &h, err, sizeof err) != 0) {
    fprintf(stderr, "  %s: %s\n", path, err);
    return -1;
  }
  int rc = dr_h5_write_attr_str(h, "/", "config_resolved", cfg_text ? cfg_text : c->config_resolved, err, sizeof err) ||
           dr_h5_write_attr_str(h, "/", "campaign_resolved", camp_text, err, sizeof err);
  void *row = malloc(c->schema.row_size);
  for (int i = 0; i < n && rc == 0; i++) {
    char terr[1024];
    rc = dr_campaign_run_trial(c, idx[i], row, NULL, NULL, terr, sizeof terr) != 0 ||
         dr_h5_append(h, row, 1, err, sizeof err) != 0;
  }
  free(row);
  if (rc == 0) rc = dr_h5_finish(h, err, sizeof err);
  else dr_h5_close(h);
  if (rc) fprintf(stderr, "  %s: %s\n", path, err);
  return rc ? -1 : 0;
}

static int write_main_file(const char *path, const dr_campaign *c, const char *camp_text, const char *shard,
                           const int *idx, int n) {
  return write_file(path, c, NULL, camp_text, shard, idx, n);
}

/* the writer still writes main's bytes */
static void test_writer_matches_main(void) {
  for (int i = 0; i < NFIX; i++) {
    char path[512];
    dr_campaign *c = load_fixture(i, path, sizeof path);
    ENSURE(c != NULL);
    if (!c) continue;
    ENSURE(!strcmp(c->campaign_resolved, fixtures[i].main_text));
    if (strcmp(c->campaign_resolved, fixtures[i].main_text))
      fprintf(stderr, "  %s: campaign_resolved is\n%s", fixtures[i].name, c->campaign_resolved);
    dr_campaign_free(c);
  }
}

#define SAME_INT(x, y) ((x) == (y))
#define SAME_U64(x, y) ((x) == (y))
#define SAME_BOOL(x, y) ((x) == (y))
#define SAME_CHOICE(x, y) ((x) == (y))
#define SAME_SPECENUM(x, y) ((x) == (y))
#define SAME_TS(x, y) 1 /* the text may be respelled ("[4,2]" read as a list): ts_* below */

/* number of campaign keys with different values in a and b, each named on stderr when loud */
static int count_differences(const dr_campaign *a, const dr_campaign *b, int loud) {
  int n = 0;
#define DIFF_KEY(name, field, kind, def, lo, hi, choices, unit, doc)                                \
  if (!SAME_##kind(a->field, b->field) || (DR_CAMPAIGN_KIND_##kind == DR_CAMPAIGN_KIND_TS &&        \
                                           (a->ts_first != b->ts_first || a->ts_n != b->ts_n ||     \
                                            (a->ts_n && memcmp(a->ts_list, b->ts_list,              \
                                                               (size_t)a->ts_n * sizeof(int)))))) { \
    n++;                                                                                            \
    if (loud) fprintf(stderr, "  campaign.%s differs\n", #name);                                    \
  }
  DR_CAMPAIGN_KEYS(DIFF_KEY)
#undef DIFF_KEY
  return n;
}

/* the stored texts read back to the campaign the file was loaded from */
static void test_stored_reads_back(void) {
  char path[512], h5[512], err[2048];
  dr_campaign *def = NULL;
  int nk;
  dr_campaign_keys(&nk);
  ENSURE(nk == DR_CAMPAIGN_NKEYS && nk >= 7);
  for (int i = 0; i < NFIX; i++) {
    dr_campaign *c = load_fixture(i, path, sizeof path), *s = NULL;
    ENSURE(c != NULL);
    if (!c) continue;
    cu_path(h5, sizeof h5, dir, "stored.h5");
    ENSURE(write_main_file(h5, c, fixtures[i].main_text, NULL, NULL, 0) == 0);
    ENSURE(dr_campaign_load_stored(h5, &s, err, sizeof err) == 0);
    if (!s) {
      fprintf(stderr, "  %s: %s\n", fixtures[i].name, err);
      dr_campaign_free(c);
      continue;
    }
    ENSURE(count_differences(c, s, 1) == 0);
    ENSURE(s->draws == c->draws && s->n_trials == c->n_trials);
    ENSURE(!strcmp(s->campaign_resolved, fixtures[i].main_text)); /* kept verbatim */
    ENSURE(!strcmp(s->config_resolved, c->config_resolved));
    ENSURE(s->disp.n == c->disp.n && s->disp.ndims == c->disp.ndims);
    for (int d = 0; d < c->disp.n && d < s->disp.n; d++) ENSURE(!strcmp(s->disp.d[d].text, c->disp.d[d].text));
    const char *diff = NULL;
    ENSURE(dr_spec_equal(&s->base, &c->base, &diff));
    for (int t = 0; t < 3; t++) { /* the same trials: spec and draws */
      dr_spec a, b;
      double va[DR_DISP_MAX * 3], vb[DR_DISP_MAX * 3];
      ENSURE(dr_campaign_trial_spec(c, t, &a, va, err, sizeof err) == 0);
      ENSURE(dr_campaign_trial_spec(s, t, &b, vb, err, sizeof err) == 0);
      ENSURE(dr_spec_equal(&a, &b, &diff));
      ENSURE(memcmp(va, vb, (size_t)c->disp.ndims * sizeof va[0]) == 0);
    }
    if (i == 0) { /* fixture 0 sets every key of the table away from its default */
      def = load_fixture(2, path, sizeof path);
      ENSURE(def && count_differences(c, def, 0) == DR_CAMPAIGN_NKEYS);
      for (int k = 0; k < nk; k++) {
        char line[128];
        snprintf(line, sizeof line, "\n  %s: ", dr_campaign_keys(NULL)[k].name);
        ENSURE(strstr(fixtures[0].yaml, line) != NULL);
      }
    }
    if (i == 3) ENSURE(s->ts_n == 2 && s->ts_list[0] == 2 && s->ts_list[1] == 4);
    dr_campaign_free(s);
    dr_campaign_free(c);
  }
  dr_campaign_free(def);
}

/* a file main wrote with half of its rows: resume, merge, replay */
static void test_main_file_resumes_and_merges(void) {
  char path[512], ref[512], part[512], sh0[512], sh1[512], merged[512];
  dr_campaign *c = load_fixture(0, path, sizeof path);
  ENSURE(c != NULL && c->n_trials == 4);
  if (!c) return;
  cu_path(ref, sizeof ref, dir, "ref.h5");
  cu_path(part, sizeof part, dir, "main_partial.h5");
  cu_path(sh0, sizeof sh0, dir, "main_shard0.h5");
  cu_path(sh1, sizeof sh1, dir, "main_shard1.h5");
  cu_path(merged, sizeof merged, dir, "merged.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", path, "-o", ref, "--threads", "1", "--quiet", NULL) == 0);
  const int half[] = {0, 2}, odd[] = {1, 3};
  ENSURE(write_main_file(part, c, fixtures[0].main_text, NULL, half, 2) == 0);
  ENSURE(cu_distinct_rows(part) == 2);
  ENSURE(cu_run(log_path, "campaign", "-c", path, "-o", part, "--resume", "--threads", "1", "--quiet", NULL) == 0);
  if (!cu_same_trials(part, ref)) {
    char *msg = cu_read_text(log_path);
    fprintf(stderr, "  resume: %s", msg);
    free(msg);
    ENSURE(0);
  }
  ENSURE(write_main_file(sh0, c, fixtures[0].main_text, "0/2", half, 2) == 0);
  ENSURE(write_main_file(sh1, c, fixtures[0].main_text, "1/2", odd, 2) == 0);
  ENSURE(cu_run(log_path, "merge", sh0, sh1, "-o", merged, NULL) == 0);
  ENSURE(cu_same_trials(merged, ref));
  ENSURE(cu_run(log_path, "replay", sh1, "--trial", "3", NULL) == 0);
  char *msg = cu_read_text(log_path);
  ENSURE(strstr(msg, "reproduced bit for bit") != NULL);
  free(msg);
  dr_campaign_free(c);
}

/* text without its line that starts with `prefix` (malloc'd) */
static char *drop_line(const char *text, const char *prefix) {
  char *out = malloc(strlen(text) + 1), *o = out;
  for (const char *p = text; *p;) {
    const char *eol = strchr(p, '\n');
    size_t n = eol ? (size_t)(eol - p) + 1 : strlen(p);
    if (strncmp(p, prefix, strlen(prefix)) != 0) memcpy(o, p, n), o += n;
    p += n;
  }
  *o = '\0';
  return out;
}

/* a file of an older droprig, whose texts lack keys added since (at their defaults here),
 * resumes and merges; a stored value that differs is still refused */
static void test_older_file_lacking_keys(void) {
  char path[512], ref[512], part[512], sh0[512], sh1[512], merged[512];
  dr_campaign *c = load_fixture(2, path, sizeof path); /* every key at its default */
  ENSURE(c != NULL && c->n_trials == 5);
  if (!c) return;
  cu_path(ref, sizeof ref, dir, "ref5.h5");
  cu_path(part, sizeof part, dir, "older.h5");
  cu_path(sh0, sizeof sh0, dir, "older_shard0.h5");
  cu_path(sh1, sizeof sh1, dir, "older_shard1.h5");
  cu_path(merged, sizeof merged, dir, "merged5.h5");
  char *camp = drop_line(fixtures[2].main_text, "campaign.flush_every:");
  char *cfg = drop_line(c->config_resolved, "release.height:");
  ENSURE(strlen(camp) < strlen(fixtures[2].main_text) && strlen(cfg) < strlen(c->config_resolved));
  ENSURE(cu_run(log_path, "campaign", "-c", path, "-o", ref, "--threads", "1", "--quiet", NULL) == 0);
  const int some[] = {0, 3}, rest[] = {1, 2, 4};
  ENSURE(write_file(part, c, cfg, camp, NULL, some, 2) == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", path, "-o", part, "--resume", "--threads", "1", "--quiet", NULL) == 0);
  ENSURE(cu_same_trials(part, ref));
  ENSURE(write_file(sh0, c, cfg, camp, NULL, some, 2) == 0);
  ENSURE(write_main_file(sh1, c, fixtures[2].main_text, NULL, rest, 3) == 0);
  ENSURE(cu_run(log_path, "merge", sh0, sh1, "-o", merged, NULL) == 0);
  ENSURE(cu_same_trials(merged, ref));
  /* a value that differs from this run's: refused, file untouched */
  char *camp9 = malloc(strlen(camp) + 64), *cfg3 = malloc(strlen(cfg) + 64);
  sprintf(camp9, "%scampaign.flush_every: 9\n", camp);
  sprintf(cfg3, "%srelease.height: 3\n", cfg);
  const char *bad[2][2] = {{cfg, camp9}, {cfg3, camp}};
  const char *which[2] = {"campaign_resolved", "config_resolved"};
  for (int k = 0; k < 2; k++) {
    ENSURE(write_file(part, c, bad[k][0], bad[k][1], NULL, some, 2) == 0);
    ENSURE(cu_run(log_path, "campaign", "-c", path, "-o", part, "--resume", "--quiet", NULL) == 2);
    char *msg = cu_read_text(log_path);
    ENSURE(strstr(msg, which[k]) != NULL && strstr(msg, "differs") != NULL);
    free(msg);
    ENSURE(cu_distinct_rows(part) == 2);
    ENSURE(write_file(sh0, c, bad[k][0], bad[k][1], NULL, some, 2) == 0);
    ENSURE(cu_run(log_path, "merge", sh0, sh1, "-o", merged, "--force", NULL) != 0);
    msg = cu_read_text(log_path);
    ENSURE(strstr(msg, which[k]) != NULL);
    free(msg);
  }
  free(camp9);
  free(cfg3);
  free(camp);
  free(cfg);
  dr_campaign_free(c);
}

/* a stored text with a bad key: the message names the attribute and the line */
static void expect_stored_error(const dr_campaign *c, const char *config_text, const char *camp_text,
                                const char *n1, const char *n2) {
  char h5[512], err[2048] = "";
  cu_path(h5, sizeof h5, dir, "bad.h5");
  ENSURE(write_file(h5, c, config_text, camp_text, NULL, NULL, 0) == 0);
  dr_campaign *s = NULL;
  int rc = dr_campaign_load_stored(h5, &s, err, sizeof err);
  ENSURE(rc != 0 && s == NULL);
  ENSURE(strstr(err, n1) != NULL);
  ENSURE(strstr(err, n2) != NULL);
  if (rc == 0 || !strstr(err, n1) || !strstr(err, n2)) fprintf(stderr, "  stored error: '%s'\n", err);
  dr_campaign_free(s);
}

static void test_stored_errors(void) {
  char path[512];
  dr_campaign *c = load_fixture(2, path, sizeof path);
  ENSURE(c != NULL);
  if (!c) return;
  const char *head = "# effective campaign settings and dispersions of this file (replay and merge read them)\n"
                     "campaign.trials: 5\n";
  char text[1024];
  snprintf(text, sizeof text, "%scampaign.trails: 3\n", head);
  expect_stored_error(c, NULL, text, "(attribute campaign_resolved):3:", "campaign.trails");
  snprintf(text, sizeof text, "%scampaign.flush_every: 0\n", head);
  expect_stored_error(c, NULL, text, "(attribute campaign_resolved):3:", "campaign.flush_every");
  snprintf(text, sizeof text, "%srelease.height: 3\n", head);
  expect_stored_error(c, NULL, text, "(attribute campaign_resolved):3:", "release.height");
  snprintf(text, sizeof text, "%sdispersions.release.roll: uniform(3, -3)\n", head);
  expect_stored_error(c, NULL, text, "(attribute campaign_resolved):3:", "not below");
  snprintf(text, sizeof text, "include: other.yaml\n%s", head);
  expect_stored_error(c, NULL, text, "(attribute campaign_resolved):1:", "include");
  snprintf(text, sizeof text, "%scampaign.seed: [1, 2\n", head);
  expect_stored_error(c, NULL, text, "(attribute campaign_resolved)", "YAML");
  expect_stored_error(c, "model: full  # -; doc\nrelease.hieght: 3  # m; doc\n", fixtures[2].main_text,
                      "(attribute config_resolved):2:", "release.hieght");
  dr_campaign_free(c);
}

int main(void) {
  cu_setup(dir, sizeof dir, "stored", log_path, "droprig.log", NULL);
  dr_h5_no_atexit();
  RUN_TEST(test_writer_matches_main);
  RUN_TEST(test_stored_reads_back);
  RUN_TEST(test_main_file_resumes_and_merges);
  RUN_TEST(test_older_file_lacking_keys);
  RUN_TEST(test_stored_errors);
  return cu_teardown(dir, TEST_SUMMARY());
}
