/* cmd_fit.c: `droprig fit`, calibration of scenario keys to measured drop traces
 * (montecarlo/fit.h), and its overlay figure (analysis/plot.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <droprig/model.h>

#include "cli.h"
#include "fit.h"
#include "plot.h"

enum { OPT_DATA = 256, OPT_MANIFEST, OPT_FIT, OPT_SENSOR, OPT_WINDOW, OPT_MAXITER, OPT_JSON, OPT_FORCE };

static const dr_cli_opt fit_opts[] = {
    {OPT_DATA, 0, "data", "FILE.csv", "a measured drop: t_s and force_N or accel_g (repeatable)", DR_OPT_INARGS | DR_OPT_MANY},
    {OPT_MANIFEST, 0, "manifest", "FILE", "several drops, one line each: TRACE.csv [key=value ...]", DR_OPT_MANY},
    DR_CLI_OPT_CONFIG("scenario of the drops (default: built-in defaults)"),
    {DR_O_SET, 's', "set", "KEY=VAL", "override a key for every drop (repeatable); the start values of --fit",
     DR_OPT_MANY | DR_OPT_LONG},
    {OPT_FIT, 0, "fit", "KEY[,KEY...]", "keys to fit (real-valued keys; a 3-vector's component as KEY.x)", DR_OPT_INARGS},
    {OPT_SENSOR, 0, "sensor", "PART", "accel_g traces: the part carrying the accelerometer (default: CoM)", 0},
    {OPT_WINDOW, 0, "window", "S", "seconds after the found contact that are fitted (default 0.1)", 0},
    {OPT_MAXITER, 0, "max-iter", "N", "Levenberg-Marquardt iterations (default 40)", 0},
    {OPT_JSON, 0, "json", NULL, "print the result as one JSON object", 0},
    {'o', 'o', "output", "DIR", "write fit.yaml, fit-values.yaml, fit.json, fit.png, fit.csv into DIR", 0},
    {OPT_FORCE, 0, "force", NULL, "replace the fit files already in DIR", 0},
    {'v', 'v', "verbose", NULL, "progress of the iterations on stderr", DR_OPT_LONG},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_fit_cmd = {
    "fit", "calibrate contact and gear keys to a measured drop (force plate, accelerometer)",
    "--data FILE.csv [--data FILE.csv ...] --fit KEY[,KEY...]",
    "Fits scenario keys (ground.stiffness, ground.damping, gear.stiffness, ...) to measured drops\n"
    "by Levenberg-Marquardt, each residual evaluation a droprig trial; prints the fitted values\n"
    "with 95 % intervals, the residual RMS, the correlation matrix and which keys the data do not\n"
    "identify (docs/calibration.md). --manifest may stand in for --data.\n",
    fit_opts, "Exit status: 0 ok, 1 a failed fit or write, 2 bad data or keys (nothing written).\n",
    "# fit the ground's stiffness and damping to a force-plate trace of a 2 m drop\n"
    "droprig fit --data plate.csv --set release.height=2 --fit ground.stiffness,ground.damping -o cal"};

/* formats into memory, then writes atomically */
static int write_out(const char *dir, const char *name, void (*fmt)(FILE *, const void *), const void *arg) {
  char path[1200], err[1400];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  char *buf = NULL;
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  if (!mem) return -1;
  fmt(mem, arg);
  fclose(mem);
  dr_rc rc = dr_cli_write_atomic(path, buf, len, err, sizeof err);
  if (rc != DR_OK) fprintf(stderr, "droprig fit: %s\n", err);
  free(buf);
  return rc == DR_OK ? 0 : -1;
}

typedef struct out_arg {
  const dr_fit_result *r;
  const dr_fit_drop *drops;
  int d;
} out_arg;
static void fmt_json(FILE *f, const void *a) { dr_fit_write_json(((const out_arg *)a)->r, f); }
static void fmt_yaml(FILE *f, const void *a) {
  dr_fit_write_yaml(((const out_arg *)a)->r, ((const out_arg *)a)->drops, 0, f);
}
static void fmt_values(FILE *f, const void *a) {
  dr_fit_write_yaml(((const out_arg *)a)->r, ((const out_arg *)a)->drops, 1, f);
}
static void fmt_csv(FILE *f, const void *a) {
  const out_arg *o = a;
  dr_fit_write_trace_csv(o->r, o->drops, o->d, f);
}

/* overlay of drop d: measured, start, fitted against the time since the fitted contact */
static dr_rc fit_plot(const dr_fit_result *r, const dr_fit_drop *drops, int d, const char *png, char *err,
                      size_t errlen) {
  const dr_trace *tr = &drops[d].trace;
  int n = r->count[d];
  double *x = malloc((size_t)(n > 0 ? n : 1) * sizeof *x);
  if (!x) {
    snprintf(err, errlen, "%s: out of memory", png);
    return DR_FAIL;
  }
  for (int k = 0; k < n; k++) x[k] = (tr->t[r->first[d] + k] - r->t_contact[d]) * 1e3;
  dr_plot_series s[3] = {
      {"measured", x, tr->y + r->first[d], (size_t)n, NULL, NULL, 0},
      {"start values", x, r->y_start[d], (size_t)n, NULL, NULL, 1},
      {"fitted", x, r->y_fit[d], (size_t)n, NULL, NULL, 2},
  };
  const char *base = strrchr(tr->path, '/');
  char title[640];
  snprintf(title, sizeof title, "droprig fit, drop %d (%s): residual RMS %.3g %s", d + 1, base ? base + 1 : tr->path,
           r->drop_rms[d], tr->kind == DR_TRACE_FORCE ? "N" : "g");
  dr_plot_def def = dr_default_plot_def();
  def.title = title;
  def.xlabel = "time since the fitted first contact (ms)";
  def.ylabel = tr->kind == DR_TRACE_FORCE ? "vertical ground force (N)" : "specific force (g)";
  dr_refline ref = {1, 0.0, "contact", -1};
  def.refs = &ref;
  def.nrefs = 1;
  dr_rc rc = dr_plot_lines(png, &def, s, 3, err, errlen);
  free(x);
  return rc;
}

static int parse_real(const char *opt, const char *v, double lo, double hi, double *out) {
  char *end;
  double x = strtod(v, &end);
  if (end == v || *end || !(x >= lo && x <= hi)) {
    fprintf(stderr, "droprig fit: option '--%s': value '%s' is not a number in [%g, %g]\n", opt, v, lo, hi);
    return -1;
  }
  *out = x;
  return 0;
}

int dr_cmd_fit(int argc, char **argv) {
  const char *data[DR_FIT_MAX_DROPS], *manifests[DR_FIT_MAX_DROPS], *keys = NULL, *outdir = NULL;
  int ndata = 0, nman = 0, json = 0, force = 0;
  dr_cli_scenario sc = {0};
  dr_fit_options opt = dr_fit_default_options();
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_fit_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    int s = dr_cli_scenario_opt(&sc, "fit", id, p.val);
    if (s < 0) return DR_EXIT_USAGE;
    if (s) continue;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        fprintf(stderr, "droprig fit: unexpected argument '%s' (traces go with --data)\n", p.val);
        return DR_EXIT_USAGE;
      case OPT_DATA:
      case OPT_MANIFEST:
        if ((id == OPT_DATA ? ndata : nman) >= DR_FIT_MAX_DROPS) {
          fprintf(stderr, "droprig fit: more than %d drops\n", DR_FIT_MAX_DROPS);
          return DR_EXIT_USAGE;
        }
        if (id == OPT_DATA) data[ndata++] = p.val;
        else manifests[nman++] = p.val;
        break;
      case OPT_FIT: keys = p.val; break;
      case OPT_SENSOR: snprintf(opt.sensor, sizeof opt.sensor, "%s", p.val); break;
      case OPT_WINDOW:
        if (parse_real("window", p.val, 1e-3, 10.0, &opt.window)) return DR_EXIT_USAGE;
        break;
      case OPT_MAXITER: {
        unsigned long long n;
        if (dr_cli_parse_count("fit", "--max-iter", p.val, 1, 10000, &n)) return DR_EXIT_USAGE;
        opt.max_iter = (int)n;
        break;
      }
      case OPT_JSON: json = 1; break;
      case OPT_FORCE: force = 1; break;
      case 'o': outdir = p.val; break;
      case 'v': opt.verbose = 1; break;
    }
  }
  if (ndata + nman == 0 || !keys) {
    fprintf(stderr, "droprig fit: %s is required (droprig fit --help)\n", keys ? "--data or --manifest" : "--fit");
    return DR_EXIT_USAGE;
  }
  if (strlen(opt.sensor) >= sizeof opt.sensor - 1) {
    fprintf(stderr, "droprig fit: --sensor '%s': no such part\n", opt.sensor);
    return DR_EXIT_USAGE;
  }
  char err[2048];
  /* the keys first: an unknown key is refused before any trace is read */
  dr_fit_param par[DR_FIT_MAX_KEYS];
  int np = 0;
  {
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", keys);
    char *save = NULL;
    for (char *k = strtok_r(buf, ",", &save); k; k = strtok_r(NULL, ",", &save)) {
      while (*k == ' ') k++;
      if (np >= DR_FIT_MAX_KEYS) {
        fprintf(stderr, "droprig fit: --fit: more than %d keys\n", DR_FIT_MAX_KEYS);
        return DR_EXIT_USAGE;
      }
      for (int j = 0; j < np; j++)
        if (!strcmp(par[j].name, k)) {
          fprintf(stderr, "droprig fit: --fit: key '%s' given twice\n", k);
          return DR_EXIT_USAGE;
        }
      if (dr_fit_param_lookup(k, &par[np], err, sizeof err) != DR_OK) {
        fprintf(stderr, "droprig fit: %s\n", err);
        return DR_EXIT_USAGE;
      }
      np++;
    }
    if (np == 0) {
      fprintf(stderr, "droprig fit: --fit: no key given\n");
      return DR_EXIT_USAGE;
    }
  }
  if (outdir) { /* checked now, created only once the fit succeeded */
    struct stat st;
    if (stat(outdir, &st) == 0 && !S_ISDIR(st.st_mode)) {
      fprintf(stderr, "droprig fit: -o %s: exists and is not a directory\n", outdir);
      return DR_EXIT_USAGE;
    }
    /* a fit already in DIR is not replaced without --force (checked before the fit runs) */
    static const char *const mine[] = {"fit.yaml", "fit-values.yaml", "fit.json", "fit.png", "fit.csv"};
    for (size_t i = 0; !force && i < sizeof mine / sizeof mine[0]; i++) {
      char path[1200];
      snprintf(path, sizeof path, "%s/%s", outdir, mine[i]);
      if (stat(path, &st) == 0) {
        fprintf(stderr, "droprig fit: -o %s: %s exists; use --force to replace the fit in it\n", outdir, mine[i]);
        return DR_EXIT_USAGE;
      }
    }
  }
  dr_spec base;
  int rc = dr_cli_load_spec(&sc, &base);
  if (rc) return rc;
  dr_fit_drop *drops = calloc(DR_FIT_MAX_DROPS, sizeof *drops);
  dr_fit_result *res = calloc(1, sizeof *res);
  int nd = 0;
  if (!drops || !res) {
    fprintf(stderr, "droprig fit: out of memory\n");
    free(drops);
    free(res);
    return DR_EXIT_FAIL;
  }
  for (int i = 0; i < ndata && rc == 0; i++) {
    if ((rc = dr_trace_read(data[i], &drops[nd].trace, err, sizeof err)) != DR_OK)
      fprintf(stderr, "droprig fit: %s\n", err);
    else nd++;
  }
  for (int i = 0; i < nman && rc == 0; i++)
    if ((rc = dr_fit_read_manifest(manifests[i], drops, &nd, DR_FIT_MAX_DROPS, err, sizeof err)) != DR_OK)
      fprintf(stderr, "droprig fit: %s\n", err);
  if (rc == 0 && (rc = dr_fit_run(&base, drops, nd, par, np, &opt, res, err, sizeof err)) != DR_OK)
    fprintf(stderr, "droprig fit: %s\n", err);
  if (rc == 0) {
    if (json) dr_fit_write_json(res, stdout);
    else dr_fit_write_text(res, drops, stdout);
    fflush(stdout);
  }
  if (rc == 0 && outdir) {
    if (mkdir(outdir, 0777) != 0 && errno != EEXIST) {
      fprintf(stderr, "droprig fit: -o %s: cannot create: %s\n", outdir, strerror(errno));
      rc = DR_EXIT_FAIL;
    }
    out_arg oa = {res, drops, 0};
    if (rc == 0 && (write_out(outdir, "fit.json", fmt_json, &oa) || write_out(outdir, "fit.yaml", fmt_yaml, &oa) ||
                    write_out(outdir, "fit-values.yaml", fmt_values, &oa)))
      rc = DR_EXIT_FAIL;
    for (int d = 0; d < nd && rc == 0; d++) {
      char name[64], png[1200];
      oa.d = d;
      if (d == 0) snprintf(name, sizeof name, "fit.csv");
      else snprintf(name, sizeof name, "fit-%d.csv", d + 1);
      if (write_out(outdir, name, fmt_csv, &oa)) rc = DR_EXIT_FAIL;
      if (d == 0) snprintf(png, sizeof png, "%s/fit.png", outdir);
      else snprintf(png, sizeof png, "%s/fit-%d.png", outdir, d + 1);
      if (rc == 0 && fit_plot(res, drops, d, png, err, sizeof err) != DR_OK) {
        fprintf(stderr, "droprig fit: %s\n", err);
        rc = DR_EXIT_FAIL;
      }
    }
    if (rc == 0 && !json) printf("droprig fit: wrote fit.yaml, fit-values.yaml, fit.json, fit.png, fit.csv in %s\n", outdir);
  }
  dr_fit_result_free(res);
  for (int d = 0; d < nd; d++) dr_trace_free(&drops[d].trace);
  free(drops);
  free(res);
  return rc;
}
