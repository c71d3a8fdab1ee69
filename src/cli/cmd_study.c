/* cmd_study.c: `droprig sensitivity`, `droprig compare`, `droprig sweep`, and
 * `droprig config -c CAMPAIGN.yaml` (validation of campaign and study files). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <sys/stat.h>

#include "campaign.h"
#include "cli.h"
#include "compare.h"
#include "config.h"
#include "report_study.h"
#include "sensitivity.h"
#include "sweep.h"

/* writes what fmt prints to path atomically, or to stdout when path is NULL */
static int emit(const char *cmd, const char *path, void (*fmt)(const void *, FILE *), const void *arg) {
  if (!path) {
    fmt(arg, stdout);
    return DR_EXIT_OK;
  }
  char *buf = NULL, err[1024];
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  if (!mem) {
    fprintf(stderr, "droprig %s: out of memory\n", cmd);
    return DR_EXIT_FAIL;
  }
  fmt(arg, mem);
  fclose(mem);
  dr_rc rc = dr_cli_write_atomic(path, buf, len, err, sizeof err);
  if (rc) fprintf(stderr, "droprig %s: %s\n", cmd, err);
  free(buf);
  return rc;
}

/* ------------------------------------------------------------------ sensitivity */

static void sens_text(const void *r, FILE *f) { dr_sens_write_text(r, f); }
static void sens_json(const void *r, FILE *f) { dr_sens_write_json(r, f); }

enum { O_JSON = 256, O_BOOT, O_FORCE, O_TRIALS, O_THREADS, O_SEED, O_RESUME };

static const dr_cli_opt sens_opts[] = {
    {O_JSON, 0, "json", NULL, "one JSON object instead of the text tables", 0},
    {'o', 'o', "output", "FILE", "write to FILE (atomically) instead of stdout", 0},
    {O_BOOT, 0, "boot", "N", "bootstrap resamples (1..100000)", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_sensitivity_cmd = {
    "sensitivity", "PRCC and Sobol indices of a campaign's outcomes", "OUT.h5",
    "Which dispersed parameter drives the outcome: partial rank correlation coefficients\n"
    "(PRCC) of retained, tipped_over (when present), tilt_at_impact, max_tilt, peak loads\n"
    "and the largest arm root moment against every p_<key> column, with 95 % percentile\n"
    "bootstrap intervals (N resamples, default 200, seeded by the campaign seed), per\n"
    "device half of a paired campaign. For a campaign run with campaign.sampling: saltelli\n"
    "also Sobol first-order (Saltelli 2010) and total (Jansen) indices.\n",
    sens_opts, NULL, "droprig sensitivity t3.h5\ndroprig sensitivity t3.h5 --json -o sens.json --boot 1000"};

int dr_cmd_sensitivity(int argc, char **argv) {
  const char *in = NULL, *out = NULL;
  int json = 0, nboot = 200;
  unsigned long long x;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_sensitivity_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (in) return dr_cli_unexpected("sensitivity", p.val);
        in = p.val;
        break;
      case O_JSON: json = 1; break;
      case 'o': out = p.val; break;
      case O_BOOT:
        if (dr_cli_parse_count("sensitivity", "--boot", p.val, 1, 100000, &x)) return DR_EXIT_USAGE;
        nboot = (int)x;
        break;
    }
  }
  if (!in) {
    fprintf(stderr, "droprig sensitivity: need a campaign file OUT.h5 (droprig sensitivity --help)\n");
    return DR_EXIT_USAGE;
  }
  dr_sens_result *r = malloc(sizeof *r);
  char err[2048];
  if (!r) return DR_EXIT_FAIL;
  if (dr_sens_analyze(in, nboot, r, err, sizeof err) != 0) {
    fprintf(stderr, "droprig sensitivity: %s\n", err);
    free(r);
    return DR_EXIT_USAGE;
  }
  int rc = emit("sensitivity", out, json ? sens_json : sens_text, r);
  dr_sens_free(r);
  free(r);
  return rc;
}

/* ------------------------------------------------------------------ config of a campaign file */

int dr_cli_is_campaign_file(const char *path) {
  dr_config_doc doc;
  char err[1024];
  if (dr_config_read(path, &doc, err, sizeof err) != 0) return 0; /* the normal path reports it */
  int found = 0;
  for (int i = 0; i < doc.n && !found; i++) {
    const char *k = doc.e[i].key;
    found = !strncmp(k, "campaign", 8) && (k[8] == '.' || !k[8]);
    found = found || (!strncmp(k, "dispersions", 11) && (k[11] == '.' || !k[11]));
    found = found || (!strncmp(k, "design", 6) && (k[6] == '.' || !k[6]));
  }
  dr_config_free(&doc);
  return found;
}

static int config_study(const dr_cli_scenario *sc);

int dr_cmd_config_campaign(const dr_cli_scenario *sc) {
  dr_campaign_overrides ov = {0, 0, 0, sc->sets, sc->nsets}; /* --set as `droprig campaign --set` takes it */
  if (dr_study_is_study_file(sc->config)) return config_study(sc);
  char err[2048];
  dr_campaign *c;
  if (dr_campaign_load(sc->config, &ov, &c, err, sizeof err) != 0) {
    fprintf(stderr, "droprig config: %s\n", err);
    return DR_EXIT_USAGE;
  }
  printf("# %s: a valid campaign file: %d draws, %d trials, %d dispersed dimensions\n", sc->config, c->draws,
         c->n_trials, c->disp.ndims);
  printf("# scenario (every key, resolved):\n%s", c->config_resolved);
  printf("%s", c->campaign_resolved);
  for (int d = 0; d < c->disp.ndims; d++) {
    char name[64];
    const char *unit;
    int comp;
    dr_disp_column(&c->disp, d, name, sizeof name, &unit);
    const dr_dispersion *ds = dr_disp_of_dim(&c->disp, d, &comp);
    printf("# /trials column %-32s %-8s %s (%s)\n", name, unit, ds->text, ds->source);
  }
  dr_campaign_free(c);
  return DR_EXIT_OK;
}

/* ------------------------------------------------------------------ compare */

static void cmp_md(const void *c, FILE *f) {
  const dr_compare *cm = c;
  dr_compare_write_md(cm, f, "compare_retention.png");
}

static const dr_cli_opt compare_opts[] = {
    {'o', 'o', "output", "DIR", "output folder (created); an existing compare.md needs --force", DR_OPT_INARGS},
    {O_FORCE, 0, "force", NULL, "overwrite DIR/compare.md", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_compare_cmd = {
    "compare", "two campaigns side by side (rates, load shifts, matched trials)", "A.h5 B.h5 -o DIR",
    "Two campaigns side by side, per device half: retention, tip-over and rest rates with\n"
    "Wilson intervals and the difference B - A with Newcombe's interval; tilt and peak-load\n"
    "distributions (median shift, Mann-Whitney and Kolmogorov-Smirnov p); with the same\n"
    "seed, trials of equal index matched pairwise (McNemar). Writes DIR/compare.md and\n"
    "DIR/compare_retention.png (DIR/compare_tipover.png when both files have tipped_over).\n",
    compare_opts, NULL, "droprig compare stiff.h5 soft.h5 -o stiff-vs-soft"};

int dr_cmd_compare(int argc, char **argv) {
  const char *in[2] = {NULL, NULL}, *dir = NULL;
  int nin = 0, force = 0;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_compare_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (nin == 2) return dr_cli_unexpected("compare", p.val);
        in[nin++] = p.val;
        break;
      case 'o': dir = p.val; break;
      case O_FORCE: force = 1; break;
    }
  }
  if (nin != 2 || !dir) {
    fprintf(stderr, "droprig compare: need two campaign files and -o DIR (droprig compare --help)\n");
    return DR_EXIT_USAGE;
  }
  char md[1200], png[1200], err[2048];
  snprintf(md, sizeof md, "%s/compare.md", dir);
  if (!force && access(md, F_OK) == 0) {
    fprintf(stderr, "droprig compare: %s exists; use --force to overwrite it\n", md);
    return DR_EXIT_USAGE;
  }
  dr_compare *c = malloc(sizeof *c);
  if (!c) return DR_EXIT_FAIL;
  if (dr_compare_files(in[0], in[1], c, err, sizeof err) != 0) {
    fprintf(stderr, "droprig compare: %s\n", err);
    free(c);
    return DR_EXIT_USAGE;
  }
  if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
    fprintf(stderr, "droprig compare: %s: cannot create the folder: %s\n", dir, strerror(errno));
    free(c);
    return DR_EXIT_USAGE;
  }
  int rc = DR_EXIT_OK;
  snprintf(png, sizeof png, "%s/compare_retention.png", dir);
  if (dr_study_plot_compare(png, c, 0, err, sizeof err) != 0) {
    fprintf(stderr, "droprig compare: %s\n", err);
    rc = DR_EXIT_FAIL;
  }
  int tip = c->ngroups > 0 && c->g[0].tipped.have_a && c->g[0].tipped.have_b;
  snprintf(png, sizeof png, "%s/compare_tipover.png", dir);
  if (rc == 0 && tip && dr_study_plot_compare(png, c, 1, err, sizeof err) != 0) {
    fprintf(stderr, "droprig compare: %s\n", err);
    rc = DR_EXIT_FAIL;
  }
  if (rc == 0) rc = emit("compare", md, cmp_md, c);
  if (rc == 0) {
    const dr_cmp_group *g = &c->g[0];
    printf("droprig compare: retained A %.1f %% (n %d), B %.1f %% (n %d), B - A %+.1f pp [%+.1f, %+.1f]; %d matched "
           "trials -> %s\n",
           100 * g->retained.ra, g->retained.na, 100 * g->retained.rb, g->retained.nb, 100 * g->retained.diff,
           100 * g->retained.dlo, 100 * g->retained.dhi, g->n_matched, md);
  }
  free(c);
  return rc;
}

/* ------------------------------------------------------------------ sweep */

static const dr_cli_opt sweep_opts[] = {
    DR_CLI_OPT_CONFIG_F("study file: a campaign file with a `design:` section", DR_OPT_INARGS),
    {DR_O_SET, 's', "set", "KEY=VAL", "override a scenario key at every design point (repeatable; not a\ndesign key: those take the levels of `design:`)", DR_OPT_MANY | DR_OPT_LONG},
    {'o', 'o', "output", "OUT.h5", "HDF5 output of the whole study", DR_OPT_INARGS},
    {O_TRIALS, 0, "trials", "N", "draws per design point (overrides campaign.trials)", 0},
    {O_THREADS, 0, "threads", "N", "worker threads (default: all processors)", 0},
    {O_SEED, 0, "seed", "S", "campaign seed of every point", 0},
    {O_RESUME, 0, "resume", NULL, "continue an interrupted sweep", 0},
    {O_FORCE, 0, "force", NULL, "overwrite OUT.h5 / discard an unfinished sweep", 0},
    {'q', 'q', "quiet", NULL, "no progress lines", DR_OPT_LONG},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_sweep_cmd = {
    "sweep", "a design study: a campaign per point of a design grid", "-c STUDY.yaml -o OUT.h5",
    "Runs a design study: the campaign of STUDY.yaml at every point of its `design:` grid\n"
    "(lists [a, b], linspace(a, b, n), enum names), all with the same seed (common random\n"
    "numbers), into one HDF5 file with a `design` column in /trials, a /designs table and\n"
    "per-point /summary/design_retention and design_paired (Wilson, McNemar). Points run\n"
    "into OUT.h5.parts/; Ctrl-C or a kill leaves them there and --resume continues.\n",
    sweep_opts, NULL, "droprig sweep -c config/study-gains.yaml -o gains.h5 --trials 50"};

static void print_design_table(const dr_study *s, const char *h5, FILE *f) {
  dr_schema *rs = malloc(sizeof *rs);
  void *rows = NULL;
  size_t n = 0;
  char err[1024];
  if (!rs || dr_h5_read_table(h5, "/summary/design_retention", rs, &rows, &n, err, sizeof err) != 0) {
    free(rs);
    return;
  }
  int cd = dr_schema_find(rs, "design"), cv = dr_schema_find(rs, "device"), cn = dr_schema_find(rs, "n");
  int cr = dr_schema_find(rs, "rate"), cl = dr_schema_find(rs, "wilson_lo"), ch = dr_schema_find(rs, "wilson_hi");
  fprintf(f, "  %-48s %-6s %5s  %-24s\n", "design point", "device", "n", "retained [95 % Wilson]");
  for (size_t i = 0; i < n; i++) {
    char lab[1024];
    dr_study_point_label(s, *dr_row_i32(rs, rows, i, cd), lab, sizeof lab);
    fprintf(f, "  %-48s %-6s %5d  %5.1f %% [%5.1f, %5.1f]\n", lab, *dr_row_i32(rs, rows, i, cv) ? "on" : "off",
            *dr_row_i32(rs, rows, i, cn), 100 * *dr_row_f64(rs, rows, i, cr), 100 * *dr_row_f64(rs, rows, i, cl),
            100 * *dr_row_f64(rs, rows, i, ch));
  }
  free(rows);
  free(rs);
}

int dr_cmd_sweep(int argc, char **argv) {
  const char *cfg = NULL, *out = NULL;
  dr_cli_scenario sc = {0};
  dr_campaign_overrides ov = {0, 0, 0, NULL, 0};
  dr_study_run_opts o = {NULL, 0, 0, 0, 0};
  unsigned long long x;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_sweep_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    const char *v = p.val;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG: return dr_cli_unexpected("sweep", v);
      case DR_O_CONFIG: cfg = dr_cli_find_config(v); break;
      case DR_O_SET:
        if (dr_cli_scenario_opt(&sc, "sweep", id, v) < 0) return DR_EXIT_USAGE;
        break;
      case 'o': out = v; break;
      case O_TRIALS:
        if (dr_cli_parse_count("sweep", "--trials", v, 1, 100000000, &x)) return DR_EXIT_USAGE;
        ov.trials = (int)x;
        break;
      case O_THREADS:
        if (dr_cli_parse_count("sweep", "--threads", v, 1, 4096, &x)) return DR_EXIT_USAGE;
        o.threads = (int)x;
        break;
      case O_SEED:
        if (dr_cli_parse_u64("sweep", "--seed", v, &x)) return DR_EXIT_USAGE;
        ov.has_seed = 1;
        ov.seed = x;
        break;
      case O_RESUME: o.resume = 1; break;
      case O_FORCE: o.force = 1; break;
      case 'q': o.quiet = 1; break;
    }
  }
  ov.sets = sc.sets;
  ov.nsets = sc.nsets;
  if (!cfg || !out) {
    fprintf(stderr, "droprig sweep: need -c STUDY.yaml and -o OUT.h5 (droprig sweep --help)\n");
    return DR_EXIT_USAGE;
  }
  char err[4096];
  dr_study *s;
  if (dr_study_load(cfg, &ov, &s, err, sizeof err) != 0) {
    fprintf(stderr, "droprig sweep: %s\n", err);
    return DR_EXIT_USAGE;
  }
  for (int i = 0; i < sc.nsets; i++) /* a design key varies by point: --set would flatten the design */
    for (int j = 0; j < s->nvars; j++) {
      size_t kl = strlen(s->v[j].key);
      if (!strncmp(sc.sets[i], s->v[j].key, kl) && sc.sets[i][kl] == '=') {
        fprintf(stderr, "droprig sweep: --set '%s': %s is a design key of %s (design.%s); change its levels there\n",
                sc.sets[i], s->v[j].key, cfg, s->v[j].key);
        dr_study_free(s);
        return DR_EXIT_USAGE;
      }
    }
  o.out_path = out;
  int rc = dr_study_execute(s, &o, o.quiet ? NULL : stderr, err, sizeof err);
  if (rc != DR_CAMPAIGN_OK) fprintf(stderr, "droprig sweep: %s\n", err);
  else if (!o.quiet) {
    printf("droprig sweep: %d design points x %d trials -> %s\n", s->npoints, s->n_per_point, out);
    print_design_table(s, out, stdout);
  }
  dr_study_free(s);
  return rc;
}

static int config_study(const dr_cli_scenario *sc) {
  char err[4096];
  dr_study *s;
  dr_campaign_overrides ov = {0, 0, 0, sc->sets, sc->nsets};
  if (dr_study_load(sc->config, &ov, &s, err, sizeof err) != 0) {
    fprintf(stderr, "droprig config: %s\n", err);
    return DR_EXIT_USAGE;
  }
  printf("# %s: a valid study file: %d design points x %d trials\n", sc->config, s->npoints, s->n_per_point);
  for (int j = 0; j < s->nvars; j++) {
    printf("design.%s: [", s->v[j].key);
    for (int l = 0; l < s->v[j].nlevels; l++) printf("%s%s", l ? ", " : "", s->v[j].level[l]);
    printf("]  # %s (%s)\n", s->v[j].text, s->v[j].source);
  }
  for (int k = 0; k < s->npoints; k++) {
    char lab[1024];
    dr_study_point_label(s, k, lab, sizeof lab);
    printf("# design point %d: %s\n", k, lab);
  }
  dr_campaign *c;
  int rc = dr_study_point_campaign(s, 0, NULL, &c, err, sizeof err);
  if (rc == 0) {
    printf("# design point 0, resolved:\n%s%s", c->config_resolved, c->campaign_resolved);
    dr_campaign_free(c);
  } else {
    fprintf(stderr, "droprig config: %s\n", err);
  }
  dr_study_free(s);
  return rc ? DR_EXIT_USAGE : DR_EXIT_OK;
}
