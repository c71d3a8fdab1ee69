/* cmd_campaign.c: `droprig campaign`, `replay`, `merge` and `bench`. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bench_fig.h"
#include "campaign.h"
#include "config.h"
#include "cli.h"
#include "dryrun.h"
#include "floor.h"
#include "json.h"
#include "mpi_campaign.h"
#include "progress.h"

enum { O_TRIALS = 256, O_THREADS, O_SEED, O_RESUME, O_SHARD, O_FORCE, O_DRY_RUN, O_MAX_FAILED, O_CHECKPOINT,
       O_MPI, O_TRIAL, O_JSON, O_SERIES, O_ALLOW_PARTIAL, O_FIGURES, O_RATE, O_IMPACT, O_YAML, O_FLOOR };

static const dr_cli_opt campaign_opts[] = {
    DR_CLI_OPT_CONFIG_F("campaign file (see config/smoke.yaml)", DR_OPT_INARGS),
    {DR_O_SET, 's', "set", "KEY=VAL", "override a scenario key of the file (repeatable; kept in the file's\nconfig_resolved, so replay and --resume see it)", DR_OPT_MANY | DR_OPT_LONG},
    {'o', 'o', "output", "OUT.h5", "HDF5 output; never overwritten without --force", DR_OPT_INARGS},
    {O_TRIALS, 0, "trials", "N", "number of draws (overrides campaign.trials; paired: 2N trials)", 0},
    {O_THREADS, 0, "threads", "N", "worker threads (default: all processors)", 0},
    {O_SEED, 0, "seed", "S", "campaign seed (overrides campaign.seed)", 0},
    {O_RESUME, 0, "resume", NULL, "continue a killed or interrupted run of the same campaign", 0},
    {O_SHARD, 0, "shard", "K/N", "run only trial indices i with i mod N == K (combine with merge)", 0},
    {O_FORCE, 0, "force", NULL, "overwrite an existing output file", 0},
    {'q', 'q', "quiet", NULL, "no progress or summary line", DR_OPT_LONG},
    {O_MAX_FAILED, 0, "max-failed", "N", "stop (exit 1, resumable) when more than N trials have status != ok", 0},
    {O_CHECKPOINT, 0, "checkpoint", "S",
     "rewrite OUT.h5 from the journal every S seconds while running\n(default 30; 0: only when stopped and at the end)", 0},
    {O_DRY_RUN, 0, "dry-run", NULL, "write the sampled inputs of every trial as CSV to -o, run nothing", 0},
    {O_MPI, 0, "mpi", NULL,
     "one campaign over the ranks of an MPI job (mpirun/srun; build\nwith -DDROPRIG_MPI=ON): rank 0 writes OUT.h5, every rank runs\n"
     "--threads threads; the same table as a single run", 0},
    {O_FLOOR, 0, "floor", NULL,
     "then run every trial again at sim.dt / 2 (the sub-step halves with it)\nand store per outcome and device how "
     "many trials flip\n(/summary/floor: the numerical floor the report prints beside\nevery paired effect)", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_campaign_cmd = {
    "campaign", "run a Monte Carlo campaign into an HDF5 file", "-c FILE.yaml -o OUT.h5",
    "Runs a Monte Carlo campaign: the scenario of FILE.yaml (inline keys and/or include:),\n"
    "its `campaign:` settings and `dispersions:`, trials in parallel, into an HDF5 file\n"
    "(/trials, /timeseries/<index>, /summary/{retention,orientation,loads,paired}; floor with --floor).\n",
    campaign_opts,
    "Finished trials are journalled in OUT.h5.journal (fsync'ed every campaign.flush_every\n"
    "trials); OUT.h5 is written as OUT.h5.tmp and renamed into place, so after any kill it\n"
    "is absent or a complete file, and --resume continues from the journal.\n"
    "Ctrl-C (SIGINT) or SIGTERM at any point stops handing out trials, keeps what is done,\n"
    "writes OUT.h5 and exits 130 (SIGINT) or 143 (SIGTERM); --resume continues. A second\n"
    "signal kills at once (the journal is still valid).\n"
    "Exit status: 0 ok, 1 failure while running, 2 bad input (nothing written), 130/143\n"
    "interrupted.\n",
    "droprig campaign -c config/smoke.yaml -o smoke.h5\n"
    "droprig campaign -c config/paper-table3.yaml -o t3.h5 --trials 200 --threads 2\n"
    "droprig campaign -c config/paper-table3.yaml -o t3.h5 --resume\n"
    "droprig campaign -c config/smoke.yaml -o inputs.csv --dry-run\n"
    "droprig campaign -c config/smoke.yaml -o smoke-5m.h5 --set release.height=5"};

int dr_cmd_campaign(int argc, char **argv) {
  dr_campaign_signals_install(); /* first: a signal at any phase ends the same way */
  dr_h5_no_atexit();
  const char *cfg = NULL, *out = NULL;
  dr_cli_scenario sc = {0};
  dr_campaign_overrides ov = {0, 0, 0, NULL, 0};
  dr_campaign_run_opts o = {NULL, 0, 0, 0, 0, 0, 1, -1, 0, 0, 0};
  unsigned long long x;
  int dry_run = 0, use_mpi = 0, floor = 0;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_campaign_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    const char *v = p.val;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG: return dr_cli_unexpected("campaign", v);
      case DR_O_CONFIG: cfg = dr_cli_find_config(v); break;
      case DR_O_SET:
        if (dr_cli_scenario_opt(&sc, "campaign", id, v) < 0) return DR_EXIT_USAGE;
        break;
      case 'o': out = v; break;
      case O_DRY_RUN: dry_run = 1; break;
      case O_TRIALS:
        if (dr_cli_parse_count("campaign", "--trials", v, 1, 100000000, &x)) return DR_EXIT_USAGE;
        ov.trials = (int)x;
        break;
      case O_THREADS:
        if (dr_cli_parse_count("campaign", "--threads", v, 1, 4096, &x)) return DR_EXIT_USAGE;
        o.threads = (int)x;
        break;
      case O_SEED:
        if (dr_cli_parse_u64("campaign", "--seed", v, &x)) return DR_EXIT_USAGE;
        ov.has_seed = 1;
        ov.seed = x;
        break;
      case O_SHARD: {
        int k, n, used = 0;
        if (sscanf(v, "%d/%d%n", &k, &n, &used) != 2 || v[used] || n < 1 || k < 0 || k >= n) {
          fprintf(stderr, "droprig campaign: option '--shard': value '%s' is not K/N with 0 <= K < N\n", v);
          return DR_EXIT_USAGE;
        }
        o.shard_k = k;
        o.shard_n = n;
        break;
      }
      case O_MAX_FAILED:
        if (dr_cli_parse_count("campaign", "--max-failed", v, 0, 2000000000ULL, &x)) return DR_EXIT_USAGE;
        o.has_max_failed = 1;
        o.max_failed = (int)x;
        break;
      case O_CHECKPOINT: {
        char *end;
        errno = 0;
        double sec = strtod(v, &end);
        if (end == v || *end || errno == ERANGE || !(sec >= 0 && sec <= 1e9)) {
          fprintf(stderr, "droprig campaign: option '--checkpoint': value '%s' is not a number of seconds in "
                  "[0, 1e9]\n", v);
          return DR_EXIT_USAGE;
        }
        o.checkpoint_s = sec > 0 ? sec : -1;
        break;
      }
      case O_RESUME: o.resume = 1; break;
      case O_FORCE: o.force = 1; break;
      case O_MPI: use_mpi = 1; break;
      case O_FLOOR: floor = 1; break;
      case 'q': o.quiet = 1; break;
    }
  }
  ov.sets = sc.sets;
  ov.nsets = sc.nsets;
  if (!cfg || !out) {
    fprintf(stderr, "droprig campaign: need -c FILE.yaml and -o OUT.h5 (droprig campaign --help)\n");
    return DR_EXIT_USAGE;
  }
  if (o.resume && o.force) {
    fprintf(stderr, "droprig campaign: --resume and --force exclude each other\n");
    return DR_EXIT_USAGE;
  }
  if (!out[0]) { /* before anything runs (the rest of the output checks: dr_campaign_execute) */
    fprintf(stderr, "droprig campaign: -o: the output path is empty\n");
    return DR_EXIT_USAGE;
  }
  if (floor && (use_mpi || dry_run)) {
    fprintf(stderr, "droprig campaign: --floor excludes --mpi and --dry-run\n");
    return DR_EXIT_USAGE;
  }
  if (use_mpi) { /* mpi_campaign.h: every rank loads and runs; rank 0 writes */
    if (dry_run) {
      fprintf(stderr, "droprig campaign: --dry-run and --mpi exclude each other (a dry run runs nothing)\n");
      return DR_EXIT_USAGE;
    }
    o.out_path = out;
    return dr_mpi_campaign_main(cfg, &ov, &o);
  }
  char err[2048];
  dr_campaign *c;
  if (dr_campaign_load(cfg, &ov, &c, err, sizeof err) != 0) {
    fprintf(stderr, "droprig campaign: %s\n", err);
    return DR_EXIT_USAGE;
  }
  if (dr_campaign_signal()) { /* while loading: nothing written */
    fprintf(stderr, "droprig campaign: interrupted before the campaign started; nothing was written to %s\n",
            out);
    dr_campaign_free(c);
    return 128 + dr_campaign_signal();
  }
  if (dry_run) { /* the sampled inputs only, streamed (montecarlo/dryrun.h), nothing run */
    int bad = 0, rc = dr_campaign_dry_run(c, out, o.force, &bad, err, sizeof err);
    if (rc != DR_OK) fprintf(stderr, "droprig campaign: %s\n", err);
    else if (!o.quiet)
      fprintf(stderr, "droprig campaign: dry run: inputs of %d trials -> %s%s\n", c->n_trials, out,
              bad ? " (some specs do not validate: valid = 0)" : "");
    dr_campaign_free(c);
    return rc;
  }
  o.out_path = out;
  dr_campaign_stats st;
  int rc = dr_campaign_execute(c, &o, &st, err, sizeof err);
  if (rc != DR_CAMPAIGN_OK) fprintf(stderr, "droprig campaign: %s\n", err);
  else if (!o.quiet && st.threads > 0) /* threads 0: --resume of a finished file, said so */
    fprintf(stderr, "droprig campaign: %d trials run (%d of %d in the file) in %.2f s, %.1f trials/s on %d thread%s -> %s\n",
            st.n_run, st.n_rows, c->n_trials, st.wall_s, st.wall_s > 0 ? st.n_run / st.wall_s : 0.0, st.threads,
            st.threads == 1 ? "" : "s", out);
  if (rc == DR_CAMPAIGN_OK && st.n_not_ok > 0 && !o.quiet)
    fprintf(stderr, "droprig campaign: warning: %d trials ended with status != ok (see the status column)\n",
            st.n_not_ok);
  if (rc == DR_CAMPAIGN_OK && !o.quiet && dr_progress_summary(stderr, out, err, sizeof err) != 0) /* progress.h */
    fprintf(stderr, "droprig campaign: warning: no retention summary: %s\n", err);
  if (rc == DR_CAMPAIGN_OK && floor) { /* floor.h: the same trials at dt / 2, /summary/floor */
    dr_floor fl;
    rc = dr_floor_run(c, &o, &fl, err, sizeof err);
    if (rc != DR_CAMPAIGN_OK) fprintf(stderr, "droprig campaign: %s\n", err);
    else if (!o.quiet)
      for (int k = 0; k < DR_FLOOR_N; k++)
        for (int dv = 0; dv <= fl.paired; dv++)
          fprintf(stderr, "droprig campaign: floor (dt %g vs %g s): %s%s flips in %d of %d trials\n", fl.dt,
                  fl.dt_floor, dr_floor_outcome_name(k), fl.paired ? (dv ? ", device on," : ", device off,") : "",
                  fl.flips[k][dv], fl.n[k][dv]);
  }
  dr_campaign_free(c);
  return rc;
}

/* ------------------------------------------------------------------ replay */

static const dr_cli_opt replay_opts[] = {
    {O_TRIAL, 0, "trial", "I", "the trial's index (the /trials index column)", DR_OPT_INARGS},
    {O_JSON, 0, "json", NULL, "print the trial's result as JSON (with its draw and parameters)\ninstead of the summary", 0},
    {O_SERIES, 0, "series", "FILE.csv", "write the trial's telemetry time series", 0},
    {O_RATE, 0, "rate", "HZ", "sample rate of --series (telemetry.rate; default: the file's)", 0},
    {O_IMPACT, 0, "impact", "FILE.csv", "write the ground force of every physics step in contact as CSV", 0},
    {DR_O_SET, 's', "set", "KEY=VAL",
     "change a key of this trial (repeatable): a what-if run, then not\nchecked against the file's row (it says so)", DR_OPT_MANY | DR_OPT_LONG},
    {O_YAML, 0, "yaml", "FILE.yaml",
     "write the trial's resolved scenario (with the --set values): `droprig\ntrial -c FILE.yaml --seed S --index I` "
     "(the command is in its first line)\nreproduces the trial", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_replay_cmd = {
    "replay", "re-run one trial of a campaign file", "OUT.h5 --trial I",
    "Re-runs trial I of a campaign file from its stored resolved config, dispersions and\n"
    "seed, checks that it reproduces the trial's /trials row bit for bit, and prints the\n"
    "trial's summary (as `droprig trial` does) or with --json its result. --series, --rate and\n"
    "--impact look deeper at the same trial; --set re-runs it changed (not bit-checked).\n",
    replay_opts,
    "Exit status: 0 reproduced (or run, with --set), 1 the row differs (the column is named) or a\n"
    "file could not be written, 2 bad file or index.\n",
    "droprig replay smoke.h5 --trial 3\n"
    "droprig replay smoke.h5 --trial 3 --json --series t3.csv --rate 1000 --impact t3-impact.csv\n"
    "droprig replay smoke.h5 --trial 3 --set ground.stiffness=2e5\n"
    "droprig replay smoke.h5 --trial 3 --yaml t3.yaml"};

/* trial's /trials row against row as re-run (column by column, by name, bytes of the packed
 * values): DR_EXIT_OK, or DR_EXIT_FAIL with the first differing column said on stderr */
static int compare_row(const char *file, long trial, const dr_schema *fs, const char *stored, const dr_campaign *c,
                       const void *row, int *compared) {
  int rc = DR_EXIT_OK;
  *compared = 0;
  for (int i = 0; i < fs->ncols; i++) {
    const dr_col *a = &fs->cols[i];
    int j = dr_schema_find(&c->schema, a->name);
    if (j < 0) {
      fprintf(stderr, "droprig replay: note: column %s of the file is no longer produced\n", a->name);
      continue;
    }
    const dr_col *b = &c->schema.cols[j];
    size_t w = (size_t)a->count * (a->type == DR_COL_F64 ? sizeof(double) : sizeof(int));
    if (a->type != b->type || a->count != b->count || memcmp(stored + a->offset, (const char *)row + b->offset, w) != 0) {
      if (rc == DR_EXIT_OK) {
        fprintf(stderr, "droprig replay: %s trial %ld: column %s differs:", file, trial, a->name);
        if (a->type == b->type && a->count == b->count)
          for (int e = 0; e < a->count; e++) {
            if (a->type == DR_COL_F64)
              fprintf(stderr, " stored %.17g replayed %.17g", ((const double *)(stored + a->offset))[e],
                      ((const double *)((const char *)row + b->offset))[e]);
            else
              fprintf(stderr, " stored %d replayed %d", ((const int *)(stored + a->offset))[e],
                      ((const int *)((const char *)row + b->offset))[e]);
          }
        else
          fprintf(stderr, " type or length changed");
        fputc('\n', stderr);
      }
      rc = DR_EXIT_FAIL;
    }
    (*compared)++;
  }
  return rc;
}

/* the bit check: trial's stored row against a re-run through the campaign's own path */
static int bit_check(const char *file, long trial, const dr_campaign *c, int draw) {
  char err[2048];
  dr_schema *fs = malloc(sizeof *fs);
  void *rows = NULL, *row = NULL;
  size_t n = 0;
  int rc = DR_EXIT_USAGE;
  const char *stored = NULL;
  dr_result res;
  if (!fs) goto done;
  if (dr_h5_read_trials(file, fs, &rows, &n, err, sizeof err) != 0) {
    fprintf(stderr, "droprig replay: %s\n", err);
    goto done;
  }
  for (size_t i = 0; i < n && !stored; i++)
    if (*dr_row_i32(fs, rows, i, 0) == (int)trial) stored = (const char *)rows + i * fs->row_size;
  if (!stored) {
    fprintf(stderr, "droprig replay: %s has no row for trial %ld (not run yet, or in another shard)\n", file, trial);
    goto done;
  }
  if (!(row = malloc(c->schema.row_size))) goto done;
  if (dr_campaign_run_trial(c, (int)trial, row, &res, NULL, err, sizeof err) != 0)
    fprintf(stderr, "droprig replay: note: %s (status error, as a campaign records it)\n", err);
  int compared;
  rc = compare_row(file, trial, fs, stored, c, row, &compared);
  if (rc == DR_EXIT_OK)
    fprintf(stderr, "droprig replay: %s trial %ld (draw %d, device %s): reproduced bit for bit (%d columns)\n", file,
            trial, draw, *dr_row_i32(&c->schema, row, 0, c->col_device) ? "on" : "off", compared);
done:
  free(row);
  free(rows);
  free(fs);
  return rc;
}

/* the "trial" member of replay's JSON: where the trial comes from */
static char *trial_member(const char *file, long trial, int draw, const dr_campaign *c, const dr_spec *spec,
                          const double *values, int checked, int reproduced, const dr_cli_scenario *sc) {
  char *buf = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&buf, &len);
  if (!m) return NULL;
  dr_json j;
  dr_json_init_members(&j, m);
  dr_json_key(&j, "trial");
  dr_json_object(&j);
  dr_json_key(&j, "file");
  dr_json_string(&j, file);
  dr_json_key(&j, "index");
  dr_json_int(&j, trial);
  dr_json_key(&j, "draw");
  dr_json_int(&j, draw);
  if (c->n_designs > 0) { /* a sweep's trial: its design point (row of /designs) */
    int point;
    dr_campaign_local_index(c, (int)trial, &point);
    dr_json_key(&j, "design");
    dr_json_int(&j, point);
  }
  dr_json_key(&j, "seed");
  dr_json_uint(&j, (unsigned long long)c->seed);
  dr_json_key(&j, "device");
  dr_json_int(&j, spec->controller_mode != DR_MODE_OFF);
  dr_json_key(&j, "reproduced"); /* null: not checked (--set) */
  if (checked) dr_json_bool(&j, reproduced);
  else dr_json_null(&j);
  dr_json_key(&j, "parameters");
  dr_json_object(&j);
  for (int d = 0; d < c->disp.ndims; d++) {
    char name[64];
    dr_disp_column(&c->disp, d, name, sizeof name, NULL);
    dr_json_key(&j, name);
    dr_json_number(&j, values[d]);
  }
  dr_json_end_object(&j);
  dr_json_key(&j, "set");
  dr_json_array(&j);
  for (int i = 0; i < sc->nsets; i++) dr_json_string(&j, sc->sets[i]);
  dr_json_end_array(&j);
  dr_json_end_object(&j);
  fclose(m);
  return buf;
}

int dr_cmd_replay(int argc, char **argv) {
  const char *file = NULL, *yaml = NULL, *rate = NULL;
  long trial = -1;
  dr_cli_scenario sc = {0};
  dr_cli_trial_out o = {0, NULL, NULL, NULL, 0};
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_replay_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    const char *v = p.val;
    unsigned long long t;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (file) return dr_cli_unexpected("replay", v);
        file = v;
        break;
      case O_TRIAL:
        if (dr_cli_parse_count("replay", "--trial", v, 0, 2147483647ULL, &t)) return DR_EXIT_USAGE;
        trial = (long)t;
        break;
      case O_JSON: o.json = 1; break;
      case O_SERIES: o.series = v; break;
      case O_IMPACT: o.impact = v; break;
      case O_RATE: rate = v; break;
      case O_YAML: yaml = v; break;
      case DR_O_SET:
        if (dr_cli_scenario_opt(&sc, "replay", id, v) < 0) return DR_EXIT_USAGE;
        break;
    }
  }
  if (!file || trial < 0) {
    fprintf(stderr, "droprig replay: need OUT.h5 and --trial I (droprig replay --help)\n");
    return DR_EXIT_USAGE;
  }
  if (rate && !o.series) {
    fprintf(stderr, "droprig replay: --rate is the sample rate of --series; add --series FILE.csv\n");
    return DR_EXIT_USAGE;
  }
  char err[2048];
  dr_campaign *c;
  if (dr_campaign_load_stored(file, &c, err, sizeof err) != 0) {
    fprintf(stderr, "droprig replay: %s\n", err);
    return DR_EXIT_USAGE;
  }
  int rc = DR_EXIT_USAGE, k, draw = 0, stream = 0, bad = 0, checked = sc.nsets == 0, reproduced = 0;
  double *values = malloc((size_t)(c->disp.ndims > 0 ? c->disp.ndims : 1) * sizeof *values);
  dr_model *model = malloc(sizeof *model);
  char *extra = NULL;
  dr_spec spec;
  if (!values || !model) {
    rc = DR_EXIT_FAIL;
    goto done;
  }
  if (trial >= c->n_trials) {
    fprintf(stderr, "droprig replay: %s: trial %ld is out of range [0, %d)\n", file, trial, c->n_trials);
    goto done;
  }
  draw = dr_campaign_draw_of(c, (int)trial, &k);
  stream = dr_campaign_local_index(c, (int)trial, NULL); /* a sweep's trial: its index within the design point */
  if (dr_campaign_trial_spec(c, (int)trial, &spec, values, err, sizeof err) != 0) {
    fprintf(stderr, "droprig replay: %s trial %ld: %s\n", file, trial, err);
    goto done;
  }
  /* the what-if keys, then the series rate: the trial's own scenario, changed */
  for (int i = 0; i < sc.nsets && !bad; i++) bad = dr_config_apply_set(&spec, sc.sets[i], err, sizeof err) != DR_OK;
  if (!bad && rate) {
    char a[96];
    snprintf(a, sizeof a, "telemetry.rate=%.80s", rate);
    bad = dr_config_apply_set(&spec, a, err, sizeof err) != DR_OK;
  }
  if (!bad && (sc.nsets || rate)) bad = dr_spec_validate(&spec, "--set", err, sizeof err) != DR_OK ||
                              dr_spec_check_runnable(&spec, "--set", err, sizeof err) != DR_OK;
  if (bad || dr_model_build(&spec, model, err, sizeof err) != 0) {
    fprintf(stderr, "droprig replay: %s trial %ld: %s\n", file, trial, err);
    goto done;
  }
  if (checked) {
    rc = bit_check(file, trial, c, draw);
    if (rc == DR_EXIT_USAGE) goto done;
    reproduced = rc == DR_EXIT_OK;
  } else {
    rc = DR_EXIT_OK;
    fprintf(stderr, "droprig replay: %s trial %ld (draw %d) with %d --set value%s: a what-if run, not checked against "
            "the file's row\n", file, trial, draw, sc.nsets, sc.nsets == 1 ? "" : "s");
  }
  if (yaml) { /* the scenario that `droprig trial` reproduces the trial from */
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    if (m) {
      fprintf(m, "# droprig trial -c %s --seed %llu --index %d\n", yaml, (unsigned long long)c->seed, stream);
      fprintf(m, "# trial %ld of %s (draw %d%s), resolved: every key\n", trial, file, draw,
              sc.nsets ? ", with the --set values of the replay" : "");
      dr_spec_dump(&spec, m);
      fclose(m);
    }
    if (!buf || dr_cli_write_atomic(yaml, buf, len, err, sizeof err) != 0) {
      fprintf(stderr, "droprig replay: %s\n", buf ? err : "out of memory");
      rc = DR_EXIT_FAIL;
    } else {
      fprintf(stderr, "droprig replay: wrote %s; `droprig trial -c %s --seed %llu --index %d` reproduces the trial\n",
              yaml, yaml, (unsigned long long)c->seed, stream);
    }
    free(buf);
  }
  extra = trial_member(file, trial, draw, c, &spec, values, checked, reproduced, &sc);
  o.nan_ok = 1; /* a trial that blew up in the campaign is reproduced as such: not a failure here */
  int prc = dr_cli_trial_run_print("replay", model, c->seed, (unsigned long long)stream, &o, o.json ? extra : NULL, NULL);
  if (prc != DR_EXIT_OK && rc == DR_EXIT_OK) rc = prc;
done:
  free(extra);
  free(model);
  free(values);
  dr_campaign_free(c);
  return rc;
}

/* ------------------------------------------------------------------ merge */

static const dr_cli_opt merge_opts[] = {
    {'o', 'o', "output", "ALL.h5", "the merged file", DR_OPT_INARGS},
    {O_FORCE, 0, "force", NULL, "overwrite ALL.h5", 0},
    {O_ALLOW_PARTIAL, 0, "allow-partial", NULL,
     "merge even when some trials are in none of the inputs (the\nfile's `complete` attribute is then 0; the report says so)", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_merge_cmd = {
    "merge", "merge campaign shards into one file", "A.h5 B.h5 ... -o ALL.h5",
    "Combines the shard files of one campaign (`droprig campaign --shard K/N`; same\n"
    "config text and seed) into one file whose /trials equals a single run's; copies\n"
    "/timeseries and recomputes /summary. Written as ALL.h5.tmp.PID, renamed into place.\n",
    merge_opts,
    "Exit status: 0 ok, 1 trials missing (without --allow-partial) or a write failure,\n"
    "2 bad input; nothing is written unless 0.\n",
    "droprig campaign -c config/smoke.yaml -o s0.h5 --shard 0/2\n"
    "droprig campaign -c config/smoke.yaml -o s1.h5 --shard 1/2\n"
    "droprig merge s0.h5 s1.h5 -o smoke.h5"};

int dr_cmd_merge(int argc, char **argv) {
  dr_h5_no_atexit();
  signal(SIGXFSZ, SIG_IGN); /* a file-size limit: a write error, reported, not a kill */
  const char *out = NULL;
  int force = 0, allow_partial = 0, n = 0;
  const char **inputs = malloc((size_t)(argc > 0 ? argc : 1) * sizeof *inputs);
  if (!inputs) return DR_EXIT_FAIL;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_merge_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    if (id == DR_CLI_HELP || id == DR_CLI_BAD) {
      free(inputs);
      return id == DR_CLI_HELP ? DR_EXIT_OK : DR_EXIT_USAGE;
    }
    if (id == DR_CLI_ARG) inputs[n++] = p.val;
    else if (id == 'o') out = p.val;
    else if (id == O_FORCE) force = 1;
    else if (id == O_ALLOW_PARTIAL) allow_partial = 1;
  }
  if (!out || n < 1) {
    fprintf(stderr, "droprig merge: need input files and -o ALL.h5 (droprig merge --help)\n");
    free(inputs);
    return DR_EXIT_USAGE;
  }
  char err[2048];
  int missing = 0;
  int rc = dr_campaign_merge(inputs, n, out, force, allow_partial, &missing, err, sizeof err);
  if (rc != DR_CAMPAIGN_OK) fprintf(stderr, "droprig merge: %s\n", err);
  else if (missing > 0)
    fprintf(stderr, "droprig merge: warning: %d trials are in none of the inputs (--allow-partial): %s is partial\n",
            missing, out);
  free(inputs);
  return rc;
}

/* ------------------------------------------------------------------ bench */

static const dr_cli_opt bench_opts[] = {
    {O_TRIALS, 0, "trials", "N", "trials of the speedup campaign (default 240)", 0},
    {O_FIGURES, 0, "figures", "DIR",
     "also write the scaling figures (bench_height.png, bench_after_contact.png,\nbench_trial_count.png, "
     "bench_memory.png) and bench.csv into DIR (made if\nmissing; checked before the run starts)", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_bench_cmd = {
    "bench", "measure stepping cost, thread scaling and logging share", NULL,
    "Measures, in one run: whether the cores are free (a calibration loop on one and on two\n"
    "threads); a freefall-15m trial with 1 s after contact against a bare fixed-step Bullet\n"
    "world of the same bodies (CPU time, ratio; target <= 1.25); cost per trial against\n"
    "release height (2-100 m) and sim.after_contact; microseconds per physics step inside\n"
    "Bullet vs per droprig step; trials/s of an N-trial campaign (default 240) on 1 and 2\n"
    "threads and the speedup (target >= 1.9 on free cores); the HDF5 logging share (< 5 %);\n"
    "config/paper-table3.yaml (2000 trials, target <= 15 s) and trials/s with peak memory against\n"
    "trial count.\n",
    bench_opts, NULL, "droprig bench --figures bench-figures"};

int dr_cmd_bench(int argc, char **argv) {
  unsigned long long trials = 240; /* ~4 s on one core: shorter runs measure the scheduler, not the scaling */
  const char *figures = NULL;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_bench_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG: return dr_cli_unexpected("bench", p.val);
      case O_TRIALS:
        if (dr_cli_parse_count("bench", "--trials", p.val, 2, 100000, &trials)) return DR_EXIT_USAGE;
        break;
      case O_FIGURES:
        figures = p.val;
        if (!*figures) {
          fprintf(stderr, "droprig bench: --figures needs a directory, not an empty name\n");
          return DR_EXIT_USAGE;
        }
        break;
    }
  }
  /* the figures' folder is checked now, not after a run of several minutes */
  if (figures && mkdir(figures, 0777) != 0 && errno != EEXIST) {
    fprintf(stderr, "droprig bench: --figures %s: cannot create: %s\n", figures, strerror(errno));
    return DR_EXIT_FAIL;
  }
  if (figures && access(figures, W_OK | X_OK) != 0) {
    fprintf(stderr, "droprig bench: --figures %s: not a writable directory: %s\n", figures, strerror(errno));
    return DR_EXIT_FAIL;
  }
  char err[2048];
  dr_bench_data data;
  if (dr_bench_run((int)trials, stdout, &data, err, sizeof err) != 0) {
    fprintf(stderr, "droprig bench: %s\n", err);
    return DR_EXIT_FAIL;
  }
  if (figures) {
    if (dr_bench_figures(&data, figures, err, sizeof err) != 0) {
      fprintf(stderr, "droprig bench: %s\n", err);
      return DR_EXIT_FAIL;
    }
    printf("droprig bench: figures and bench.csv in %s\n", figures);
  }
  return DR_EXIT_OK;
}
