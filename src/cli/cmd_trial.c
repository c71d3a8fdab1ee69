/* cmd_trial.c: `droprig trial`, `droprig rig`, `droprig config`. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "campaign.h"
#include "cli.h"
#include "config.h"
#include "dispersion.h"
#include "rig.h"
#include "series.h"
#include "trial.h"

static void trial_help(void) {
  printf("usage: droprig trial [-c FILE.yaml] [--set key=value ...] [--json] [-o FILE.json]\n"
         "                     [--series FILE.csv] [--seed S] [--index I]\n\n"
         "Runs one drop and prints a human summary, or with --json one JSON object.\n"
         "  -c, --config FILE   scenario file (default: built-in defaults = config/rig/quad7.yaml)\n"
         "  -s, --set KEY=VAL   override a key (repeatable); `droprig config --keys` lists them\n"
         "  --json              print the result as one JSON object\n"
         "  -o FILE             also write the JSON to FILE (written only if the run succeeds)\n"
         "  --series FILE.csv   write the telemetry time series (telemetry.rate) as CSV\n"
         "  --impact FILE.csv   write the ground force of every physics step in contact as CSV\n"
         "  --seed S, --index I random streams of the trial (noise, gusts)\n");
}

static void print_summary(const dr_model *m, const dr_result *r) {
  printf("droprig trial: release %.2f m, roll %.2f pitch %.2f yaw %.2f deg, ground %s\n", m->spec.release_height,
         m->spec.release_roll, m->spec.release_pitch, m->spec.release_yaw, m->spec.ground_enabled ? "on" : "off");
  if (m->spec.model == DR_MODEL_PAPER_REDUCED) printf("  model             paper_reduced: the paper's eqs. 15-16 (torque m_s g y_s about the hub), not free-fall physics\n");
  printf("  status            %s\n", dr_status_names[r->status]);
  printf("  total mass        %.4f kg, inertia diag [%.6f %.6f %.6f] kg m^2\n", r->total_mass, r->inertia[0],
         r->inertia[4], r->inertia[8]);
  if (m->spec.ground_enabled) {
    printf("  fall time         %.4f s\n", r->fall_time);
    printf("  impact speed      %.3f m/s\n", r->impact_speed);
    printf("  tilt at impact    %.2f deg (%s), first contact: %s\n", r->tilt_at_impact,
           dr_orient_names[r->orientation_at_impact], dr_contact_part_names[r->first_contact_part]);
  }
  printf("  max tilt          %.3f deg before contact (roll %.3f, pitch %.3f)\n", r->max_tilt, r->max_roll,
         r->max_pitch);
  if (r->rested)
    printf("  final tilt        %.2f deg at rest, %.2f s after first contact%s\n", r->final_tilt,
           r->sim_time - r->fall_time, r->tipped_over == 1 ? ": tipped over" : "");
  else
    printf("  final tilt        not at rest by the end of the run (%.2f deg then; sim.after_contact)\n",
           r->final_tilt_end);
  if (m->spec.ground_enabled) {
    printf("  loads             impulse N s   peak force N\n");
#define DR_CLASS_IMP_(pass, ID, nm, drag, cr, cg, cb, label) r->loads_##nm##_impulse,
#define DR_CLASS_PK_(pass, ID, nm, drag, cr, cg, cb, label) r->loads_##nm##_peak_force,
    const double imp[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_IMP_, 0)};
    const double pk[DR_NCLASS] = {DR_PART_CLASSES(DR_CLASS_PK_, 0)};
#undef DR_CLASS_IMP_
#undef DR_CLASS_PK_
    for (int c = 0; c < DR_NCLASS; c++) printf("    %-6s        %10.3f  %12.1f\n", dr_class_names[c], imp[c], pk[c]);
    printf("  gear share        %.1f %% of the impulse\n", 100 * r->loads_gear_share);
    printf("  arm root moment   %.2f %.2f %.2f %.2f N m (allowable %.2f, %d over)\n", r->loads_arm_root_moment_max[0],
           r->loads_arm_root_moment_max[1], r->loads_arm_root_moment_max[2], r->loads_arm_root_moment_max[3],
           m->spec.loads_allowable_arm_moment, r->loads_arms_damaged);
    printf("  gear legs         peak %.0f %.0f %.0f %.0f N, %d bottomed, %d broke", r->loads_gear_leg_peak_force[0],
           r->loads_gear_leg_peak_force[1], r->loads_gear_leg_peak_force[2], r->loads_gear_leg_peak_force[3],
           r->gear_bottomed, r->gear_failed);
    if (r->gear_failed) printf(" (first at %.4f s)", r->gear_fail_time);
    printf("\n  arm+motor+prop    peak %.0f %.0f %.0f %.0f N\n", r->loads_per_arm_peak_force[0],
           r->loads_per_arm_peak_force[1], r->loads_per_arm_peak_force[2], r->loads_per_arm_peak_force[3]);
    printf("  peak acceleration %.0f g (CoM), %.0f g (battery)\n", r->peak_accel_g, r->peak_accel_g_battery);
    printf("  resting force     %.2f N (weight %.2f N)\n", r->rest_force, r->total_mass * m->spec.sim_gravity);
  }
  printf("  steps             %d (%d fine), simulated %.3f s\n", r->steps, r->fine_steps, r->sim_time);
  if (r->warn_nan || r->warn_penetration)
    printf("  warnings          nan %d, deep penetration %d (max %.3f m)\n", r->warn_nan, r->warn_penetration,
           r->max_penetration);
  if (r->warn_contact_overflow)
    printf("  warnings          %d steps had more than %d ground contacts (the rest dropped)\n",
           r->warn_contact_overflow, DR_MAX_CONTACTS);
}

typedef struct trial_recorders {
  dr_series series;
  dr_observer series_obs;
  dr_contact_log contacts;
} trial_recorders;

static void rec_step(void *user, const dr_model *m, const dr_state *s) {
  trial_recorders *r = user;
  r->series_obs.on_step(r->series_obs.user, m, s);
}

static void rec_substep(void *user, const dr_model *m, const dr_state *s, double h) {
  (void)m;
  dr_contact_log_substep(&((trial_recorders *)user)->contacts, s, h);
}

static void write_series(FILE *f, const trial_recorders *r) { dr_series_write_csv(&r->series, f); }
static void write_contacts(FILE *f, const trial_recorders *r) { dr_contact_log_write_csv(&r->contacts, f); }

/* formats the CSV in memory, then writes it atomically: a failed run leaves no partial file */
static dr_rc write_csv(const char *path, void (*fmt)(FILE *, const trial_recorders *), const trial_recorders *r) {
  char *buf = NULL, err[1024];
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  fmt(mem, r);
  fclose(mem);
  dr_rc rc = dr_cli_write_atomic(path, buf, len, err, sizeof err);
  if (rc != DR_OK) fprintf(stderr, "droprig trial: %s\n", err);
  free(buf);
  return rc;
}

int dr_cmd_trial(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  int json = 0;
  const char *out = NULL, *series_path = NULL, *impact_path = NULL;
  unsigned long long seed = 1, index = 0;
  for (int i = 1; i < argc; i++) {
    int rc = dr_cli_scenario_arg(&sc, argc, argv, &i);
    if (rc < 0) return DR_EXIT_USAGE;
    if (rc) continue;
    const char *a = argv[i];
    if (dr_cli_is_help(a)) {
      trial_help();
      return DR_EXIT_OK;
    } else if (!strcmp(a, "--json")) json = 1;
    else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
      if (!(out = dr_cli_value(argc, argv, &i))) return DR_EXIT_USAGE;
    } else if (!strcmp(a, "--impact")) {
      if (!(impact_path = dr_cli_value(argc, argv, &i))) return DR_EXIT_USAGE;
    } else if (!strcmp(a, "--series")) {
      if (!(series_path = dr_cli_value(argc, argv, &i))) return DR_EXIT_USAGE;
    } else if (!strcmp(a, "--seed") || !strcmp(a, "--index")) {
      unsigned long long x;
      if (dr_cli_parse_u64("trial", a, dr_cli_value(argc, argv, &i), &x)) return DR_EXIT_USAGE;
      if (!strcmp(a, "--seed")) seed = x;
      else index = x;
    } else {
      fprintf(stderr, "droprig trial: unknown option '%s' (droprig trial --help)\n", a);
      return DR_EXIT_USAGE;
    }
  }
  dr_model *model;
  int rc = dr_cli_load_model(&sc, "trial", &model);
  if (rc) return rc;
  char err[1024];
  trial_recorders rec;
  dr_series_init(&rec.series);
  dr_contact_log_init(&rec.contacts);
  rec.series_obs = dr_series_observer(&rec.series);
  dr_observer obs = {&rec, rec_step, rec_substep};
  dr_result r;
  if (dr_trial_run(model, seed, index, &r, (series_path || impact_path) ? &obs : NULL, err, sizeof err) != 0) {
    fprintf(stderr, "droprig trial: %s\n", err);
    free(model);
    return DR_EXIT_FAIL;
  }
  char *buf = NULL;
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  dr_result_write_json(&r, mem, NULL);
  fclose(mem);
  if (json) fputs(buf, stdout);
  else print_summary(model, &r);
  int status = DR_EXIT_OK;
  if (r.status == DR_STATUS_NAN || r.status == DR_STATUS_ERROR) {
    fprintf(stderr, "droprig trial: the trial ended with status %s (numerical blow-up: its values are NaN; "
            "try a smaller sim.dt or softer contact)\n", dr_status_names[r.status]);
    status = DR_EXIT_FAIL;
  }
  if (out && dr_cli_write_atomic(out, buf, len, err, sizeof err) != 0) {
    fprintf(stderr, "droprig trial: %s\n", err);
    status = DR_EXIT_FAIL;
  }
  if (series_path && write_csv(series_path, write_series, &rec) != 0) status = DR_EXIT_FAIL;
  if (impact_path && write_csv(impact_path, write_contacts, &rec) != 0) status = DR_EXIT_FAIL;
  free(buf);
  dr_series_free(&rec.series);
  dr_contact_log_free(&rec.contacts);
  free(model);
  return status;
}

/* the spec keys, one line each (readme_cli counts the lines that start with a key) */
static void print_spec_keys(void) {
  int n;
  const dr_spec_key *k = dr_spec_keys(&n);
  for (int i = 0; i < n; i++) {
    if (k[i].kind == DR_KIND_E) printf("%-28s one of %-22s %s\n", k[i].key, k[i].choices, k[i].doc);
    else if (k[i].kind == DR_KIND_B) printf("%-28s true|false %18s %s\n", k[i].key, "", k[i].doc);
    else if (k[i].kind == DR_KIND_S) printf("%-28s %-29s %s\n", k[i].key, k[i].path ? "a path" : "text", k[i].doc);
    else printf("%-28s [%g, %g] %s%s  %s\n", k[i].key, k[i].lo, k[i].hi, k[i].unit,
                k[i].kind == DR_KIND_V ? " (3-vector)" : "", k[i].doc);
  }
}

/* the campaign keys (DR_CAMPAIGN_KEYS) after a header line that starts with '#', each as
 * `campaign.KEY`, the name it has in campaign_resolved */
static void print_campaign_keys(void) {
  int n;
  const dr_campaign_key *k = dr_campaign_keys(&n);
  printf("\n# campaign keys: the `campaign:` section of a campaign file (%d keys)\n", n);
  for (int i = 0; i < n; i++) {
    char name[64], range[96];
    snprintf(name, sizeof name, "campaign.%s", k[i].name);
    switch (k[i].kind) {
      case DR_CAMPAIGN_KIND_INT:
        snprintf(range, sizeof range, "[%lld, %lld] %s", k[i].lo, k[i].hi, k[i].unit);
        break;
      case DR_CAMPAIGN_KIND_U64: snprintf(range, sizeof range, "integer >= 0"); break;
      case DR_CAMPAIGN_KIND_BOOL: snprintf(range, sizeof range, "true|false"); break;
      case DR_CAMPAIGN_KIND_CHOICE: snprintf(range, sizeof range, "one of %s", k[i].choices); break;
      case DR_CAMPAIGN_KIND_SPECENUM: { /* the values of the spec key it names */
        const dr_spec_key *e = dr_spec_find(k[i].choices);
        snprintf(range, sizeof range, "one of %s", e ? e->choices : "?");
        break;
      }
      case DR_CAMPAIGN_KIND_TS: snprintf(range, sizeof range, "K|all|[i, j, ...]"); break;
    }
    printf("%-28s %-29s %s%s%s\n", name, range, k[i].doc, k[i].def ? "; default " : " (required)",
           k[i].def ? k[i].def : "");
  }
}

/* the dispersion kinds (DR_DISPERSION_KINDS), one `name(args)  check` line each */
static void print_dispersions(void) {
#define DR_DIST_LINE(ID, name, nargs, args, continuous, stratified, doc) printf("%-28s %s\n", #name "(" args ")", doc);
  DR_DISPERSION_KINDS(DR_DIST_LINE)
#undef DR_DIST_LINE
}

int dr_cmd_config(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  int keys = 0, dispersions = 0;
  for (int i = 1; i < argc; i++) {
    int rc = dr_cli_scenario_arg(&sc, argc, argv, &i);
    if (rc < 0) return DR_EXIT_USAGE;
    if (rc) continue;
    if (dr_cli_is_help(argv[i])) {
      printf("usage: droprig config [-c FILE.yaml] [--set key=value ...] [--keys] [--dispersions]\n\n"
             "Prints the resolved configuration as YAML (every key, with unit and meaning),\n"
             "with --keys the list of keys with their ranges (the scenario keys, then the\n"
             "campaign keys as campaign.KEY), or with --dispersions the distributions a\n"
             "campaign file's `dispersions:` section takes.\n");
      return DR_EXIT_OK;
    }
    if (!strcmp(argv[i], "--keys")) keys = 1;
    else if (!strcmp(argv[i], "--dispersions")) dispersions = 1;
    else {
      fprintf(stderr, "droprig config: unknown option '%s'\n", argv[i]);
      return DR_EXIT_USAGE;
    }
  }
  if (keys) {
    print_spec_keys();
    print_campaign_keys();
  }
  if (dispersions) {
    if (keys) printf("\n# dispersion kinds\n");
    print_dispersions();
  }
  if (keys || dispersions) return DR_EXIT_OK;
  if (sc.config && dr_cli_is_campaign_file(sc.config)) return dr_cmd_config_campaign(&sc);
  dr_spec spec;
  int rc = dr_cli_load_spec(&sc, &spec);
  if (rc) return rc;
  dr_spec_dump(&spec, stdout);
  return DR_EXIT_OK;
}
