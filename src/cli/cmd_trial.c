/* cmd_trial.c: `droprig trial`, `droprig rig`, `droprig config`. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <droprig/model.h>
#include <droprig/trial.h>

#include "campaign.h"
#include "cli.h"
#include "dispersion.h"
#include "json.h"
#include "series.h"
#include "sweep.h"

enum { O_JSON = 256, O_SERIES, O_IMPACT, O_SEED, O_INDEX, O_KEYS, O_DISPERSIONS };

static const dr_cli_opt trial_opts[] = {
    DR_CLI_OPT_CONFIG("scenario file (default: built-in defaults = config/rig/quad7.yaml)"),
    DR_CLI_OPT_SET,
    {O_JSON, 0, "json", NULL, "print the result as one JSON object", 0},
    {'o', 'o', "output", "FILE.json", "also write the JSON to FILE (written only if the run succeeds)", 0},
    {O_SERIES, 0, "series", "FILE.csv", "write the telemetry time series (telemetry.rate) as CSV", 0},
    {O_IMPACT, 0, "impact", "FILE.csv", "write the ground force of every physics step in contact as CSV", 0},
    {O_SEED, 0, "seed", "S", "random streams of the trial (noise, gusts)", 0},
    {O_INDEX, 0, "index", "I", "random streams of the trial (noise, gusts); with a campaign file as -c:\nrun its trial I as `droprig campaign` does (its draws and seed, for\nthe file's campaign.trials: lhs and saltelli draws depend on the count;\n`droprig replay OUT.h5 --trial I` re-runs a trial of a campaign as run)", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_trial_cmd = {
    "trial", "run one drop and print a summary or JSON", NULL,
    "Runs one drop and prints a human summary, or with --json one JSON object.\n", trial_opts, NULL,
    "droprig trial -c config/freefall-15m.yaml\n"
    "droprig trial -c config/freefall-15m.yaml --set release.roll=20 --json -o roll20.json\n"
    "droprig trial --set release.height=2 --impact impact.csv --series series.csv\n"
    "droprig trial -c config/smoke.yaml --index 3 --json"};

static void print_summary(const char *cmd, const dr_model *m, const dr_result *r) {
  printf("droprig %s: release %.2f m, roll %.2f pitch %.2f yaw %.2f deg, ground %s\n", cmd, m->spec.release_height,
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
  if (m->spec.flight_enabled && m->spec.failure_mode != DR_FAILURE_NONE) { /* a thrust scenario: flight after failure */
    char fm[32];
    printf("  failure           %s at %.3f s; flight after it %.3f s (to first contact or the end)\n",
           dr_spec_choice_name(dr_spec_find("failure.mode"), m->spec.failure_mode, fm, sizeof fm), m->spec.failure_time,
           r->flight_time_after_failure);
    if (r->flight_recovery_time == r->flight_recovery_time)
      printf("  recovery time     %.3f s (tilt below flight.recovery_tilt %.2f deg from then on)\n",
             r->flight_recovery_time, m->spec.flight_recovery_tilt);
    else
      printf("  recovery time     not recovered (tilt not kept below flight.recovery_tilt %.2f deg)\n",
             m->spec.flight_recovery_tilt);
    printf("  max tilt after failure %.3f deg\n", r->flight_max_tilt_after_failure);
    printf("  rotor energy      %.2f J electrical after the failure (stage %.2f J)\n", r->flight_rotor_energy,
           r->flight_stage_energy);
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
static dr_rc write_csv(const char *cmd, const char *path, void (*fmt)(FILE *, const trial_recorders *),
                       const trial_recorders *r) {
  char *buf = NULL, err[1024];
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  fmt(mem, r);
  fclose(mem);
  dr_rc rc = dr_cli_write_atomic(path, buf, len, err, sizeof err);
  if (rc != DR_OK) fprintf(stderr, "droprig %s: %s\n", cmd, err);
  free(buf);
  return rc;
}

int dr_cli_trial_run_print(const char *cmd, const dr_model *model, unsigned long long seed, unsigned long long index,
                           const dr_cli_trial_out *o, const char *extra_json, dr_result *res) {
  char err[1024];
  trial_recorders rec;
  dr_series_init(&rec.series);
  dr_contact_log_init(&rec.contacts);
  rec.series_obs = dr_series_observer(&rec.series);
  dr_observer obs = {&rec, rec_step, rec_substep};
  dr_result r;
  if (dr_trial_run(model, seed, index, &r, (o->series || o->impact) ? &obs : NULL, err, sizeof err) != 0) {
    fprintf(stderr, "droprig %s: %s\n", cmd, err);
    dr_series_free(&rec.series);
    dr_contact_log_free(&rec.contacts);
    return DR_EXIT_FAIL;
  }
  if (res) *res = r;
  char *buf = NULL;
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  if (!mem) {
    fprintf(stderr, "droprig %s: out of memory\n", cmd);
    dr_series_free(&rec.series);
    dr_contact_log_free(&rec.contacts);
    return DR_EXIT_FAIL;
  }
  dr_result_write_json(&r, mem, extra_json);
  fclose(mem);
  if (o->json) fputs(buf, stdout);
  else print_summary(cmd, model, &r);
  int status = DR_EXIT_OK;
  if ((r.status == DR_STATUS_NAN || r.status == DR_STATUS_ERROR) && !o->nan_ok) {
    fprintf(stderr, "droprig %s: the trial ended with status %s (numerical blow-up: its values are NaN; "
            "try a smaller sim.dt or softer contact)\n", cmd, dr_status_names[r.status]);
    status = DR_EXIT_FAIL;
  }
  if (o->out && dr_cli_write_atomic(o->out, buf, len, err, sizeof err) != 0) {
    fprintf(stderr, "droprig %s: %s\n", cmd, err);
    status = DR_EXIT_FAIL;
  }
  if (o->series && write_csv(cmd, o->series, write_series, &rec) != 0) status = DR_EXIT_FAIL;
  if (o->impact && write_csv(cmd, o->impact, write_contacts, &rec) != 0) status = DR_EXIT_FAIL;
  free(buf);
  dr_series_free(&rec.series);
  dr_contact_log_free(&rec.contacts);
  return status;
}

/* `trial -c CAMPAIGN.yaml --index I`: trial I of the campaign file as `droprig campaign` runs it
 * (its base scenario with the --set values, that trial's draws, the campaign seed) */
static int campaign_trial_model(const dr_cli_scenario *sc, int have_seed, unsigned long long *seed,
                                unsigned long long index, dr_model **out) {
  char err[2048];
  dr_campaign_overrides ov = {0, have_seed, *seed, sc->sets, sc->nsets};
  dr_campaign *c;
  if (dr_campaign_load(sc->config, &ov, &c, err, sizeof err) != 0) {
    fprintf(stderr, "droprig trial: %s\n", err);
    return DR_EXIT_USAGE;
  }
  int rc = DR_EXIT_OK;
  dr_spec spec;
  dr_model *m = NULL;
  if (index >= (unsigned long long)c->n_trials) {
    fprintf(stderr, "droprig trial: %s: --index %llu is out of range (the campaign has trials 0..%d)\n", sc->config,
            index, c->n_trials - 1);
    rc = DR_EXIT_USAGE;
  } else if (dr_campaign_trial_spec(c, (int)index, &spec, NULL, err, sizeof err) != 0 ||
             dr_spec_check_runnable(&spec, "the drawn values", err, sizeof err) != 0) {
    fprintf(stderr, "droprig trial: %s: trial %llu: %s\n", sc->config, index, err);
    rc = DR_EXIT_USAGE;
  } else if (!(m = malloc(sizeof *m))) {
    rc = DR_EXIT_FAIL;
  } else if (dr_model_build(&spec, m, err, sizeof err) != 0) {
    fprintf(stderr, "droprig trial: %s: trial %llu: %s\n", sc->config, index, err);
    rc = DR_EXIT_USAGE;
  } else {
    int k, draw = dr_campaign_draw_of(c, (int)index, &k);
    *seed = c->seed;
    fprintf(stderr, "droprig trial: %s trial %llu of %d (draw %d%s), campaign seed %llu\n", sc->config, index,
            c->n_trials, draw, c->paired ? (k ? ", device half" : ", device-off half") : "", *seed);
  }
  dr_campaign_free(c);
  if (rc) free(m);
  else *out = m;
  return rc;
}

int dr_cmd_trial(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  dr_cli_trial_out o = {0, NULL, NULL, NULL, 0};
  unsigned long long seed = 1, index = 0;
  int have_seed = 0, have_index = 0;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_trial_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    const char *v = p.val;
    int sr = dr_cli_scenario_opt(&sc, "trial", id, v);
    if (sr < 0) return DR_EXIT_USAGE;
    if (sr) continue;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG: return dr_cli_unexpected("trial", v);
      case O_JSON: o.json = 1; break;
      case 'o': o.out = v; break;
      case O_IMPACT: o.impact = v; break;
      case O_SERIES: o.series = v; break;
      case O_SEED:
        if (dr_cli_parse_u64("trial", "--seed", v, &seed)) return DR_EXIT_USAGE;
        have_seed = 1;
        break;
      case O_INDEX:
        if (dr_cli_parse_u64("trial", "--index", v, &index)) return DR_EXIT_USAGE;
        have_index = 1;
        break;
    }
  }
  dr_model *model = NULL;
  int rc;
  if (sc.config && dr_cli_is_campaign_file(sc.config)) {
    if (!have_index || dr_study_is_study_file(sc.config)) return dr_cli_refuse_campaign_file("trial", sc.config);
    rc = campaign_trial_model(&sc, have_seed, &seed, index, &model);
  } else {
    rc = dr_cli_load_model(&sc, "trial", 1, &model);
  }
  if (rc) return rc;
  rc = dr_cli_trial_run_print("trial", model, seed, index, &o, NULL, NULL);
  free(model);
  return rc;
}

/* options of rig (-c, --set only) and config: positionals are refused */
static int scenario_only(const dr_cli_cmd *cmd, dr_cli_scenario *sc, int argc, char **argv, int *keys,
                         int *dispersions) {
  dr_cli_parser p;
  dr_cli_parser_init(&p, cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    int sr = dr_cli_scenario_opt(sc, cmd->name, id, p.val);
    if (sr < 0) return DR_EXIT_USAGE;
    if (sr) continue;
    switch (id) {
      case DR_CLI_HELP: return DR_CLI_HELP;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG: return dr_cli_unexpected(cmd->name, p.val);
      case O_KEYS: *keys = 1; break;
      case O_DISPERSIONS: *dispersions = 1; break;
    }
  }
  return DR_EXIT_OK;
}

/* the sections of `config --keys` in the order a scenario is described (README's key groups):
 * where it starts, how it is stepped, what it lands on, the vehicle, its sensing and control,
 * the thrust scenarios, what is measured; a section missing here comes last, in table order */
static const char *const key_sections[] = {"release", "sim", "ground", "stage", "rig", "gear", "battery", "aero",
                                           "imu", "estimator", "controller", "fixture", "model", "rotor", "flight",
                                           "failure", "loads", "metrics", "telemetry", NULL};

static int section_rank(const char *key) {
  size_t n = strcspn(key, ".");
  int i = 0;
  for (; key_sections[i]; i++)
    if (strlen(key_sections[i]) == n && !strncmp(key_sections[i], key, n)) return i;
  return i;
}

/* the spec keys, one line each (readme_cli counts the lines that start with a key), grouped by
 * section: range and unit, the default, the meaning */
static void print_spec_keys(void) {
  int n;
  const dr_spec_key *k = dr_spec_keys(&n);
  const dr_spec def = dr_default_spec();
  int w = 32; /* the range column: as wide as its widest entry */
  for (int i = 0; i < n; i++)
    if (k[i].kind == DR_KIND_E && (int)strlen(k[i].choices) + 7 > w) w = (int)strlen(k[i].choices) + 7;
  printf("# %-26s %-*s %-22s %s\n", "key", w, "range unit", "default", "meaning");
  for (int rank = 0; rank <= (int)(sizeof key_sections / sizeof key_sections[0]); rank++) {
    for (int i = 0; i < n; i++) {
      if (section_rank(k[i].key) != rank) continue;
      char range[96], dv[96], a[3][48], b[48];
      switch (k[i].kind) {
        case DR_KIND_E:
          snprintf(range, sizeof range, "one of %s", k[i].choices);
          dr_spec_choice_name(&k[i], (int)dr_spec_get(&def, &k[i], 0), dv, sizeof dv);
          break;
        case DR_KIND_B:
          snprintf(range, sizeof range, "true|false");
          snprintf(dv, sizeof dv, "%s", dr_spec_get(&def, &k[i], 0) != 0 ? "true" : "false");
          break;
        case DR_KIND_V:
          snprintf(range, sizeof range, "[%s, %s] %s (3-vector)", dr_fmt_double(a[0], sizeof a[0], k[i].lo),
                   dr_fmt_double(b, sizeof b, k[i].hi), k[i].unit);
          snprintf(dv, sizeof dv, "[%s, %s, %s]", dr_fmt_double(a[0], sizeof a[0], dr_spec_get(&def, &k[i], 0)),
                   dr_fmt_double(a[1], sizeof a[1], dr_spec_get(&def, &k[i], 1)),
                   dr_fmt_double(a[2], sizeof a[2], dr_spec_get(&def, &k[i], 2)));
          break;
        case DR_KIND_S: /* the default as `droprig config` writes it: every text key's is empty */
          snprintf(range, sizeof range, "%s", k[i].path ? "a path" : "text");
          snprintf(dv, sizeof dv, "\"\"");
          break;
        default:
          snprintf(range, sizeof range, "[%s, %s] %s%s", dr_fmt_double(a[0], sizeof a[0], k[i].lo),
                   dr_fmt_double(b, sizeof b, k[i].hi), k[i].unit, k[i].kind == DR_KIND_I ? " (integer)" : "");
          dr_fmt_double(dv, sizeof dv, dr_spec_get(&def, &k[i], 0));
          break;
      }
      printf("%-28s %-*s %-22s %s\n", k[i].key, w, range, dv, k[i].doc);
    }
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
    printf("%-28s %-32s %-22s %s\n", name, range, k[i].def ? k[i].def : "(required)", k[i].doc);
  }
}

/* the dispersion kinds (DR_DISPERSION_KINDS), one `name(args)  check` line each */
static void print_dispersions(void) {
#define DR_DIST_LINE(ID, name, nargs, args, continuous, stratified, doc) printf("%-28s %s\n", #name "(" args ")", doc);
  DR_DISPERSION_KINDS(DR_DIST_LINE)
#undef DR_DIST_LINE
}

static const dr_cli_opt config_opts[] = {
    DR_CLI_OPT_CONFIG("scenario, campaign or study file (a campaign or study file is validated)"),
    DR_CLI_OPT_SET,
    {O_KEYS, 0, "keys", NULL, "list every key with its range, unit, default and meaning", 0},
    {O_DISPERSIONS, 0, "dispersions", NULL, "list the distributions of a campaign file's `dispersions:`", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_config_cmd = {
    "config", "print the resolved configuration or the list of keys", NULL,
    "Prints the resolved configuration as YAML (every key, with unit and meaning),\n"
    "with --keys the list of keys with their ranges (the scenario keys, then the\n"
    "campaign keys as campaign.KEY), or with --dispersions the distributions a\n"
    "campaign file's `dispersions:` section takes.\n",
    config_opts, NULL,
    "droprig config -c config/freefall-15m.yaml --set release.height=5 > mine.yaml\n"
    "droprig config -c config/smoke.yaml\n"
    "droprig config --keys"};

int dr_cmd_config(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  int keys = 0, dispersions = 0;
  int prc = scenario_only(&dr_cli_config_cmd, &sc, argc, argv, &keys, &dispersions);
  if (prc) return prc == DR_CLI_HELP ? DR_EXIT_OK : prc;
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
