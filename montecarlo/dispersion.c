/* dispersion.c: parsing and sampling of campaign dispersions (see dispersion.h). */
#include "dispersion.h"

#include "dr_assert.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "stats.h"

#define DR_MASS_SCALE_LO 1e-3
#define DR_MASS_SCALE_HI 1e3
#define DR_NORMAL_REACH 6.0 /* normal(mu, sigma) must fit mu +- this many sigma in the range */
#define DR_MAX_ARGS DR_DISP_MAX_CHOICES

void dr_disp_init(dr_disp_set *s) { memset(s, 0, sizeof *s); }

/* ---- small text helpers ---- */

static char *trim(char *s) {
  while (isspace((unsigned char)*s)) s++;
  size_t n = strlen(s);
  while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
  return s;
}

static char *unquote(char *s) {
  size_t n = strlen(s);
  if (n >= 2 && (s[0] == '"' || s[0] == '\'') && s[n - 1] == s[0]) {
    s[n - 1] = '\0';
    return s + 1;
  }
  return s;
}

static int parse_num(const char *text, double *out) {
  char *end;
  errno = 0;
  double v = strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

/* "name(a, b, ...)" or "name([a, b, ...])" -> name and trimmed args (in buf) */
static int split_call(char *buf, char **name, char **args, int *nargs, int *bracketed) {
  char *s = trim(buf);
  char *open = strchr(s, '(');
  size_t n = strlen(s);
  if (!open || n == 0 || s[n - 1] != ')') return -1;
  *open = '\0';
  s[n - 1] = '\0';
  *name = trim(s);
  char *inner = trim(open + 1);
  *bracketed = 0;
  size_t m = strlen(inner);
  if (m > 0 && inner[0] == '[') {
    if (inner[m - 1] != ']') return -1;
    inner[m - 1] = '\0';
    inner = trim(inner + 1);
    *bracketed = 1;
  }
  *nargs = 0;
  if (!*inner) return 0;
  for (char *p = inner;;) {
    char *comma = strchr(p, ',');
    if (comma) *comma = '\0';
    if (*nargs >= DR_MAX_ARGS) return -2;
    args[(*nargs)++] = unquote(trim(p));
    if (!comma) break;
    p = comma + 1;
  }
  return 0;
}

/* ---- key resolution ---- */

static int resolve_key(dr_dispersion *d, const char *key) {
  d->comp = -1;
  d->spec_key = dr_spec_find(key);
  if (d->spec_key) {
    d->ndim = d->spec_key->kind == DR_KIND_V ? 3 : 1;
    return 0;
  }
  if (!strcmp(key, DR_DISP_MASS_SCALE)) {
    d->ndim = 1;
    return 0;
  }
  size_t n = strlen(key);
  if (n > 2 && key[n - 2] == '.' && (key[n - 1] == 'x' || key[n - 1] == 'y' || key[n - 1] == 'z')) {
    char base[128];
    snprintf(base, sizeof base, "%.*s", (int)(n - 2), key);
    const dr_spec_key *k = dr_spec_find(base);
    if (k && k->kind == DR_KIND_V) {
      d->spec_key = k;
      d->comp = key[n - 1] - 'x';
      d->ndim = 1;
      return 0;
    }
  }
  return -1;
}

const char *dr_disp_nearest_key(const char *key, char *buf, size_t len) {
  size_t n = strlen(key);
  if (dr_edit_distance(key, DR_DISP_MASS_SCALE) <= 2) return DR_DISP_MASS_SCALE;
  const char *k;
  if (n > 2 && key[n - 2] == '.' && (key[n - 1] == 'x' || key[n - 1] == 'y' || key[n - 1] == 'z')) {
    char base[128];
    snprintf(base, sizeof base, "%.*s", (int)(n - 2), key);
    const dr_spec_key *sk = (k = dr_spec_nearest_key(base)) ? dr_spec_find(k) : NULL;
    if (sk && sk->kind == DR_KIND_V) {
      snprintf(buf, len, "%s.%c", k, key[n - 1]);
      return buf;
    }
  }
  return dr_spec_nearest_key(key);
}

/* allowed range of the dispersed field */
static void key_range(const dr_dispersion *d, double *lo, double *hi) {
  const dr_spec_key *k = d->spec_key;
  if (!k) {
    *lo = DR_MASS_SCALE_LO;
    *hi = DR_MASS_SCALE_HI;
  } else if (k->kind == DR_KIND_B) {
    *lo = 0;
    *hi = 1;
  } else if (k->kind == DR_KIND_E) {
    int n = 1;
    for (const char *p = k->choices; *p; p++) n += *p == '|';
    *lo = 0;
    *hi = n - 1;
  } else {
    *lo = k->lo;
    *hi = k->hi;
  }
}

static const char *key_unit(const dr_dispersion *d) { return d->spec_key ? d->spec_key->unit : "-"; }

/* one option text -> field value, checked like a typed config value */
static int option_value(const dr_dispersion *d, const char *text, const char *src, double *v,
                        char *err, size_t errlen) {
  if (!d->spec_key) {
    if (parse_num(text, v) != 0) {
      snprintf(err, errlen, "%s: value '%s' is not a number", src, text);
      return -1;
    }
    if (*v < DR_MASS_SCALE_LO || *v > DR_MASS_SCALE_HI) {
      snprintf(err, errlen, "%s: value '%s' is out of range [%g, %g]", src, text, DR_MASS_SCALE_LO,
               DR_MASS_SCALE_HI);
      return -1;
    }
    return 0;
  }
  dr_spec scratch = dr_default_spec();
  int comp = d->comp >= 0 ? d->comp : 0;
  if (dr_spec_set_component(&scratch, d->spec_key, comp, text, src, err, errlen) != 0) return -1;
  *v = dr_spec_get(&scratch, d->spec_key, comp);
  return 0;
}

static int numeric_args(const dr_dispersion *d, char **args, int nargs, const char *src, double *out,
                        char *err, size_t errlen) {
  for (int i = 0; i < nargs; i++)
    if (parse_num(args[i], &out[i]) != 0) {
      snprintf(err, errlen, "%s: %s: argument '%s' is not a number", src, d->text, args[i]);
      return -1;
    }
  return 0;
}

/* ---- normal distribution helpers ---- */

static double norm_cdf(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

double dr_norm_ppf(double p) {
  static const double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                              1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                              6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                              -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[4] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                              3.754408661907416e+00};
  const double plow = 0.02425;
  if (!(p > 0)) return -INFINITY;
  if (!(p < 1)) return INFINITY;
  double x;
  if (p < plow) {
    double q = sqrt(-2 * log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    double q = sqrt(-2 * log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (fabs(x) < 30) { /* one Halley step; beyond that exp(x^2/2) would overflow */
    double e = norm_cdf(x) - p;
    double u = e * sqrt(2 * 3.14159265358979323846) * exp(x * x / 2);
    x = x - u / (1 + x * u / 2);
  }
  return x;
}

/* inverse CDF of N(mu, sigma^2) truncated to [a, b] at u in [0, 1); computed in the lower
 * tail (mirrored when the interval lies above the mean) where erfc keeps its precision */
static double trunc_ppf(double mu, double sigma, double a, double b, double u) {
  double al = (a - mu) / sigma, be = (b - mu) / sigma;
  int flip = al > 0;
  if (flip) {
    double t = al;
    al = -be;
    be = -t;
    u = 1 - u;
  }
  double pa = norm_cdf(al), pb = norm_cdf(be);
  double z = dr_norm_ppf(pa + u * (pb - pa));
  if (!(z >= al)) z = al;
  if (z > be) z = be;
  if (flip) z = -z;
  double v = mu + sigma * z;
  return v < a ? a : v > b ? b : v;
}

/* plusminus(a, b) from u in [0, 1): w = 2u - 1, v = sign(w) (a + (b - a) |w|), monotone on
 * each half so Latin-hypercube strata stay strata */
static double plusminus(double a, double b, double u) {
  double w = 2 * u - 1;
  return w < 0 ? -(a + (b - a) * -w) : a + (b - a) * w;
}

/* ---- the distribution kinds (DR_DISPERSION_KINDS): check, inverse CDF, draw ---- */

/* the arguments of one DIST(...) text and the bounds of its key */
typedef struct dist_call {
  char **args;
  int nargs;
  double lo, hi;    /* the key's range */
  const char *unit; /* the key's unit */
  const char *src;  /* "FILE:LINE: dispersions.KEY" */
} dist_call;

static int out_of_range(const dr_dispersion *d, const dist_call *a, double lo, double hi, char *err, size_t errlen) {
  snprintf(err, errlen, "%s: %s: [%g, %g] is out of the key's range [%g, %g] %s", a->src, d->text, lo, hi, a->lo,
           a->hi, a->unit);
  return -1;
}

/* the support [lo, hi] given as arguments: lo < hi inside the key's range, then kept in d */
static int check_support(dr_dispersion *d, const dist_call *a, double lo, double hi, char *err, size_t errlen) {
  if (!(lo < hi)) {
    snprintf(err, errlen, "%s: %s: lower bound a = %g is not below upper bound b = %g", a->src, d->text, lo, hi);
    return -1;
  }
  if (lo < a->lo || hi > a->hi) return out_of_range(d, a, lo, hi, err, errlen);
  d->lo = lo;
  d->hi = hi;
  return 0;
}

static int check_uniform(dr_dispersion *d, const dist_call *a, char *err, size_t errlen) {
  double *p = d->p;
  if (numeric_args(d, a->args, 2, a->src, p, err, errlen)) return -1;
  return check_support(d, a, p[0], p[1], err, errlen);
}
static double ppf_uniform(const dr_dispersion *d, double u) { return d->p[0] + (d->p[1] - d->p[0]) * u; }
static double draw_uniform(const dr_dispersion *d, dr_rng *r) { return ppf_uniform(d, dr_rng_uniform(r)); }

static int check_normal(dr_dispersion *d, const dist_call *a, char *err, size_t errlen) {
  double *p = d->p;
  if (numeric_args(d, a->args, 2, a->src, p, err, errlen)) return -1;
  if (!(p[1] > 0)) {
    snprintf(err, errlen, "%s: %s: sigma = %g must be > 0", a->src, d->text, p[1]);
    return -1;
  }
  if (p[0] - DR_NORMAL_REACH * p[1] < a->lo || p[0] + DR_NORMAL_REACH * p[1] > a->hi) {
    snprintf(err, errlen,
             "%s: %s: mu +- %g sigma = [%g, %g] reaches out of the key's range [%g, %g] %s; "
             "use truncnormal(mu, sigma, a, b)",
             a->src, d->text, DR_NORMAL_REACH, p[0] - DR_NORMAL_REACH * p[1], p[0] + DR_NORMAL_REACH * p[1], a->lo,
             a->hi, a->unit);
    return -1;
  }
  d->lo = a->lo;
  d->hi = a->hi;
  return 0;
}
/* normal and truncnormal: N(mu, sigma^2) on [lo, hi] (normal: the key's range) */
static double ppf_normal(const dr_dispersion *d, double u) { return trunc_ppf(d->p[0], d->p[1], d->lo, d->hi, u); }
static double draw_normal(const dr_dispersion *d, dr_rng *r) {
  return dr_rng_truncnormal(r, d->p[0], d->p[1], d->lo, d->hi);
}

static int check_truncnormal(dr_dispersion *d, const dist_call *a, char *err, size_t errlen) {
  double *p = d->p;
  if (numeric_args(d, a->args, 4, a->src, p, err, errlen)) return -1;
  if (!(p[1] > 0)) {
    snprintf(err, errlen, "%s: %s: sigma = %g must be > 0", a->src, d->text, p[1]);
    return -1;
  }
  return check_support(d, a, p[2], p[3], err, errlen);
}
static double ppf_truncnormal(const dr_dispersion *d, double u) { return ppf_normal(d, u); }
static double draw_truncnormal(const dr_dispersion *d, dr_rng *r) { return draw_normal(d, r); }

static int check_choice(dr_dispersion *d, const dist_call *a, char *err, size_t errlen) {
  d->nchoice = a->nargs;
  for (int i = 0; i < a->nargs; i++)
    if (option_value(d, a->args[i], a->src, &d->choice[i], err, errlen)) return -1;
  return 0;
}
static double ppf_choice(const dr_dispersion *d, double u) {
  int k = (int)(u * d->nchoice);
  return d->choice[k < d->nchoice ? k : d->nchoice - 1];
}
static double draw_choice(const dr_dispersion *d, dr_rng *r) { return d->choice[dr_rng_below(r, (uint64_t)d->nchoice)]; }

static int check_constant(dr_dispersion *d, const dist_call *a, char *err, size_t errlen) {
  return option_value(d, a->args[0], a->src, &d->p[0], err, errlen);
}
static double ppf_constant(const dr_dispersion *d, double u) {
  (void)u;
  return d->p[0];
}
static double draw_constant(const dr_dispersion *d, dr_rng *r) {
  (void)r; /* takes no number from the stream: the dimensions after it keep their draws */
  return d->p[0];
}

static int check_plusminus(dr_dispersion *d, const dist_call *a, char *err, size_t errlen) {
  double *p = d->p;
  if (numeric_args(d, a->args, 2, a->src, p, err, errlen)) return -1;
  if (!(p[0] >= 0 && p[0] < p[1])) {
    snprintf(err, errlen, "%s: %s: need 0 <= a < b (magnitudes), got a = %g, b = %g", a->src, d->text, p[0], p[1]);
    return -1;
  }
  if (-p[1] < a->lo || p[1] > a->hi) {
    snprintf(err, errlen, "%s: %s: [-%g, %g] is out of the key's range [%g, %g] %s", a->src, d->text, p[1], p[1],
             a->lo, a->hi, a->unit);
    return -1;
  }
  d->lo = -p[1];
  d->hi = p[1];
  return 0;
}
static double ppf_plusminus(const dr_dispersion *d, double u) { return plusminus(d->p[0], d->p[1], u); }
static double draw_plusminus(const dr_dispersion *d, dr_rng *r) { return ppf_plusminus(d, dr_rng_uniform(r)); }

typedef struct dist_row {
  const char *name;
  int nargs;        /* -1: a [list] of one or more */
  const char *args; /* for messages */
  int continuous, stratified;
  int (*check)(dr_dispersion *d, const dist_call *a, char *err, size_t errlen);
  double (*ppf)(const dr_dispersion *d, double u);
  double (*draw)(const dr_dispersion *d, dr_rng *r);
} dist_row;

#define DR_DIST_ROW(ID, name, nargs, args, continuous, stratified, doc) \
  [DR_DIST_##ID] = {#name, nargs, args, continuous, stratified, check_##name, ppf_##name, draw_##name},
static const dist_row dist_rows[DR_DIST_COUNT] = {DR_DISPERSION_KINDS(DR_DIST_ROW)};
#undef DR_DIST_ROW

static const dist_row *dist_of(const dr_dispersion *d) {
  DR_ASSERT(d->kind >= 0 && d->kind < DR_DIST_COUNT); /* an entry dr_disp_add did not make */
  return &dist_rows[d->kind];
}

const char *dr_dist_name(int kind) {
  DR_ASSERT(kind >= 0 && kind < DR_DIST_COUNT);
  return dist_rows[kind].name;
}

static int parse_dist(dr_dispersion *d, const char *src, char *err, size_t errlen) {
  char buf[256];
  snprintf(buf, sizeof buf, "%s", d->text);
  char *name, *args[DR_MAX_ARGS];
  int nargs, bracketed;
  int rc = split_call(buf, &name, args, &nargs, &bracketed);
  if (rc == -2) {
    snprintf(err, errlen, "%s: %s: more than %d options", src, d->text, DR_DISP_MAX_CHOICES);
    return -1;
  }
  int kind = -1;
  for (int i = 0; rc == 0 && i < DR_DIST_COUNT; i++)
    if (!strcmp(name, dist_rows[i].name)) kind = i;
  if (kind < 0) {
    char usage[512];
    size_t n = 0;
    for (int i = 0; i < DR_DIST_COUNT && n < sizeof usage; i++)
      n += (size_t)snprintf(usage + n, sizeof usage - n, "%s%s(%s)", i ? ", " : "", dist_rows[i].name,
                            dist_rows[i].args);
    snprintf(err, errlen, "%s: '%s' is not a distribution (%s)", src, d->text, usage);
    return -1;
  }
  const dist_row *row = &dist_rows[kind];
  d->kind = kind;
  if (bracketed && row->nargs >= 0) {
    snprintf(err, errlen, "%s: %s: %s() takes no [list] (%s)", src, d->text, row->name, row->args);
    return -1;
  }
  if ((row->nargs >= 0 && nargs != row->nargs) || (row->nargs < 0 && nargs < 1)) {
    if (row->nargs < 0)
      snprintf(err, errlen, "%s: %s: %s() takes a list of one or more options", src, d->text, row->name);
    else
      snprintf(err, errlen, "%s: %s: %s() takes %d argument%s (%s)", src, d->text, row->name, row->nargs,
               row->nargs == 1 ? "" : "s", row->args);
    return -1;
  }
  const dr_spec_key *k = d->spec_key;
  if (row->continuous && k && (k->kind == DR_KIND_E || k->kind == DR_KIND_B)) {
    snprintf(err, errlen, "%s: %s: key '%s' is %s; use choice([...]) or constant(...)", src, d->text, k->key,
             k->kind == DR_KIND_E ? "an enum" : "a boolean");
    return -1;
  }
  dist_call a = {args, nargs, 0, 0, key_unit(d), src};
  key_range(d, &a.lo, &a.hi);
  return row->check(d, &a, err, errlen);
}

static int conflicts(const dr_dispersion *a, const dr_dispersion *b) {
  if (!a->spec_key || a->spec_key != b->spec_key) return 0;
  return a->comp < 0 || b->comp < 0 || a->comp == b->comp;
}

static void renumber(dr_disp_set *s) {
  int dim = 0;
  for (int i = 0; i < s->n; i++) {
    s->d[i].dim0 = dim;
    dim += s->d[i].ndim;
  }
  s->ndims = dim;
}

dr_rc dr_disp_add(dr_disp_set *s, const char *key, const char *text, const char *source, char *err,
                  size_t errlen) {
  char src[512];
  snprintf(src, sizeof src, "%s: dispersions.%s", source, key);
  dr_dispersion d;
  memset(&d, 0, sizeof d);
  if (strlen(key) >= sizeof d.key || strlen(text) >= sizeof d.text) {
    snprintf(err, errlen, "%s: key or distribution text too long", src);
    return DR_BAD_INPUT;
  }
  snprintf(d.key, sizeof d.key, "%s", key);
  snprintf(d.text, sizeof d.text, "%s", text);
  snprintf(d.source, sizeof d.source, "%s", source);
  if (strchr(text, '\n')) {
    snprintf(err, errlen, "%s: the distribution must be on one line", src);
    return DR_BAD_INPUT;
  }
  const dr_spec_key *tk = dr_spec_find(key);
  if (tk && tk->kind == DR_KIND_S) { /* a path or a list of patterns: nothing to draw */
    snprintf(err, errlen, "%s: key '%s': a text key cannot be dispersed (value '%s')", src, key, text);
    return DR_BAD_INPUT;
  }
  if (resolve_key(&d, key) != 0) {
    char hint[160] = "";
    const char *near = dr_disp_nearest_key(key, hint, sizeof hint);
    snprintf(err, errlen,
             "%s: unknown key '%s' (value '%s'); %s%s%s`droprig config --keys` lists the keys, "
             "plus %s and KEY.x|.y|.z for vectors",
             src, key, text, near ? "did you mean '" : "", near ? near : "", near ? "'? " : "", DR_DISP_MASS_SCALE);
    return DR_BAD_INPUT;
  }
  if (parse_dist(&d, src, err, errlen) != 0) return DR_BAD_INPUT;
  int slot = -1;
  for (int i = 0; i < s->n; i++) {
    if (!strcmp(s->d[i].key, key)) {
      slot = i;
      continue;
    }
    if (conflicts(&s->d[i], &d)) {
      snprintf(err, errlen, "%s: overlaps dispersions.%s (%s): disperse a vector whole or per component, not both",
               src, s->d[i].key, s->d[i].source);
      return DR_BAD_INPUT;
    }
  }
  if (slot < 0) {
    if (s->n >= DR_DISP_MAX) {
      snprintf(err, errlen, "%s: more than %d dispersions", src, DR_DISP_MAX);
      return DR_BAD_INPUT;
    }
    slot = s->n++;
  }
  s->d[slot] = d;
  renumber(s);
  return DR_OK;
}

const dr_dispersion *dr_disp_of_dim(const dr_disp_set *s, int dim, int *comp) {
  for (int i = 0; i < s->n; i++) {
    const dr_dispersion *d = &s->d[i];
    if (dim >= d->dim0 && dim < d->dim0 + d->ndim) {
      if (comp) *comp = d->comp >= 0 ? d->comp : dim - d->dim0;
      return d;
    }
  }
  return NULL;
}

void dr_disp_column(const dr_disp_set *s, int dim, char *name, size_t namelen, const char **unit) {
  int comp = 0;
  const dr_dispersion *d = dr_disp_of_dim(s, dim, &comp);
  DR_ASSERT(d);
  char buf[160];
  snprintf(buf, sizeof buf, "p_%s", d->key);
  for (char *p = buf; *p; p++)
    if (*p == '.') *p = '_';
  if (d->ndim == 3) snprintf(name, namelen, "%s_%c", buf, 'x' + comp);
  else snprintf(name, namelen, "%s", buf);
  if (unit) *unit = key_unit(d);
}

int dr_disp_has_key(const dr_disp_set *s, const char *key) {
  const dr_spec_key *k = dr_spec_find(key);
  for (int i = 0; i < s->n; i++)
    if ((k && s->d[i].spec_key == k) || !strcmp(s->d[i].key, key)) return 1;
  return 0;
}

dr_rc dr_disp_lhs_init(dr_disp_lhs *l, const dr_disp_set *s, uint64_t seed, size_t n_draws) {
  l->n_draws = n_draws;
  l->ndims = s->ndims;
  l->perm = NULL;
  if (n_draws == 0 || s->ndims == 0) return DR_OK;
  l->perm = malloc((size_t)s->ndims * n_draws * sizeof *l->perm);
  if (!l->perm) return DR_FAIL;
  for (int d = 0; d < s->ndims; d++) dr_lhs_strata(seed, (uint64_t)d, n_draws, l->perm + (size_t)d * n_draws);
  return DR_OK;
}

void dr_disp_lhs_free(dr_disp_lhs *l) {
  free(l->perm);
  l->perm = NULL;
}

static int integral_kind(const dr_dispersion *d) {
  return d->spec_key && d->spec_key->kind != DR_KIND_F && d->spec_key->kind != DR_KIND_V;
}

/* inverse CDF of entry d at u in [0, 1) (constant: its value) */
static double entry_at_u(const dr_dispersion *d, double u) { return dist_of(d)->ppf(d, u); }

double dr_disp_value_at(const dr_disp_set *s, int dim, double u) {
  const dr_dispersion *d = dr_disp_of_dim(s, dim, NULL);
  DR_ASSERT(d);
  double v = entry_at_u(d, u);
  return integral_kind(d) ? (double)lround(v) : v;
}

void dr_disp_sample(const dr_disp_set *s, const dr_disp_lhs *lhs, uint64_t seed, uint64_t draw,
                    double *values) {
  dr_rng r = dr_rng_make(seed, draw, DR_RNG_STREAM_DISPERSION);
  if (lhs) DR_ASSERT(draw < lhs->n_draws && lhs->ndims == s->ndims);
  for (int i = 0; i < s->n; i++) {
    const dr_dispersion *d = &s->d[i];
    const dist_row *row = dist_of(d);
    for (int c = 0; c < d->ndim; c++) {
      int dim = d->dim0 + c;
      double v;
      if (lhs && row->stratified) {
        size_t n = lhs->n_draws;
        v = row->ppf(d, dr_lhs_u(lhs->perm[(size_t)dim * n + draw], n, dr_rng_uniform(&r)));
      } else {
        v = row->draw(d, &r); /* a kind that is not stratified takes no number in either sampling */
      }
      if (integral_kind(d)) v = (double)lround(v);
      values[dim] = v;
    }
  }
}

int dr_disp_saltelli_block(const dr_disp_set *s) { return s->ndims + 2; }

void dr_disp_sample_saltelli(const dr_disp_set *s, uint64_t seed, uint64_t draw, double *values) {
  int nd = s->ndims, blk = nd + 2;
  uint64_t row = draw / (uint64_t)blk;
  int j = (int)(draw % (uint64_t)blk);
  dr_rng r = dr_rng_make(seed, row, DR_DISP_STREAM_SALTELLI);
  for (int dim = 0; dim < nd; dim++) {
    /* draw counters are addressed directly: A's dim is draw dim, B's is draw nd + dim */
    int fromB = j == 1 || (j >= 2 && j - 2 == dim);
    r.counter = (uint64_t)(fromB ? nd + dim : dim);
    r.has_spare = 0;
    values[dim] = dr_disp_value_at(s, dim, dr_rng_uniform(&r));
  }
}

void dr_disp_apply(const dr_disp_set *s, const double *values, dr_spec *spec) {
  int nkeys;
  const dr_spec_key *keys = dr_spec_keys(&nkeys);
  for (int i = 0; i < s->n; i++) {
    const dr_dispersion *d = &s->d[i];
    for (int c = 0; c < d->ndim; c++) {
      double v = values[d->dim0 + c];
      if (!d->spec_key) { /* mass scale: every mass key */
        for (int k = 0; k < nkeys; k++)
          if (keys[k].kind == DR_KIND_F && !strcmp(keys[k].unit, "kg"))
            dr_spec_put(spec, &keys[k], 0, dr_spec_get(spec, &keys[k], 0) * v);
      } else {
        dr_spec_put(spec, d->spec_key, d->comp >= 0 ? d->comp : c, v);
      }
    }
  }
}
