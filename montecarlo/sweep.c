/* sweep.c: design studies on top of the campaign driver (see sweep.h). */
#define _POSIX_C_SOURCE 200809L
#include "sweep.h"
#include "outcomes.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "config.h"
#include "fsutil.h"
#include "droprig.h"
#include "stats.h"
#include "summary.h"

#define Z95 1.959963984540054

/* ------------------------------------------------------------------ loading */

static char *trim(char *s) {
  while (isspace((unsigned char)*s)) s++;
  size_t n = strlen(s);
  while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
  if (n >= 2 && (s[0] == '"' || s[0] == '\'') && s[n - 1] == s[0]) {
    s[n - 1] = '\0';
    s++;
  }
  return s;
}

static int starts_section(const char *key, const char *sec) {
  size_t n = strlen(sec);
  return !strncmp(key, sec, n) && (key[n] == '.' || key[n] == '\0');
}

int dr_study_is_study_file(const char *path) {
  dr_config_doc doc;
  char err[1024];
  if (dr_config_read(path, &doc, err, sizeof err) != 0) return 0;
  int found = 0;
  for (int i = 0; i < doc.n && !found; i++) found = starts_section(doc.e[i].key, "design");
  dr_config_free(&doc);
  return found;
}

/* one level text, checked as a value of the key; its field value into *v */
static int check_level(const dr_spec_key *k, const char *text, const char *src, double *v, char *err,
                       size_t errlen) {
  dr_spec scratch = dr_default_spec();
  if (dr_spec_set(&scratch, k, text, src, err, errlen) != 0) return -1;
  *v = dr_spec_get(&scratch, k, 0);
  return 0;
}

static int add_level(dr_study_var *v, const dr_spec_key *k, const char *text, const char *src, char *err,
                     size_t errlen) {
  if (v->nlevels >= DR_STUDY_MAX_LEVELS) {
    snprintf(err, errlen, "%s: more than %d levels", src, DR_STUDY_MAX_LEVELS);
    return -1;
  }
  if (!*text || strlen(text) >= sizeof v->level[0]) {
    snprintf(err, errlen, "%s: level '%s' is empty or too long", src, text);
    return -1;
  }
  if (check_level(k, text, src, &v->value[v->nlevels], err, errlen) != 0) return -1;
  for (int i = 0; i < v->nlevels; i++)
    if (v->value[i] == v->value[v->nlevels]) {
      snprintf(err, errlen, "%s: level '%s' is listed twice", src, text);
      return -1;
    }
  snprintf(v->level[v->nlevels++], sizeof v->level[0], "%s", text);
  return 0;
}

/* "[a, b, c]", "linspace(a, b, n)" or one value */
static int parse_var(dr_study_var *v, const char *key, const char *text, const char *file, int line, char *err,
                     size_t errlen) {
  memset(v, 0, sizeof *v);
  snprintf(v->key, sizeof v->key, "%s", key);
  snprintf(v->source, sizeof v->source, "%s:%d", file, line);
  snprintf(v->text, sizeof v->text, "%s", text);
  char src[600];
  snprintf(src, sizeof src, "%s: design.%s", v->source, key);
  const dr_spec_key *k = dr_spec_find(key);
  if (!k) {
    const char *near = dr_spec_nearest_key(key);
    snprintf(err, errlen, "%s: unknown key '%s' (value '%s'); %s%s%s`droprig config --keys` lists the keys", src, key,
             text, near ? "did you mean '" : "", near ? near : "", near ? "'? " : "");
    return -1;
  }
  if (k->kind == DR_KIND_V) {
    snprintf(err, errlen, "%s: '%s' is a 3-vector; design variables are scalar keys", src, key);
    return -1;
  }
  char buf[512];
  snprintf(buf, sizeof buf, "%s", text);
  char *t = trim(buf);
  if (t[0] == '[') {
    size_t n = strlen(t);
    if (n < 2 || t[n - 1] != ']') goto bad;
    t[n - 1] = '\0';
    for (char *p = t + 1;;) {
      char *comma = strchr(p, ',');
      if (comma) *comma = '\0';
      if (add_level(v, k, trim(p), src, err, errlen) != 0) return -1;
      if (!comma) break;
      p = comma + 1;
    }
  } else if (!strncmp(t, "linspace(", 9)) {
    double a, b;
    int n, used = 0;
    if (sscanf(t + 9, " %lf , %lf , %d )%n", &a, &b, &n, &used) != 3 || t[9 + used] != '\0') goto bad;
    if (n < 1 || n > DR_STUDY_MAX_LEVELS || (n > 1 && !(a != b))) {
      snprintf(err, errlen, "%s: %s: need n in [1, %d] and a != b", src, text, DR_STUDY_MAX_LEVELS);
      return -1;
    }
    if (k->kind != DR_KIND_F && k->kind != DR_KIND_I) {
      snprintf(err, errlen, "%s: %s: linspace() needs a numeric key; '%s' takes [name, ...]", src, text, key);
      return -1;
    }
    for (int i = 0; i < n; i++) {
      char lv[64];
      double x = n == 1 ? a : a + (b - a) * i / (n - 1);
      snprintf(lv, sizeof lv, k->kind == DR_KIND_I ? "%.0f" : "%.10g", x);
      if (add_level(v, k, lv, src, err, errlen) != 0) return -1;
    }
  } else {
    if (add_level(v, k, t, src, err, errlen) != 0) return -1;
  }
  if (v->nlevels == 0) goto bad;
  return 0;
bad:
  snprintf(err, errlen, "%s: value '%s' is not a list [v1, v2, ...], linspace(a, b, n) or one value", src, text);
  return -1;
}

void dr_study_free(dr_study *s) {
  if (!s) return;
  free(s->study_yaml);
  free(s->e);
  free(s);
}

void dr_study_point_levels(const dr_study *s, int k, int *lv) {
  for (int j = s->nvars - 1; j >= 0; j--) {
    lv[j] = k % s->v[j].nlevels;
    k /= s->v[j].nlevels;
  }
}

void dr_study_point_label(const dr_study *s, int k, char *buf, size_t len) {
  int lv[DR_STUDY_MAX_VARS];
  dr_study_point_levels(s, k, lv);
  size_t n = 0;
  buf[0] = '\0';
  for (int j = 0; j < s->nvars && n < len; j++)
    n += (size_t)snprintf(buf + n, len - n, "%s%s=%s", j ? ", " : "", s->v[j].key, s->v[j].level[lv[j]]);
}

static void put_yaml_value(FILE *f, const char *v) {
  if (v[0] == '[') {
    fputs(v, f);
    return;
  }
  fputc('"', f);
  for (const char *p = v; *p; p++) {
    if (*p == '"' || *p == '\\') fputc('\\', f);
    fputc(*p, f);
  }
  fputc('"', f);
}

/* the campaign file text of point k: every resolved key, the design keys at its levels */
static char *point_yaml(const dr_study *s, int k) {
  char *buf = NULL, label[1024];
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  int lv[DR_STUDY_MAX_VARS], done[DR_STUDY_MAX_VARS] = {0};
  dr_study_point_levels(s, k, lv);
  dr_study_point_label(s, k, label, sizeof label);
  fprintf(f, "# droprig sweep: design point %d of %d of %s: %s\n", k, s->npoints, s->source, label);
  for (int i = 0; i < s->nentries; i++) {
    const char *val = s->e[i].value;
    for (int j = 0; j < s->nvars; j++)
      if (!strcmp(s->e[i].key, s->v[j].key)) val = s->v[j].level[lv[j]], done[j] = 1;
    fprintf(f, "%s: ", s->e[i].key);
    put_yaml_value(f, val);
    fputc('\n', f);
  }
  for (int j = 0; j < s->nvars; j++)
    if (!done[j]) {
      fprintf(f, "%s: ", s->v[j].key);
      put_yaml_value(f, s->v[j].level[lv[j]]);
      fputc('\n', f);
    }
  fclose(f);
  return buf;
}

static int write_file(const char *path, const char *text, char *err, size_t errlen) {
  char tmp[1200];
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
    return -1;
  }
  size_t n = strlen(text), w = fwrite(text, 1, n, f);
  int e = w != n ? errno : 0;
  if (fclose(f) != 0 && !e) e = errno;
  if (e || rename(tmp, path) != 0) {
    if (!e) e = errno;
    remove(tmp);
    snprintf(err, errlen, "%s: write failed: %s", path, strerror(e));
    return -1;
  }
  return 0;
}

/* dr_study_point_campaign from point k's YAML text (point_yaml), which stays the caller's */
static dr_rc point_campaign(const dr_study *s, int k, const char *text, const char *yaml_path, dr_campaign **out,
                            char *err, size_t errlen) {
  *out = NULL;
  char tmp[512], label[1024], inner[2048];
  const char *path = yaml_path;
  if (!path) {
    const char *td = getenv("TMPDIR");
    snprintf(tmp, sizeof tmp, "%s/droprig-study-XXXXXX", td && td[0] ? td : "/tmp");
    int fd = mkstemp(tmp);
    if (fd < 0) {
      snprintf(err, errlen, "%s: cannot create a temporary file: %s", tmp, strerror(errno));
      return DR_FAIL;
    }
    close(fd);
    path = tmp;
  }
  dr_rc rc = write_file(path, text, inner, sizeof inner) == 0 ? DR_OK : DR_FAIL;
  if (rc == 0) rc = dr_campaign_load(path, &s->ov, out, inner, sizeof inner);
  if (!yaml_path) unlink(tmp);
  if (rc != 0) {
    /* name the study, not the generated temporary file */
    char msg[2048];
    const char *hit = yaml_path ? NULL : strstr(inner, tmp);
    if (hit) snprintf(msg, sizeof msg, "%.*s(generated from %s)%s", (int)(hit - inner), inner, s->source, hit + strlen(tmp));
    else snprintf(msg, sizeof msg, "%s", inner);
    dr_study_point_label(s, k, label, sizeof label);
    snprintf(err, errlen, "%s: design point %d (%s): %s", s->source, k, label, msg);
  }
  return rc;
}

dr_rc dr_study_point_campaign(const dr_study *s, int k, const char *yaml_path, dr_campaign **out, char *err,
                              size_t errlen) {
  *out = NULL;
  char *text = point_yaml(s, k);
  if (!text) {
    snprintf(err, errlen, "%s: out of memory", s->source);
    return DR_FAIL;
  }
  dr_rc rc = point_campaign(s, k, text, yaml_path, out, err, errlen);
  free(text);
  return rc;
}

dr_rc dr_study_load(const char *path, const dr_campaign_overrides *ov, dr_study **out, char *err, size_t errlen) {
  *out = NULL;
  dr_study *s = calloc(1, sizeof *s);
  dr_config_doc doc;
  if (!s) {
    snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  }
  snprintf(s->source, sizeof s->source, "%s", path);
  if (ov) s->ov = *ov;
  dr_rc rrc = dr_config_read(path, &doc, err, errlen);
  if (rrc != DR_OK) {
    free(s);
    return rrc;
  }
  int rc = 0;
  s->e = calloc((size_t)(doc.n ? doc.n : 1), sizeof *s->e);
  s->study_yaml = malloc(strlen(doc.text ? doc.text : "") + 1);
  if (!s->e || !s->study_yaml) {
    snprintf(err, errlen, "%s: out of memory", path);
    rc = DR_FAIL;
  } else {
    strcpy(s->study_yaml, doc.text ? doc.text : "");
  }
  for (int i = 0; i < doc.n && rc == 0; i++) {
    const dr_config_entry *e = &doc.e[i];
    if (starts_section(e->key, "design")) {
      if (!e->key[6]) {
        snprintf(err, errlen, "%s:%d: key 'design': expected a mapping KEY: [levels]", e->file, e->line);
        rc = -1;
        break;
      }
      const char *key = e->key + 7;
      int slot = -1;
      for (int j = 0; j < s->nvars; j++)
        if (!strcmp(s->v[j].key, key)) slot = j; /* a later file overrides an included one */
      if (slot < 0) {
        if (s->nvars >= DR_STUDY_MAX_VARS) {
          snprintf(err, errlen, "%s:%d: design.%s: more than %d design variables", e->file, e->line, key,
                   DR_STUDY_MAX_VARS);
          rc = -1;
          break;
        }
        slot = s->nvars++;
      }
      rc = parse_var(&s->v[slot], key, e->value, e->file, e->line, err, errlen);
      continue;
    }
    int slot = -1;
    for (int j = 0; j < s->nentries; j++)
      if (!strcmp(s->e[j].key, e->key)) slot = j;
    if (slot < 0) slot = s->nentries++;
    snprintf(s->e[slot].key, sizeof s->e[slot].key, "%s", e->key);
    snprintf(s->e[slot].value, sizeof s->e[slot].value, "%s", e->value);
  }
  int paired = 0;
  for (int j = 0; j < s->nentries && rc == 0; j++) {
    if (!strcmp(s->e[j].key, "campaign.paired"))
      paired = !strcmp(s->e[j].value, "true") || !strcmp(s->e[j].value, "yes") || !strcmp(s->e[j].value, "on") ||
               !strcmp(s->e[j].value, "1");
  }
  for (int v = 0; v < s->nvars && rc == 0; v++) {
    char dk[200];
    snprintf(dk, sizeof dk, "dispersions.%s", s->v[v].key);
    for (int j = 0; j < s->nentries && rc == 0; j++)
      if (!strcmp(s->e[j].key, dk) || (!strncmp(s->e[j].key, dk, strlen(dk)) && s->e[j].key[strlen(dk)] == '.')) {
        snprintf(err, errlen, "%s: design.%s: the key is also dispersed (%s); a design variable takes fixed levels",
                 s->v[v].source, s->v[v].key, s->e[j].key);
        rc = -1;
      }
    if (rc == 0 && paired && !strcmp(s->v[v].key, "controller.mode")) {
      snprintf(err, errlen, "%s: design.controller.mode: a paired study sets controller.mode itself (off, then "
               "campaign.device_mode); set paired: false to sweep the mode", s->v[v].source);
      rc = -1;
    }
  }
  dr_config_free(&doc);
  if (rc == 0 && s->nvars == 0) {
    snprintf(err, errlen, "%s: no design: section (a study file names design variables; use droprig campaign "
             "for a single campaign)", path);
    rc = -1;
  }
  if (rc == 0) {
    long np = 1;
    for (int v = 0; v < s->nvars; v++) np *= s->v[v].nlevels;
    if (np > DR_STUDY_MAX_POINTS) {
      snprintf(err, errlen, "%s: the design has %ld points, more than %d", path, np, DR_STUDY_MAX_POINTS);
      rc = -1;
    }
    s->npoints = (int)np;
  }
  /* every point's campaign must load: sampled specs of its first draw validate and build */
  for (int k = 0; k < s->npoints && rc == 0; k++) {
    dr_campaign *c;
    rc = dr_study_point_campaign(s, k, NULL, &c, err, errlen);
    if (rc == 0) {
      if (k == 0) s->n_per_point = c->n_trials, s->paired = c->paired;
      dr_campaign_free(c);
    }
  }
  if (rc == 0 && (long)s->n_per_point * s->npoints > 100000000L) {
    snprintf(err, errlen, "%s: %d design points x %d trials is too many trials", path, s->npoints, s->n_per_point);
    rc = -1;
  }
  if (rc != 0) { /* the dr_rc of a callee, else (-1) a bad key or value of the file */
    dr_study_free(s);
    return rc > 0 ? (dr_rc)rc : DR_BAD_INPUT;
  }
  *out = s;
  return DR_OK;
}

/* ------------------------------------------------------------------ per-design summaries */

static double col_max(const dr_schema *s, const void *rows, size_t i, int col) {
  if (col < 0) return NAN;
  if (s->cols[col].type == DR_COL_I32) return (double)*dr_row_i32(s, (void *)rows, i, col);
  const double *v = dr_row_f64(s, (void *)rows, i, col);
  double m = v[0];
  for (int k = 1; k < s->cols[col].count; k++) m = v[k] > m || isnan(m) ? v[k] : m;
  return m;
}

/* columns of /summary/design_retention and design_paired, listed once:
 * X(id, name, type, unit, doc) */
#define DR_DRT_COLS(X)                                                                          \
  X(DESIGN, "design", DR_COL_I32, "-", "design point (row of /designs)")                       \
  X(DEVICE, "device", DR_COL_I32, "-", "0 device off, 1 on")                                   \
  X(N, "n", DR_COL_I32, "-", "ok trials")                                                      \
  X(RET, "retained", DR_COL_I32, "-", "retained trials")                                       \
  X(RATE, "rate", DR_COL_F64, "-", "retained / n")                                             \
  X(LO, "wilson_lo", DR_COL_F64, "-", "95 % Wilson interval, lower end")                       \
  X(HI, "wilson_hi", DR_COL_F64, "-", "95 % Wilson interval, upper end")                       \
  X(TIP, "tipped", DR_COL_I32, "-", "trials with tipped_over 1; -1: the results have no such field") \
  X(TRATE, "tip_rate", DR_COL_F64, "-", "tipped / tip_n (the determined trials, outcomes.h)")  \
  X(TLO, "tip_lo", DR_COL_F64, "-", "95 % Wilson interval of tip_rate, lower end")             \
  X(THI, "tip_hi", DR_COL_F64, "-", "95 % Wilson interval of tip_rate, upper end")             \
  X(M95, "arm_moment_p95", DR_COL_F64, "N m", "p95 of each trial's largest arm root moment")   \
  X(MMAX, "arm_moment_max", DR_COL_F64, "N m", "largest arm root moment of any trial")         \
  X(F95, "arm_force_p95", DR_COL_F64, "N", "p95 of loads_arm_peak_force")                      \
  X(FAILED, "n_failed", DR_COL_I32, "-", "trials with status != ok")                          \
  X(TIPN, "tip_n", DR_COL_I32, "-", "ok trials with a tip-over verdict (came to rest); -1: no tipped_over") \
  X(TIPU, "tip_undetermined", DR_COL_I32, "-", "ok trials that did not come to rest: no tip-over verdict")
#define DR_DRP_COLS(X)                                                                          \
  X(DESIGN, "design", DR_COL_I32, "-", "design point (row of /designs)")                       \
  X(N, "n_pairs", DR_COL_I32, "-", "pairs with both halves ok")                                \
  X(BOTH, "both", DR_COL_I32, "-", "retained off and on")                                      \
  X(OFF, "off_only", DR_COL_I32, "-", "retained off, lost on (McNemar b)")                     \
  X(ON, "on_only", DR_COL_I32, "-", "lost off, retained on (McNemar c)")                       \
  X(NEITHER, "neither", DR_COL_I32, "-", "lost off and on")                                    \
  X(CHI2, "mcnemar_chi2", DR_COL_F64, "-", "McNemar statistic with continuity correction")     \
  X(P, "mcnemar_p", DR_COL_F64, "-", "exact two-sided binomial p")                             \
  X(DELTA, "delta_rate", DR_COL_F64, "-", "retention on - off over the pairs")

#define DR_COL_ID_T(id, name, type, unit, doc) DRT_##id,
#define DR_COL_ID_P(id, name, type, unit, doc) DRP_##id,
enum { DR_DRT_COLS(DR_COL_ID_T) DRT_NCOL };
enum { DR_DRP_COLS(DR_COL_ID_P) DRP_NCOL };
#define DR_COL_ADD(id, name, type, unit, doc) dr_schema_add(s, name, type, 1, unit, doc);
static void drt_schema(dr_schema *s) {
  dr_schema_init(s);
  DR_DRT_COLS(DR_COL_ADD)
  dr_schema_finish(s);
}
static void drp_schema(dr_schema *s) {
  dr_schema_init(s);
  DR_DRP_COLS(DR_COL_ADD)
  dr_schema_finish(s);
}

static void put(const dr_schema *s, void *row, int col, double v) {
  if (s->cols[col].type == DR_COL_I32) *dr_row_i32(s, row, 0, col) = (int)v;
  else *dr_row_f64(s, row, 0, col) = v;
}

/* rows of design point k (its own schema, local indices) -> summary rows appended */
static int design_summary(const dr_schema *s, const void *rows, size_t n, int k, int paired, int n_per,
                          const dr_schema *rs, char *rbuf, int *nr, const dr_schema *ps, char *pbuf, int *npair) {
  int cst = dr_schema_find(s, "status"), cdev = dr_schema_find(s, "device");
  int ctip = dr_schema_find(s, "tipped_over"), cmom = dr_schema_find(s, "loads_arm_root_moment_max");
  int cforce = dr_schema_find(s, "loads_arm_peak_force");
  double *mom = malloc((n ? n : 1) * sizeof *mom), *frc = malloc((n ? n : 1) * sizeof *frc);
  if (!mom || !frc) {
    free(mom), free(frc);
    return -1;
  }
  for (int dev = 0; dev < 2; dev++) {
    int nn = 0, ret = 0, failed = 0;
    dr_tip_count tc = {{0}};
    size_t nm = 0, nf = 0;
    double mmax = NAN;
    for (size_t i = 0; i < n; i++) {
      if (*dr_row_i32(s, (void *)rows, i, cdev) != dev) continue;
      if (*dr_row_i32(s, (void *)rows, i, cst) != 0) {
        failed++;
        continue;
      }
      nn++;
      ret += dr_summary_retained(s, rows, i);
      if (ctip >= 0) dr_tip_add(&tc, col_max(s, rows, i, ctip));
      double m = col_max(s, rows, i, cmom), fo = col_max(s, rows, i, cforce);
      if (isfinite(m)) {
        mom[nm++] = m;
        if (!(m <= mmax)) mmax = m;
      }
      if (isfinite(fo)) frc[nf++] = fo;
    }
    if (nn == 0 && failed == 0) continue;
    void *row = rbuf + (size_t)*nr * rs->row_size;
    memset(row, 0, rs->row_size);
    double lo, hi, tlo = NAN, thi = NAN;
    dr_wilson_interval(ret, nn, Z95, &lo, &hi);
    long tip = tc.n[DR_TIP_TIPPED], tn = dr_tip_determined(&tc);
    if (ctip >= 0) dr_wilson_interval((int)tip, (int)tn, Z95, &tlo, &thi);
    const double v[DRT_NCOL] = {k, dev, nn, ret, nn ? (double)ret / nn : NAN, lo, hi, ctip >= 0 ? tip : -1,
                                ctip >= 0 && tn ? (double)tip / tn : NAN, tlo, thi,
                                nm ? dr_quantile(mom, nm, 0.95) : NAN, mmax, nf ? dr_quantile(frc, nf, 0.95) : NAN,
                                failed, ctip >= 0 ? tn : -1, ctip >= 0 ? tc.n[DR_TIP_UNDETERMINED] : 0};
    for (int c = 0; c < DRT_NCOL; c++) put(rs, row, c, v[c]);
    (*nr)++;
  }
  free(mom), free(frc);
  if (!paired) return 0;
  /* pairs (2d, 2d + 1) of the point's local indices, both ok */
  int *pos = malloc((size_t)(n_per ? n_per : 1) * sizeof *pos);
  if (!pos) return -1;
  for (int i = 0; i < n_per; i++) pos[i] = -1;
  for (size_t i = 0; i < n; i++) {
    int idx = *dr_row_i32(s, (void *)rows, i, 0);
    if (idx >= 0 && idx < n_per && pos[idx] < 0) pos[idx] = (int)i;
  }
  int np = 0, both = 0, off_only = 0, on_only = 0, neither = 0, ron = 0, roff = 0;
  for (int d = 0; 2 * d + 1 < n_per; d++) {
    int a = pos[2 * d], b = pos[2 * d + 1];
    if (a < 0 || b < 0 || *dr_row_i32(s, (void *)rows, (size_t)a, cst) != 0 || *dr_row_i32(s, (void *)rows, (size_t)b, cst) != 0)
      continue;
    int x = dr_summary_retained(s, rows, (size_t)a), y = dr_summary_retained(s, rows, (size_t)b);
    np++, roff += x, ron += y;
    if (x && y) both++;
    else if (x) off_only++;
    else if (y) on_only++;
    else neither++;
  }
  free(pos);
  double chi2, p;
  dr_mcnemar(off_only, on_only, &chi2, &p);
  void *row = pbuf + (size_t)*npair * ps->row_size;
  memset(row, 0, ps->row_size);
  const double v[DRP_NCOL] = {k, np, both, off_only, on_only, neither, chi2, p, np ? (double)(ron - roff) / np : NAN};
  for (int c = 0; c < DRP_NCOL; c++) put(ps, row, c, v[c]);
  (*npair)++;
  return 0;
}

/* ------------------------------------------------------------------ /designs */

/* /designs: one row per design point (design, one column per study variable with its
 * value, n_trials) with the attributes variables, labels and levels */
static int write_designs(dr_h5 *h, const dr_study *s, char *err, size_t errlen) {
  int rc = -1;
  dr_schema *ds = malloc(sizeof *ds);
  char *buf = NULL, *labels = NULL, *vars = NULL, *levels = NULL;
  size_t ll = 0, lv = 0, lz = 0;
  FILE *fl = open_memstream(&labels, &ll), *fv = open_memstream(&vars, &lv), *fz = open_memstream(&levels, &lz);
  if (!ds || !fl || !fv || !fz) goto oom;
  dr_schema_init(ds);
  int ok = dr_schema_add(ds, "design", DR_COL_I32, 1, "-", "design point") == 0;
  for (int j = 0; j < s->nvars && ok; j++) {
    char name[160];
    snprintf(name, sizeof name, "%s", s->v[j].key);
    for (char *p = name; *p; p++)
      if (*p == '.') *p = '_';
    ok = dr_schema_add(ds, name, DR_COL_F64, 1, NULL, s->v[j].key) >= 0;
  }
  if (!ok || dr_schema_add(ds, "n_trials", DR_COL_I32, 1, "-", "trials of the design point") < 0) {
    snprintf(err, errlen, "%s: cannot lay out the /designs table (a study variable name too long?)", s->source);
    goto done;
  }
  dr_schema_finish(ds);
  if (!(buf = calloc((size_t)s->npoints, ds->row_size))) goto oom;
  for (int k = 0; k < s->npoints; k++) {
    int lvl[DR_STUDY_MAX_VARS];
    char lab[1024];
    dr_study_point_levels(s, k, lvl);
    dr_study_point_label(s, k, lab, sizeof lab);
    fprintf(fl, "%s%s", k ? "\n" : "", lab);
    *dr_row_i32(ds, buf, (size_t)k, 0) = k;
    for (int j = 0; j < s->nvars; j++) *dr_row_f64(ds, buf, (size_t)k, 1 + j) = s->v[j].value[lvl[j]];
    *dr_row_i32(ds, buf, (size_t)k, 1 + s->nvars) = s->n_per_point;
  }
  for (int j = 0; j < s->nvars; j++) {
    fprintf(fv, "%s%s", j ? "\n" : "", s->v[j].key);
    fprintf(fz, "%s%s: ", j ? "\n" : "", s->v[j].key);
    for (int l = 0; l < s->v[j].nlevels; l++) fprintf(fz, "%s%s", l ? ", " : "", s->v[j].level[l]);
  }
  fclose(fl), fclose(fv), fclose(fz);
  fl = fv = fz = NULL;
  if (dr_h5_write_table(h, "designs", ds, buf, (size_t)s->npoints, err, errlen) == 0 &&
      dr_h5_write_attr_str(h, "/designs", "variables", vars, err, errlen) == 0 &&
      dr_h5_write_attr_str(h, "/designs", "labels", labels, err, errlen) == 0 &&
      dr_h5_write_attr_str(h, "/designs", "levels", levels, err, errlen) == 0)
    rc = 0;
  goto done;
oom:
  snprintf(err, errlen, "%s: out of memory for the /designs table", s->source);
done:
  if (fl) fclose(fl);
  if (fv) fclose(fv);
  if (fz) fclose(fz);
  free(ds), free(buf), free(labels), free(vars), free(levels);
  return rc;
}

/* ------------------------------------------------------------------ running */

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

static void parts_path(const dr_study_run_opts *o, int k, const char *ext, char *buf, size_t len) {
  if (k < 0) snprintf(buf, len, "%s.parts", o->out_path);
  else snprintf(buf, len, "%s.parts/point_%d.%s", o->out_path, k, ext);
}

/* removes the files of a parts folder (only point_* and their temporaries) and the folder */
static void remove_parts(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return;
  struct dirent *e;
  char p[2048];
  while ((e = readdir(d)))
    if (!strncmp(e->d_name, "point_", 6)) {
      snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
      unlink(p);
    }
  closedir(d);
  rmdir(dir);
}

/* combines the finished point files into out (temporary name, then rename) */
static int combine(const dr_study *s, const dr_study_run_opts *o, const dr_campaign *c0, char *err, size_t errlen) {
  char tmp[1200], part[1200];
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld", o->out_path, (long)getpid());
  dr_schema *ps = malloc(sizeof *ps), *cs = malloc(sizeof *cs), *rs = malloc(sizeof *rs), *pps = malloc(sizeof *pps);
  void *rows = NULL;
  char *row2 = NULL, *rbuf = NULL, *pbuf = NULL;
  size_t n = 0;
  dr_h5 *h = NULL;
  int rc = DR_CAMPAIGN_FAIL, nr = 0, npair = 0, total = s->npoints * s->n_per_point;
  double run_time = 0;
  if (!ps || !cs || !rs || !pps) goto oom;
  *cs = c0->schema;
  int cdesign = dr_schema_add(cs, "design", DR_COL_I32, 1, "-", "design point of the trial (row of /designs)");
  if (cdesign < 0) {
    snprintf(err, errlen, "%s: cannot add the design column to /trials", o->out_path);
    goto fail;
  }
  dr_schema_finish(cs);
  drt_schema(rs);
  drp_schema(pps);
  rbuf = calloc((size_t)s->npoints * 2, rs->row_size);
  pbuf = calloc((size_t)s->npoints, pps->row_size);
  row2 = malloc((size_t)(s->n_per_point ? s->n_per_point : 1) * cs->row_size);
  if (!rbuf || !pbuf || !row2) goto oom;
  dr_h5_meta meta = {dr_version(), s->study_yaml, c0->seed, total, "0/1", NULL};
  if (dr_h5_create(tmp, 1, &meta, cs, &h, err, errlen) != 0) goto fail;
  if (dr_h5_write_attr_str(h, "/", "config_resolved", c0->config_resolved, err, errlen) ||
      dr_h5_write_attr_str(h, "/", "campaign_resolved", c0->campaign_resolved, err, errlen) ||
      dr_h5_write_attr_str(h, "/", "study_yaml", s->study_yaml, err, errlen) ||
      dr_h5_write_attr_int(h, "/", "n_designs", s->npoints, err, errlen) ||
      /* as a campaign file's: the combined file exists only once every point is done (written to
         a temporary name, renamed at the end) */
      dr_h5_write_attr_int(h, "/", "complete", 1, err, errlen))
    goto fail;
  for (int k = 0; k < s->npoints; k++) {
    parts_path(o, k, "h5", part, sizeof part);
    if (dr_h5_read_trials(part, ps, &rows, &n, err, errlen) != 0) goto fail;
    if (!dr_schema_equal(ps, &c0->schema)) {
      snprintf(err, errlen, "%s: /trials columns differ from design point 0's", part);
      goto fail;
    }
    if (design_summary(ps, rows, n, k, s->paired, s->n_per_point, rs, rbuf, &nr, pps, pbuf, &npair) != 0) goto oom;
    if (n > (size_t)s->n_per_point) {
      snprintf(err, errlen, "%s: %zu rows, more than the %d trials of a design point", part, n, s->n_per_point);
      goto fail;
    }
    for (size_t i = 0; i < n; i++) { /* the new column is last: old offsets hold */
      char *r = row2 + i * cs->row_size;
      memset(r, 0, cs->row_size);
      memcpy(r, (char *)rows + i * ps->row_size, ps->row_size);
      *dr_row_i32(cs, r, 0, 0) += k * s->n_per_point;
      *dr_row_i32(cs, r, 0, cdesign) = k;
    }
    if (n > 0 && dr_h5_append(h, row2, n, err, errlen) != 0) goto fail;
    free(rows);
    rows = NULL;
    int *ts = NULL, nts = 0;
    if (dr_h5_list_timeseries(part, &ts, &nts, err, errlen) != 0) goto fail;
    for (int q = 0; q < nts; q++) {
      dr_h5_timeseries t;
      if (dr_h5_read_timeseries(part, ts[q], &t, err, errlen) != 0 ||
          dr_h5_write_timeseries(h, ts[q] + k * s->n_per_point, t.nsamples, t.nchan, t.data,
                                 (const char *const *)t.names, (const char *const *)t.units, err, errlen) != 0) {
        dr_h5_timeseries_free(&t);
        free(ts);
        goto fail;
      }
      dr_h5_timeseries_free(&t);
    }
    free(ts);
    double rt;
    char e2[256];
    if (dr_h5_read_attr_f64(part, "/", "run_time_s", &rt, e2, sizeof e2) == 0) run_time += rt;
  }
  if (dr_h5_read_all(h, &rows, &n, err, errlen) != 0 || dr_summary_write(h, cs, rows, n, s->paired, err, errlen) != 0 ||
      dr_h5_write_summary_table(h, "design_retention", rs, rbuf, (size_t)nr, err, errlen) != 0 ||
      (s->paired && dr_h5_write_summary_table(h, "design_paired", pps, pbuf, (size_t)npair, err, errlen) != 0) ||
      dr_h5_write_attr_f64(h, "/", "run_time_s", run_time, err, errlen) != 0 ||
      write_designs(h, s, err, errlen) != 0 || dr_h5_write_attr_int(h, "/", "complete", 1, err, errlen) != 0)
    goto fail;
  {
    dr_h5 *hh = h;
    h = NULL;
    if (dr_h5_finish(hh, err, errlen) != 0) goto fail;
  }
  if (dr_h5_commit(tmp, o->out_path, err, errlen) != 0) goto fail; /* fsync, rename, fsync of the folder */
  rc = DR_CAMPAIGN_OK;
  goto done;
oom:
  snprintf(err, errlen, "%s: out of memory", o->out_path);
fail:
  dr_h5_close(h);
  unlink(tmp);
done:
  free(rows), free(row2), free(rbuf), free(pbuf);
  free(ps), free(cs), free(rs), free(pps);
  return rc;
}

/* the sweep's lock, OUT.h5.lock: held from before --force touches anything until the end */
static dr_rc sweep_run(const dr_study *s, const dr_study_run_opts *o, FILE *log, char *err, size_t errlen);

dr_rc dr_study_execute(const dr_study *s, const dr_study_run_opts *o, FILE *log, char *err, size_t errlen) {
  dr_h5_no_atexit(); /* a close that failed (full disk) must not be retried at exit */
  if (o->resume && o->force) {
    snprintf(err, errlen, "--resume and --force exclude each other");
    return DR_CAMPAIGN_USAGE;
  }
  if (dr_output_check(o->out_path, 0, err, errlen) != DR_OK) return DR_CAMPAIGN_USAGE;
  char lock[1200];
  snprintf(lock, sizeof lock, "%s.lock", o->out_path);
  int fd;
  dr_rc rc = dr_lock_take(lock, "sweep", o->out_path, &fd, err, errlen);
  if (rc != DR_OK) return rc;
  dr_remove_stale_tmps(o->out_path, ".tmp."); /* a killed sweep's combined file */
  rc = sweep_run(s, o, log, err, errlen);
  dr_lock_release(lock, fd);
  return rc;
}

static dr_rc sweep_run(const dr_study *s, const dr_study_run_opts *o, FILE *log, char *err, size_t errlen) {
  char parts[1200], yaml[1200], h5[1200], label[1024], inner[2048];
  parts_path(o, -1, NULL, parts, sizeof parts);
  int have_parts = exists(parts);
  if (exists(o->out_path) && !o->force) {
    if (!o->resume) {
      snprintf(err, errlen, "%s exists; use --force to overwrite it", o->out_path);
      return DR_CAMPAIGN_USAGE;
    }
    if (!have_parts) {
      snprintf(err, errlen, "%s: --resume: the sweep is complete (nothing in %s)", o->out_path, parts);
      return DR_CAMPAIGN_USAGE;
    }
  }
  if (have_parts && !o->resume && !o->force) {
    snprintf(err, errlen, "%s: an unfinished sweep is in %s; --resume continues it, --force starts over", o->out_path,
             parts);
    return DR_CAMPAIGN_USAGE;
  }
  if (!have_parts && o->resume) {
    snprintf(err, errlen, "%s: --resume: no sweep to continue (no %s)", o->out_path, parts);
    return DR_CAMPAIGN_USAGE;
  }
  if (have_parts && o->force) remove_parts(parts);
  if (mkdir(parts, 0755) != 0 && errno != EEXIST) {
    snprintf(err, errlen, "%s: cannot create: %s", parts, strerror(errno));
    return DR_CAMPAIGN_USAGE;
  }
  dr_campaign *c0 = NULL;
  int rc = DR_CAMPAIGN_OK;
  for (int k = 0; k < s->npoints && rc == DR_CAMPAIGN_OK; k++) {
    parts_path(o, k, "yaml", yaml, sizeof yaml);
    parts_path(o, k, "h5", h5, sizeof h5);
    dr_study_point_label(s, k, label, sizeof label);
    char *want = point_yaml(s, k);
    if (!want) {
      snprintf(err, errlen, "%s: out of memory", s->source);
      rc = DR_CAMPAIGN_FAIL;
      break;
    }
    if (exists(yaml)) { /* a resumed sweep: the study must not have changed */
      FILE *f = fopen(yaml, "rb");
      char *have = NULL;
      size_t cap = 0;
      ssize_t got = f ? getdelim(&have, &cap, '\0', f) : -1;
      if (f) fclose(f);
      int same = got >= 0 && !strcmp(have, want);
      free(have);
      if (!same) {
        snprintf(err, errlen, "%s: --resume: design point %d (%s) differs from the stored %s (the study changed?); "
                 "start over with --force", s->source, k, label, yaml);
        free(want);
        rc = DR_CAMPAIGN_USAGE;
        break;
      }
    }
    dr_campaign *c;
    rc = point_campaign(s, k, want, yaml, &c, err, errlen); /* the text just compared, not made again */
    free(want);
    if (rc != DR_CAMPAIGN_OK) break; /* 1: a write */
    /* a point killed mid-run leaves its journal (OUT.journal) and perhaps no HDF5 yet: resume it */
    char jr[4200];
    snprintf(jr, sizeof jr, "%s.journal", h5);
    dr_campaign_run_opts ro = {h5, o->threads, exists(h5) || exists(jr), 0, o->quiet, 0, 1, -1, 0, 0, 0};
    dr_campaign_stats st;
    int r = dr_campaign_execute(c, &ro, &st, inner, sizeof inner);
    if (r != DR_CAMPAIGN_OK) {
      if (r == DR_CAMPAIGN_INTERRUPTED)
        snprintf(err, errlen, "interrupted in design point %d of %d (%s): run the same command with --resume to "
                 "continue", k, s->npoints, label);
      else
        snprintf(err, errlen, "design point %d (%s): %s", k, label, inner);
      dr_campaign_free(c);
      rc = r;
      break;
    }
    if (log)
      fprintf(log, "droprig sweep: point %d/%d (%s): %d trials run, %d in the file, %.1f s\n", k + 1, s->npoints,
              label, st.n_run, st.n_rows, st.wall_s);
    if (k == 0) c0 = c;
    else dr_campaign_free(c);
  }
  if (rc == DR_CAMPAIGN_OK) rc = combine(s, o, c0, err, errlen);
  if (rc == DR_CAMPAIGN_OK) remove_parts(parts);
  dr_campaign_free(c0);
  return rc;
}
