/* fit_out.c: the outputs of `droprig fit`: text, JSON, fit.yaml (values and dispersions),
 * the trace CSV (the overlay figure: src/cli/cmd_fit.c, with analysis/plot.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fit.h"
#include "json.h" /* the one JSON writer: RFC 8259 escaping, non-finite as null */

static const char *kind_column(int kind) { return kind == DR_TRACE_FORCE ? "force_N" : "accel_g"; }
static const char *kind_unit(int kind) { return kind == DR_TRACE_FORCE ? "N" : "g"; }

void dr_fit_write_json(const dr_fit_result *r, FILE *f) {
  fputs("{\"fit\": {", f);
  for (int j = 0; j < r->np; j++) {
    fprintf(f, "%s", j ? ", " : "");
    dr_json_put_string(f, r->param[j].name);
    fputs(": {\"value\": ", f);
    dr_json_put_number(f, r->value[j]);
    fputs(", \"ci95\": [", f);
    dr_json_put_number(f, r->lo[j]);
    fputs(", ", f);
    dr_json_put_number(f, r->hi[j]);
    fputs("], \"sd\": ", f);
    dr_json_put_number(f, r->sd[j]);
    fputs(", \"start\": ", f);
    dr_json_put_number(f, r->start[j]);
    fprintf(f, ", \"unit\": ");
    dr_json_put_string(f, r->param[j].key->unit);
    fprintf(f, ", \"poorly_identified\": %s, \"why\": ", r->poor[j] ? "true" : "false");
    dr_json_put_string(f, r->why[j]);
    fputs("}", f);
  }
  fputs("}, \"rms\": ", f);
  dr_json_put_number(f, r->rms);
  fprintf(f, ", \"n\": %d, \"correlation\": [", r->n);
  for (int i = 0; i < r->np; i++) {
    fprintf(f, "%s[", i ? ", " : "");
    for (int j = 0; j < r->np; j++) {
      if (j) fputs(", ", f);
      dr_json_put_number(f, r->corr[i][j]);
    }
    fputs("]", f);
  }
  fputs("], \"keys\": [", f);
  for (int j = 0; j < r->np; j++) {
    fprintf(f, "%s", j ? ", " : "");
    dr_json_put_string(f, r->param[j].name);
  }
  fputs("], \"rms_start\": ", f);
  dr_json_put_number(f, r->rms_start);
  fprintf(f, ", \"dof\": %d, \"t_quantile\": ", r->dof);
  dr_json_put_number(f, r->tq);
  fprintf(f, ", \"trials\": %d, \"iterations\": %d, \"converged\": %s, ", r->trials, r->iterations,
          r->status == 0 ? "true" : "false");
  fputs("\"stop\": ", f);
  dr_json_put_string(f, r->stop);
  fputs(", \"drops\": [", f);
  for (int d = 0; d < r->ndrops; d++) {
    fprintf(f, "%s{\"t_contact\": ", d ? ", " : "");
    dr_json_put_number(f, r->t_contact[d]);
    fputs(", \"t_contact_sd\": ", f);
    dr_json_put_number(f, r->t_contact_sd[d]);
    fputs(", \"rms\": ", f);
    dr_json_put_number(f, r->drop_rms[d]);
    fputs(", \"noise\": ", f);
    dr_json_put_number(f, r->noise[d]);
    fprintf(f, ", \"misfit\": %s, \"samples\": %d}", r->misfit[d] ? "true" : "false", r->count[d]);
  }
  fputs("]}\n", f);
}

void dr_fit_write_text(const dr_fit_result *r, const dr_fit_drop *drops, FILE *f) {
  fprintf(f, "droprig fit: %d drop%s, %d samples fitted, %d trials, %d iterations%s%s%s\n", r->ndrops,
          r->ndrops > 1 ? "s" : "", r->n, r->trials, r->iterations, r->status == 0 ? "" : " (not converged: ",
          r->status == 0 ? "" : r->stop, r->status == 0 ? "" : ")");
  for (int d = 0; d < r->ndrops; d++) {
    const dr_trace *tr = &drops[d].trace;
    double rate = (tr->n - 1) / (tr->t[tr->n - 1] - tr->t[0]);
    fprintf(f, "  drop %d  %s: %s, %d samples at %.0f Hz; contact at %.6f s (sd %.2g s), RMS %.4g %s\n", d + 1,
            tr->path, kind_column(tr->kind), r->count[d], rate, r->t_contact[d], r->t_contact_sd[d],
            r->drop_rms[d], kind_unit(tr->kind));
  }
  fprintf(f, "  %-24s %12s %12s   %-27s %10s\n", "key", "start", "fitted", "95 % interval", "sd");
  for (int j = 0; j < r->np; j++) {
    char ci[64];
    snprintf(ci, sizeof ci, "[%.5g, %.5g]", r->lo[j], r->hi[j]);
    fprintf(f, "  %-24s %12.6g %12.6g   %-27s %10.3g %s%s\n", r->param[j].name, r->start[j], r->value[j], ci, r->sd[j],
            r->param[j].key->unit, r->poor[j] ? "  POORLY IDENTIFIED" : "");
  }
  const char *unit = kind_unit(drops[0].trace.kind);
  int mixed = 0;
  for (int d = 1; d < r->ndrops; d++) mixed |= drops[d].trace.kind != drops[0].trace.kind;
  fprintf(f, "  residual RMS %.4g %s (start %.4g); 95 %% intervals with t(0.975, %d) = %.4f\n", r->rms,
          mixed ? "(mixed units)" : unit, r->rms_start, r->dof, r->tq);
  if (r->np > 1) {
    fprintf(f, "  correlation\n");
    for (int i = 0; i < r->np; i++) {
      fprintf(f, "    %-24s", r->param[i].name);
      for (int j = 0; j < r->np; j++) {
        if (isfinite(r->corr[i][j])) fprintf(f, " %7.3f", r->corr[i][j]);
        else fprintf(f, " %7s", "-");
      }
      fputc('\n', f);
    }
  }
  for (int d = 0; d < r->ndrops; d++)
    if (r->misfit[d])
      fprintf(f, "  ** drop %d: residual RMS %.4g is %.1f times the trace's own noise before contact (%.3g): a local "
              "minimum or a model that cannot follow the data; try other start values (--set) **\n", d + 1,
              r->drop_rms[d], r->drop_rms[d] / r->noise[d], r->noise[d]);
  for (int j = 0; j < r->np; j++)
    if (r->poor[j])
      fprintf(f, "  poorly identified: %s: %s; see docs/calibration.md for the drops and sample rate that "
              "identify it\n", r->param[j].name, r->why[j]);
}

/* the dispersion of key j: normal(value, sd), or truncated to the key's range when 6 sd do not fit */
static int dispersion_text(const dr_fit_result *r, int j, char *buf, size_t len) {
  double v = r->value[j], s = r->sd[j], lo = r->param[j].key->lo, hi = r->param[j].key->hi;
  if (!(s > 0) || !isfinite(s)) return 0;
  if (v - 6 * s >= lo && v + 6 * s <= hi) snprintf(buf, len, "normal(%.9g, %.6g)", v, s);
  else snprintf(buf, len, "truncnormal(%.9g, %.6g, %.9g, %.9g)", v, s, fmax(lo, v - 6 * s), fmin(hi, v + 6 * s));
  return 1;
}

void dr_fit_write_yaml(const dr_fit_result *r, const dr_fit_drop *drops, int values_only, FILE *f) {
  fprintf(f, "# %s: written by droprig fit from %d drop%s:", values_only ? "fit-values.yaml" : "fit.yaml",
          r->ndrops, r->ndrops > 1 ? "s" : "");
  for (int d = 0; d < r->ndrops; d++) fprintf(f, " %s", drops[d].trace.path);
  fprintf(f, "\n# residual RMS %.4g over %d samples; 95 %% intervals with t(0.975, %d) = %.4f\n", r->rms, r->n,
          r->dof, r->tq);
  if (values_only)
    fprintf(f, "# the fitted values alone, for a scenario file: include: fit-values.yaml\n");
  else
    fprintf(f, "# for a campaign (values and their dispersions): include: [SCENARIO.yaml, fit.yaml]\n"
            "# the dispersions are independent normals with the fitted sd: correlations between the keys\n"
            "# (droprig fit prints them) are not carried\n");
  for (int j = 0; j < r->np; j++)
    fprintf(f, "%s: %.9g  # %s, 95 %% [%.6g, %.6g], sd %.4g%s%s\n", r->param[j].name, r->value[j],
            r->param[j].key->unit, r->lo[j], r->hi[j], r->sd[j], r->poor[j] ? "; POORLY IDENTIFIED: " : "",
            r->poor[j] ? r->why[j] : "");
  if (values_only) return;
  fprintf(f, "dispersions:\n");
  for (int j = 0; j < r->np; j++) {
    char text[256];
    if (dispersion_text(r, j, text, sizeof text))
      fprintf(f, "  %s: %s%s\n", r->param[j].name, text, r->poor[j] ? "  # poorly identified: see fit output" : "");
    else
      fprintf(f, "  # %s: not dispersed (sd %g)\n", r->param[j].name, r->sd[j]);
  }
}

void dr_fit_write_trace_csv(const dr_fit_result *r, const dr_fit_drop *drops, int d, FILE *f) {
  const dr_trace *tr = &drops[d].trace;
  const char *col = kind_column(tr->kind);
  fprintf(f, "t_s,%s,start_%s,fitted_%s\n", col, col, col);
  for (int k = 0; k < r->count[d]; k++) {
    int i = r->first[d] + k;
    fprintf(f, "%.9g,%.9g,%.9g,%.9g\n", tr->t[i], tr->y[i], r->y_start[d][k], r->y_fit[d][k]);
  }
}
