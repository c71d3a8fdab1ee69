/* test_campaign.c: `droprig campaign` end to end: thread-count determinism, shards +
 * merge == one run, replay reproduces rows, /summary Wilson intervals and counts, LHS
 * strata, paired trials sharing their draw, /timeseries selection. */
#include "campaign_util.h"

#include <math.h>

#include "dr_test.h"
#include "series.h"
#include "stats.h"

static char dir[256], cfg[512], lhs_cfg[512], log_path[512];

static const char *cfg_text =
    "# small paired campaign for the tests: short drops, short after-contact time\n"
    "sim.after_contact: 0.2\n"
    "campaign:\n"
    "  trials: 12\n"
    "  seed: 11\n"
    "  paired: true\n"
    "  device_mode: roll_pitch\n"
    "  store_timeseries: [0, 3, 17]\n"
    "  flush_every: 4\n"
    "dispersions:\n"
    "  release.height: choice([1.5, 2.5])\n"
    "  release.roll: uniform(-40, 40)\n"
    "  release.pitch: truncnormal(0, 20, -35, 35)\n"
    "  release.omega: normal(0, 5)\n"
    "  battery.mass: normal(0.20, 0.005)\n"
    "  ground.friction: uniform(0.4, 0.8)\n";

static const char *lhs_text =
    "sim.after_contact: 0.2\n"
    "release.height: 1.5\n"
    "campaign:\n"
    "  trials: 16\n"
    "  seed: 5\n"
    "  sampling: lhs\n"
    "dispersions:\n"
    "  release.roll: uniform(-3, 3)\n"
    "  release.yaw: uniform(-180, 180)\n"
    "  rig.mass_scale: uniform(0.9, 1.1)\n";

static void out_path(char *p, size_t n, const char *name) { cu_path(p, n, dir, name); }

static void test_determinism_threads(void) {
  char a[512], b[512];
  out_path(a, sizeof a, "t1.h5");
  out_path(b, sizeof b, "t2.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", a, "--threads", "1", "--quiet", NULL) == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", b, "--threads", "2", "--quiet", NULL) == 0);
  ENSURE(cu_same_trials(a, b));
  cu_table *t = malloc(sizeof *t);
  ENSURE(cu_read_trials(a, t) == 0);
  ENSURE(t->n == 24);
  /* column order of the contract */
  const char *first[] = {"index", "status", "draw", "device", "cfg_release_height", "cfg_controller_mode",
                         "p_release_height", "p_release_roll", "p_release_pitch", "p_release_omega_x",
                         "p_release_omega_y", "p_release_omega_z", "p_battery_mass", "p_ground_friction"};
  for (int i = 0; i < 14; i++) ENSURE(!strcmp(t->schema.cols[i].name, first[i]));
  ENSURE(dr_schema_find(&t->schema, "fall_time") == 14);
  ENSURE(dr_schema_find(&t->schema, "loads_gear_impulse") > 14);
  /* paired: trial 2d is device off, 2d+1 on, both with the draw's parameters */
  int cd = dr_schema_find(&t->schema, "draw"), cv = dr_schema_find(&t->schema, "device");
  int cm = dr_schema_find(&t->schema, "cfg_controller_mode"), cr = dr_schema_find(&t->schema, "p_release_roll");
  for (size_t i = 0; i + 1 < t->n; i += 2) {
    ENSURE(*dr_row_i32(&t->schema, t->rows, i, 0) == (int)i);
    ENSURE(*dr_row_i32(&t->schema, t->rows, i, cd) == (int)i / 2);
    ENSURE(*dr_row_i32(&t->schema, t->rows, i, cv) == 0 && *dr_row_i32(&t->schema, t->rows, i + 1, cv) == 1);
    ENSURE(*dr_row_i32(&t->schema, t->rows, i, cm) == 0 && *dr_row_i32(&t->schema, t->rows, i + 1, cm) == 3);
    ENSURE(*dr_row_f64(&t->schema, t->rows, i, cr) == *dr_row_f64(&t->schema, t->rows, i + 1, cr));
  }
  free(t->rows);
  free(t);
  /* /timeseries for exactly the listed trials */
  int *idx = NULL, n = 0;
  char err[1024];
  ENSURE(dr_h5_list_timeseries(a, &idx, &n, err, sizeof err) == 0);
  ENSURE(n == 3 && idx && idx[0] == 0 && idx[1] == 3 && idx[2] == 17);
  free(idx);
  dr_h5_timeseries ts;
  ENSURE(dr_h5_read_timeseries(a, 3, &ts, err, sizeof err) == 0);
  ENSURE(ts.nchan == DR_SERIES_NCHAN && ts.nsamples > 5 && !strcmp(ts.names[0], "t"));
  dr_h5_timeseries_free(&ts);
}

static void test_shards_merge(void) {
  char s0[512], s1[512], m[512], ref[512];
  out_path(s0, sizeof s0, "s0.h5");
  out_path(s1, sizeof s1, "s1.h5");
  out_path(m, sizeof m, "merged.h5");
  out_path(ref, sizeof ref, "t1.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", s0, "--shard", "0/2", "--quiet", NULL) == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", s1, "--shard", "1/2", "--quiet", NULL) == 0);
  ENSURE(cu_distinct_rows(s0) == 12 && cu_distinct_rows(s1) == 12);
  ENSURE(cu_run(log_path, "merge", s1, s0, "-o", m, NULL) == 0);
  ENSURE(cu_same_trials(m, ref));
  /* the merged summary equals the single run's */
  dr_schema *sa = malloc(sizeof *sa), *sb = malloc(sizeof *sb);
  void *ra = NULL, *rb = NULL;
  size_t na = 0, nb = 0;
  char err[1024];
  const char *tables[] = {"/summary/retention", "/summary/orientation", "/summary/loads", "/summary/paired"};
  for (int i = 0; i < 4; i++) {
    ENSURE(dr_h5_read_table(m, tables[i], sa, &ra, &na, err, sizeof err) == 0);
    ENSURE(dr_h5_read_table(ref, tables[i], sb, &rb, &nb, err, sizeof err) == 0);
    ENSURE(na == nb && na > 0 && dr_schema_equal(sa, sb) && memcmp(ra, rb, na * sa->row_size) == 0);
    free(ra);
    free(rb);
    ra = rb = NULL;
  }
  free(sa);
  free(sb);
  int *idx = NULL, n = 0;
  ENSURE(dr_h5_list_timeseries(m, &idx, &n, err, sizeof err) == 0 && n == 3);
  free(idx);
  /* a shard of another campaign (other seed) is refused, nothing written */
  char other[512], m2[512];
  out_path(other, sizeof other, "other.h5");
  out_path(m2, sizeof m2, "merged2.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", other, "--shard", "1/2", "--seed", "12", "--quiet", NULL) == 0);
  ENSURE(cu_run(log_path, "merge", s0, other, "-o", m2, NULL) == 2);
  char *msg = cu_read_text(log_path);
  ENSURE(strstr(msg, "seed") != NULL);
  free(msg);
  ENSURE(!cu_exists(m2));
  /* an existing output is not overwritten without --force */
  ENSURE(cu_run(log_path, "merge", s0, s1, "-o", m, NULL) == 2);
  ENSURE(cu_run(log_path, "merge", s0, s1, "-o", m, "--force", NULL) == 0);
  ENSURE(cu_same_trials(m, ref));
}

static void test_replay(void) {
  char a[512], json[512];
  out_path(a, sizeof a, "t1.h5");
  out_path(json, sizeof json, "replay.json");
  const char *trials[] = {"0", "5", "22"};
  for (int i = 0; i < 3; i++) {
    ENSURE(cu_run(json, "replay", a, "--trial", trials[i], "--json", NULL) == 0);
    char *text = cu_read_text(json);
    ENSURE(strstr(text, "reproduced bit for bit") != NULL);
    ENSURE(strstr(text, "\"fall_time\":") != NULL && strstr(text, "\"p_release_roll\":") != NULL);
    free(text);
  }
  ENSURE(cu_run(log_path, "replay", a, "--trial", "24", NULL) == 2);
  ENSURE(cu_run(log_path, "replay", cfg, "--trial", "0", NULL) == 2); /* not an HDF5 file */
  char series[512];
  out_path(series, sizeof series, "replay.csv");
  ENSURE(cu_run(log_path, "replay", a, "--trial", "3", "--series", series, NULL) == 0);
  char *csv = cu_read_text(series);
  ENSURE(strncmp(csv, "t_s,height_m", 12) == 0);
  free(csv);
}

/* a copy of t1.h5 with one value of trial 5 altered: replay must say which column */
static void test_replay_detects_difference(void) {
  char a[512], bad[512], err[1024];
  out_path(a, sizeof a, "t1.h5");
  out_path(bad, sizeof bad, "tampered.h5");
  dr_h5_meta_read mr;
  ENSURE(dr_h5_read_meta(a, &mr, err, sizeof err) == 0);
  char *res = NULL, *camp = NULL;
  ENSURE(dr_h5_read_attr_str(a, "/", "config_resolved", &res, err, sizeof err) == 0);
  ENSURE(dr_h5_read_attr_str(a, "/", "campaign_resolved", &camp, err, sizeof err) == 0);
  cu_table *t = malloc(sizeof *t);
  ENSURE(cu_read_trials(a, t) == 0);
  int col = dr_schema_find(&t->schema, "impact_speed");
  *dr_row_f64(&t->schema, t->rows, 5, col) += 1e-9;
  dr_h5_meta meta = {mr.version, mr.config_yaml, mr.seed, mr.n_trials, mr.shard, NULL};
  dr_h5 *h = NULL;
  ENSURE(dr_h5_create(bad, 1, &meta, &t->schema, &h, err, sizeof err) == 0);
  if (h) {
    ENSURE(dr_h5_write_attr_str(h, "/", "config_resolved", res, err, sizeof err) == 0);
    ENSURE(dr_h5_write_attr_str(h, "/", "campaign_resolved", camp, err, sizeof err) == 0);
    ENSURE(dr_h5_append(h, t->rows, t->n, err, sizeof err) == 0);
    ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  }
  ENSURE(cu_run(log_path, "replay", bad, "--trial", "5", NULL) == 1);
  char *msg = cu_read_text(log_path);
  ENSURE(strstr(msg, "impact_speed") != NULL);
  free(msg);
  ENSURE(cu_run(log_path, "replay", bad, "--trial", "4", NULL) == 0);
  free(res);
  free(camp);
  free(t->rows);
  free(t);
  dr_h5_meta_read_free(&mr);
}

static double colv(const dr_schema *s, void *rows, size_t i, int c) {
  return s->cols[c].type == DR_COL_I32 ? *dr_row_i32(s, rows, i, c) : *dr_row_f64(s, rows, i, c);
}

static void test_summary(void) {
  char a[512], err[1024];
  out_path(a, sizeof a, "t1.h5");
  cu_table *t = malloc(sizeof *t);
  dr_schema *rs = malloc(sizeof *rs);
  void *rr = NULL;
  size_t nr = 0;
  ENSURE(cu_read_trials(a, t) == 0);
  ENSURE(dr_h5_read_table(a, "/summary/retention", rs, &rr, &nr, err, sizeof err) == 0);
  ENSURE(nr == 4); /* 2 heights x {off, roll_pitch} */
  char *crit = NULL;
  ENSURE(dr_h5_read_attr_str(a, "/summary", "retention_criterion", &crit, err, sizeof err) == 0);
  int use_field = dr_schema_find(&t->schema, "retained") >= 0;
  ENSURE(crit && strstr(crit, use_field ? "retained" : "max_tilt") != NULL);
  free(crit);
  int ch = dr_schema_find(&t->schema, "cfg_release_height"), cm = dr_schema_find(&t->schema, "cfg_controller_mode");
  int cr = use_field ? dr_schema_find(&t->schema, "retained") : dr_schema_find(&t->schema, "max_tilt");
  int total_n = 0, total_failed = 0, some_lost = 0, some_kept = 0;
  for (size_t g = 0; g < nr; g++) {
    double h = *dr_row_f64(rs, rr, g, dr_schema_find(rs, "release_height"));
    int mode = *dr_row_i32(rs, rr, g, dr_schema_find(rs, "mode"));
    int n = *dr_row_i32(rs, rr, g, dr_schema_find(rs, "n"));
    int k = *dr_row_i32(rs, rr, g, dr_schema_find(rs, "retained"));
    int nf = *dr_row_i32(rs, rr, g, dr_schema_find(rs, "n_failed"));
    double lo = *dr_row_f64(rs, rr, g, dr_schema_find(rs, "wilson_lo"));
    double hi = *dr_row_f64(rs, rr, g, dr_schema_find(rs, "wilson_hi"));
    double rate = *dr_row_f64(rs, rr, g, dr_schema_find(rs, "rate"));
    double elo, ehi;
    dr_wilson_interval(k, n, 1.959963984540054, &elo, &ehi);
    ENSURE(lo == elo && hi == ehi);
    ENSURE(n == 0 || rate == (double)k / n);
    /* recount from /trials */
    int en = 0, ek = 0, ef = 0;
    for (size_t i = 0; i < t->n; i++) {
      if (colv(&t->schema, t->rows, i, ch) != h || (int)colv(&t->schema, t->rows, i, cm) != mode) continue;
      if (*dr_row_i32(&t->schema, t->rows, i, 1) != 0) {
        ef++;
        continue;
      }
      en++;
      double v = colv(&t->schema, t->rows, i, cr);
      ek += use_field ? v != 0 : v < 30;
    }
    ENSURE(n == en && k == ek && nf == ef);
    total_n += n;
    total_failed += nf;
    some_lost |= k < n;
    some_kept |= k > 0;
  }
  ENSURE(total_n + total_failed == 24);
  ENSURE(some_kept);
  if (!some_lost) fprintf(stderr, "note: every trial was retained (perturbations too small to lose any)\n");
  free(rr);
  /* paired table: counts add up per height */
  ENSURE(dr_h5_read_table(a, "/summary/paired", rs, &rr, &nr, err, sizeof err) == 0);
  ENSURE(nr == 2);
  for (size_t g = 0; g < nr; g++) {
    int np = *dr_row_i32(rs, rr, g, dr_schema_find(rs, "n_pairs"));
    int s = *dr_row_i32(rs, rr, g, dr_schema_find(rs, "both")) + *dr_row_i32(rs, rr, g, dr_schema_find(rs, "off_only")) +
            *dr_row_i32(rs, rr, g, dr_schema_find(rs, "on_only")) + *dr_row_i32(rs, rr, g, dr_schema_find(rs, "neither"));
    ENSURE(np == s);
  }
  free(rr);
  ENSURE(dr_h5_read_table(a, "/summary/loads", rs, &rr, &nr, err, sizeof err) == 0);
  ENSURE(nr == 2 * DR_NCLASS); /* 2 modes x the part classes */
  ENSURE(!strcmp(rs->cols[0].name, "mode") && !strcmp(rs->cols[1].name, "class") &&
         !strcmp(rs->cols[2].name, "impulse_mean") && !strcmp(rs->cols[9].name, "peak_force_max"));
  free(rr);
  double rt = 0;
  ENSURE(dr_h5_read_attr_f64(a, "/", "run_time_s", &rt, err, sizeof err) == 0 && rt > 0);
  char *res = NULL;
  ENSURE(dr_h5_read_attr_str(a, "/", "config_resolved", &res, err, sizeof err) == 0);
  ENSURE(res && strstr(res, "sim.after_contact: 0.2  #") /* shortest round-trip form */ != NULL);
  free(res);
  free(rs);
  free(t->rows);
  free(t);
}

static void test_lhs_strata(void) {
  char a[512];
  out_path(a, sizeof a, "lhs.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", lhs_cfg, "-o", a, "--quiet", NULL) == 0);
  cu_table *t = malloc(sizeof *t);
  ENSURE(cu_read_trials(a, t) == 0);
  ENSURE(t->n == 16);
  const char *cols[3] = {"p_release_roll", "p_release_yaw", "p_rig_mass_scale"};
  const double lo[3] = {-3, -180, 0.9}, hi[3] = {3, 180, 1.1};
  for (int c = 0; c < 3; c++) {
    int col = dr_schema_find(&t->schema, cols[c]), hit[16] = {0}, ok = col >= 0;
    for (size_t i = 0; ok && i < t->n; i++) {
      int k = (int)floor((*dr_row_f64(&t->schema, t->rows, i, col) - lo[c]) / (hi[c] - lo[c]) * 16);
      if (k < 0 || k >= 16) ok = 0;
      else hit[k]++;
    }
    for (int k = 0; k < 16; k++) ok &= hit[k] == 1;
    ENSURE(ok);
  }
  /* the mass scale reached the result */
  int cs = dr_schema_find(&t->schema, "p_rig_mass_scale"), cmass = dr_schema_find(&t->schema, "total_mass");
  double m0 = *dr_row_f64(&t->schema, t->rows, 0, cmass) / *dr_row_f64(&t->schema, t->rows, 0, cs);
  for (size_t i = 1; i < t->n; i++)
    ENSURE_NEAR(*dr_row_f64(&t->schema, t->rows, i, cmass) / *dr_row_f64(&t->schema, t->rows, i, cs), m0, 1e-12);
  free(t->rows);
  free(t);
  /* an LHS trial replays alone too, from the file only: the campaign file is gone */
  remove(lhs_cfg);
  ENSURE(cu_run(log_path, "replay", a, "--trial", "9", NULL) == 0);
}

int main(void) {
  cu_setup(dir, sizeof dir, "campaign", cfg, "small.yaml", lhs_cfg, "lhs.yaml", log_path, "droprig.log", NULL);
  cu_write_text(cfg, cfg_text);
  cu_write_text(lhs_cfg, lhs_text);
  double t0 = cu_now();
  RUN_TEST(test_determinism_threads);
  RUN_TEST(test_shards_merge);
  RUN_TEST(test_replay);
  RUN_TEST(test_replay_detects_difference);
  RUN_TEST(test_summary);
  RUN_TEST(test_lhs_strata);
  fprintf(stderr, "campaign tests took %.1f s\n", cu_now() - t0);
  return cu_teardown(dir, TEST_SUMMARY());
}
