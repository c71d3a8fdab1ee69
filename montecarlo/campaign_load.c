/* campaign_load.c: campaign files: the `campaign:` key table, loading a campaign file (its
 * scenario, campaign settings and dispersions) with the /trials schema it implies, and the
 * campaign stored in a campaign file's attributes (replay, merge, --resume). See campaign.h. */
#define _POSIX_C_SOURCE 200809L
#include "campaign_impl.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "dr_assert.h"
#include "h5read.h"
#include "droprig.h"
#include "rig.h"
#include "trial.h"

#define DR_MAX_DRAWS DR_CAMPAIGN_MAX_DRAWS

static char *dup_text(const char *s) {
  char *d = malloc(strlen(s) + 1);
  if (d) strcpy(d, s);
  return d;
}

static int parse_int(const char *text, long long lo, long long hi, long long *out) {
  char *end;
  errno = 0;
  long long v = strtoll(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > hi) return -1;
  *out = v;
  return 0;
}

static int parse_bool(const char *t, int *out) {
  if (!strcmp(t, "true") || !strcmp(t, "yes") || !strcmp(t, "on") || !strcmp(t, "1")) *out = 1;
  else if (!strcmp(t, "false") || !strcmp(t, "no") || !strcmp(t, "off") || !strcmp(t, "0")) *out = 0;
  else return -1;
  return 0;
}

int dr_campaign_cmp_int(const void *a, const void *b) {
  int x = *(const int *)a, y = *(const int *)b;
  return (x > y) - (x < y);
}

/* store_timeseries: K (first K indices), "all", or a list [i, j, ...] */
static int parse_ts(dr_campaign *c, const char *v, const char *src, char *err, size_t errlen) {
  free(c->ts_list);
  c->ts_list = NULL;
  c->ts_n = 0;
  c->ts_first = 0;
  if (strlen(v) >= sizeof c->ts_text) goto bad;
  snprintf(c->ts_text, sizeof c->ts_text, "%s", v);
  long long x;
  if (!strcmp(v, "all")) {
    c->ts_first = INT_MAX;
    return 0;
  }
  if (v[0] != '[') {
    if (parse_int(v, 0, INT_MAX, &x) != 0) goto bad;
    c->ts_first = (int)x;
    return 0;
  }
  char buf[512];
  snprintf(buf, sizeof buf, "%s", v + 1);
  char *close = strrchr(buf, ']');
  if (!close) goto bad;
  *close = '\0';
  int n = 1;
  for (char *p = buf; *p; p++) n += *p == ',';
  c->ts_list = malloc((size_t)n * sizeof *c->ts_list);
  if (!c->ts_list) goto bad;
  for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
    while (*tok == ' ') tok++;
    size_t m = strlen(tok);
    while (m > 0 && tok[m - 1] == ' ') tok[--m] = '\0';
    if (!*tok && n == 1) break; /* [] */
    if (parse_int(tok, 0, INT_MAX, &x) != 0) goto bad;
    c->ts_list[c->ts_n++] = (int)x;
  }
  qsort(c->ts_list, (size_t)c->ts_n, sizeof *c->ts_list, dr_campaign_cmp_int);
  return 0;
bad:
  snprintf(err, errlen,
           "%s: campaign.store_timeseries: value '%s' is not a trial count K >= 0, 'all', or a "
           "list of trial indices [i, j, ...]",
           src, v);
  return -1;
}

/* ---- the campaign key table (DR_CAMPAIGN_KEYS) */

#define DR_CAMPAIGN_ROW(name, field, kind, def, lo, hi, choices, unit, doc) \
  {#name, DR_CAMPAIGN_KIND_##kind, offsetof(dr_campaign, field), def, lo, hi, choices, unit, doc},
static const dr_campaign_key campaign_keys[] = {DR_CAMPAIGN_KEYS(DR_CAMPAIGN_ROW)};
#undef DR_CAMPAIGN_ROW

const dr_campaign_key *dr_campaign_keys(int *n) {
  if (n) *n = DR_CAMPAIGN_NKEYS;
  return campaign_keys;
}

static const dr_campaign_key *campaign_key_find(const char *name) {
  for (int i = 0; i < DR_CAMPAIGN_NKEYS; i++)
    if (!strcmp(campaign_keys[i].name, name)) return &campaign_keys[i];
  return NULL;
}

/* the campaign key nearest to a misspelled one (1 edit per 3 characters, at least 1), or NULL */
static const dr_campaign_key *campaign_key_nearest(const char *name) {
  const dr_campaign_key *best = NULL;
  int bd = 1000;
  for (int i = 0; i < DR_CAMPAIGN_NKEYS; i++) {
    int d = dr_edit_distance(name, campaign_keys[i].name);
    if (d < bd) {
      bd = d;
      best = &campaign_keys[i];
    }
  }
  int lim = (int)strlen(name) / 3;
  return bd <= (lim < 1 ? 1 : lim) ? best : NULL;
}

/* index of text in "a|b|c", -1 if absent */
static int choice_of(const char *choices, const char *text) {
  size_t len = strlen(text);
  for (int i = 0;; i++) {
    size_t n = strcspn(choices, "|");
    if (n == len && !strncmp(choices, text, n)) return i;
    if (!choices[n]) return -1;
    choices += n + 1;
  }
}

/* name of option i of "a|b|c" */
static const char *choice_name(const char *choices, int i, char *buf, size_t len) {
  for (; i > 0 && choices[strcspn(choices, "|")]; i--) choices += strcspn(choices, "|") + 1;
  DR_ASSERT(i == 0);
  snprintf(buf, len, "%.*s", (int)strcspn(choices, "|"), choices);
  return buf;
}

static const dr_spec_key *specenum_key(const dr_campaign_key *k) {
  const dr_spec_key *sk = dr_spec_find(k->choices);
  DR_ASSERT(sk && sk->kind == DR_KIND_E);
  return sk;
}

/* value text v of key k (read at src) into its field; 0 ok, -1 with err naming src,
 * campaign.KEY, the value and what it should be */
static int campaign_key_set(dr_campaign *c, const dr_campaign_key *k, const char *v, const char *src, char *err,
                            size_t errlen) {
  char *field = (char *)c + k->offset;
  switch (k->kind) {
    case DR_CAMPAIGN_KIND_INT: {
      long long x;
      if (parse_int(v, k->lo, k->hi, &x) != 0) {
        snprintf(err, errlen, "%s: campaign.%s: value '%s' is not an integer in [%lld, %lld] %s (%s)", src, k->name,
                 v, k->lo, k->hi, k->unit, k->doc);
        return -1;
      }
      *(int *)field = (int)x;
      return 0;
    }
    case DR_CAMPAIGN_KIND_U64: {
      char *end;
      errno = 0;
      unsigned long long x = strtoull(v, &end, 10);
      if (end == v || *end || errno == ERANGE || v[0] == '-') {
        snprintf(err, errlen, "%s: campaign.%s: value '%s' is not a non-negative integer (%s)", src, k->name, v,
                 k->doc);
        return -1;
      }
      *(uint64_t *)field = x;
      return 0;
    }
    case DR_CAMPAIGN_KIND_BOOL:
      if (parse_bool(v, (int *)field) != 0) {
        snprintf(err, errlen, "%s: campaign.%s: value '%s' is not a boolean (true or false)", src, k->name, v);
        return -1;
      }
      return 0;
    case DR_CAMPAIGN_KIND_CHOICE: {
      int i = choice_of(k->choices, v);
      if (i < 0) {
        snprintf(err, errlen, "%s: campaign.%s: value '%s' is not one of %s", src, k->name, v, k->choices);
        return -1;
      }
      *(int *)field = i;
      return 0;
    }
    case DR_CAMPAIGN_KIND_SPECENUM: {
      const dr_spec_key *sk = specenum_key(k);
      dr_spec scratch = dr_default_spec();
      char where[400];
      snprintf(where, sizeof where, "%s: campaign.%s", src, k->name);
      if (dr_spec_set(&scratch, sk, v, where, err, errlen) != 0) return -1;
      *(int *)field = (int)dr_spec_get(&scratch, sk, 0);
      return 0;
    }
    case DR_CAMPAIGN_KIND_TS: return parse_ts(c, v, src, err, errlen);
  }
  DR_ASSERT(!"campaign key kind");
  return -1;
}

/* the value of key k as campaign_resolved writes it (and campaign_key_set reads it) */
static void campaign_key_print(const dr_campaign *c, const dr_campaign_key *k, FILE *f) {
  const char *field = (const char *)c + k->offset;
  char buf[64];
  switch (k->kind) {
    case DR_CAMPAIGN_KIND_INT: fprintf(f, "%d", *(const int *)field); return;
    case DR_CAMPAIGN_KIND_U64: fprintf(f, "%llu", (unsigned long long)*(const uint64_t *)field); return;
    case DR_CAMPAIGN_KIND_BOOL: fputs(*(const int *)field ? "true" : "false", f); return;
    case DR_CAMPAIGN_KIND_CHOICE: fputs(choice_name(k->choices, *(const int *)field, buf, sizeof buf), f); return;
    case DR_CAMPAIGN_KIND_SPECENUM:
      fputs(dr_spec_choice_name(specenum_key(k), *(const int *)field, buf, sizeof buf), f);
      return;
    case DR_CAMPAIGN_KIND_TS: fputs(field, f); return;
  }
  DR_ASSERT(!"campaign key kind");
}

typedef struct load_ctx {
  char src[DR_CAMPAIGN_NKEYS][320]; /* where each key was set ("" = default), for messages */
} load_ctx;

static int set_campaign_key(dr_campaign *c, load_ctx *lc, const char *key, const char *v,
                            const char *src, char *err, size_t errlen) {
  const dr_campaign_key *k = campaign_key_find(key);
  if (!k) {
    char names[512];
    size_t n = 0;
    names[0] = '\0';
    for (int i = 0; i < DR_CAMPAIGN_NKEYS && n < sizeof names; i++)
      n += (size_t)snprintf(names + n, sizeof names - n, "%s%s", i ? ", " : "", campaign_keys[i].name);
    const dr_campaign_key *near = campaign_key_nearest(key);
    snprintf(err, errlen, "%s: unknown key 'campaign.%s' (value '%s'); %s%s%scampaign keys: %s", src, key, v,
             near ? "did you mean 'campaign." : "", near ? near->name : "", near ? "'? " : "", names);
    return -1;
  }
  if (campaign_key_set(c, k, v, src, err, errlen) != 0) return -1;
  snprintf(lc->src[k - campaign_keys], sizeof lc->src[0], "%s", src);
  return 0;
}

static dr_campaign *campaign_alloc(void) {
  dr_campaign *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->base = dr_default_spec();
  dr_disp_init(&c->disp);
  for (int i = 0; i < DR_CAMPAIGN_NKEYS; i++) {
    char err[512];
    const dr_campaign_key *k = &campaign_keys[i];
    int rc = k->def ? campaign_key_set(c, k, k->def, "default", err, sizeof err) : 0;
    if (rc != 0) fprintf(stderr, "%s\n", err);
    DR_ASSERT(rc == 0); /* a default the table's own parser refuses */
  }
  return c;
}

void dr_campaign_free(dr_campaign *c) {
  if (!c) return;
  free(c->config_yaml);
  free(c->config_resolved);
  free(c->campaign_resolved);
  free(c->ts_list);
  free(c->res_col);
  free(c->design_value);
  dr_disp_lhs_free(&c->lhs);
  free(c);
}

static int add_col(dr_campaign *c, const char *name, int type, int count, const char *unit,
                   const char *doc, char *err, size_t errlen) {
  char u[16];
  snprintf(u, sizeof u, "%s", unit ? unit : ""); /* schema units are short; truncate */
  int i = dr_schema_add(&c->schema, name, type, count, u, doc);
  if (i < 0)
    snprintf(err, errlen, "%s: cannot add /trials column '%s' (duplicate name or more than %d columns)",
             c->source, name, DR_SCHEMA_MAX_COLS);
  return i;
}

static int build_schema(dr_campaign *c, char *err, size_t errlen) {
  dr_schema_init(&c->schema);
  if (add_col(c, "index", DR_COL_I32, 1, "-", "trial index (paired: 2 draw + k, k = 0 device off, 1 on)", err, errlen) < 0 ||
      add_col(c, "status", DR_COL_I32, 1, "-", "0 ok, 1 nan, 2 no_contact, 3 error (trial could not be set up)", err, errlen) < 0 ||
      (c->col_draw = add_col(c, "draw", DR_COL_I32, 1, "-", "dispersion draw of the trial", err, errlen)) < 0 ||
      (c->col_device = add_col(c, "device", DR_COL_I32, 1, "-", "1 if controller.mode != off in this trial", err, errlen)) < 0 ||
      (c->col_height = add_col(c, "cfg_release_height", DR_COL_F64, 1, "m", "release.height of the trial", err, errlen)) < 0 ||
      (c->col_mode = add_col(c, "cfg_controller_mode", DR_COL_I32, 1, "-",
                             "controller.mode of the trial (0 off, 1 center, 2 roll_only, 3 roll_pitch)", err, errlen)) < 0)
    return -1;
  c->col_p0 = c->schema.ncols;
  for (int d = 0; d < c->disp.ndims; d++) {
    char name[64], doc[512];
    const char *unit;
    int comp;
    dr_disp_column(&c->disp, d, name, sizeof name, &unit);
    const dr_dispersion *ds = dr_disp_of_dim(&c->disp, d, &comp);
    snprintf(doc, sizeof doc, "sampled %s%s%s: %s", ds->key, ds->ndim == 3 ? "." : "",
             ds->ndim == 3 ? (comp == 0 ? "x" : comp == 1 ? "y" : "z") : "", ds->text);
    if (add_col(c, name, DR_COL_F64, 1, unit, doc, err, errlen) < 0) return -1;
  }
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  c->res_col = malloc((size_t)(nf ? nf : 1) * sizeof *c->res_col);
  if (!c->res_col) {
    snprintf(err, errlen, "%s: out of memory", c->source);
    return -1;
  }
  for (int i = 0; i < nf; i++) {
    char name[64];
    snprintf(name, sizeof name, "%s", f[i].path);
    for (char *p = name; *p; p++)
      if (*p == '.') *p = '_';
    if (dr_schema_find(&c->schema, name) >= 0) { /* status: already column 1 */
      c->res_col[i] = -1;
      continue;
    }
    int type = (f[i].kind == DR_RES_I || f[i].kind == DR_RES_N) ? DR_COL_I32 : DR_COL_F64;
    int count = f[i].kind == DR_RES_A ? f[i].count : 1;
    if ((c->res_col[i] = add_col(c, name, type, count, f[i].unit, f[i].doc, err, errlen)) < 0) return -1;
  }
  if (dr_schema_add_split(&c->schema) != 0) /* com_x, ...: tables without array members */
    return snprintf(err, errlen, "%s: too many /trials columns for the split arrays", c->source), -1;
  dr_schema_finish(&c->schema);
  return 0;
}

static char *dump_spec(const dr_spec *s) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  dr_spec_dump(s, f);
  fclose(f);
  return buf;
}

static char *resolved_campaign_text(const dr_campaign *c) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  fprintf(f, "# effective campaign settings and dispersions of this file (replay and merge read them)\n");
  for (int i = 0; i < DR_CAMPAIGN_NKEYS; i++) {
    fprintf(f, "campaign.%s: ", campaign_keys[i].name);
    campaign_key_print(c, &campaign_keys[i], f);
    fputc('\n', f);
  }
  for (int i = 0; i < c->disp.n; i++) fprintf(f, "dispersions.%s: %s\n", c->disp.d[i].key, c->disp.d[i].text);
  fclose(f);
  return buf;
}

/* everything after the keys are read: checks, derived texts, strata, schema, and (when
 * validate) the sampled specs and models of the first draw */
static int finish_load(dr_campaign *c, const load_ctx *lc, int validate, char *err, size_t errlen) {
  if (c->paired) {
    for (int i = 0; i < c->disp.n; i++)
      if (c->disp.d[i].spec_key && !strcmp(c->disp.d[i].spec_key->key, "controller.mode")) {
        snprintf(err, errlen,
                 "%s: dispersions.controller.mode: a paired campaign sets controller.mode itself "
                 "(off, then campaign.device_mode); remove this dispersion or set paired: false",
                 c->disp.d[i].source);
        return -1;
      }
    if (c->device_mode == DR_MODE_OFF) {
      snprintf(err, errlen, "%s: campaign.device_mode: value 'off' leaves nothing to pair with "
               "(use center, roll_only or roll_pitch)",
               lc->src[DR_CAMPAIGN_KEY_device_mode][0] ? lc->src[DR_CAMPAIGN_KEY_device_mode] : c->source);
      return -1;
    }
  }
  c->draws = c->trials;
  if (c->sampling == DR_SAMPLING_SALTELLI) {
    long nd = (long)c->trials * dr_disp_saltelli_block(&c->disp);
    if (nd * (c->paired ? 2 : 1) > DR_MAX_DRAWS) {
      snprintf(err, errlen, "%s: campaign.trials: %d base rows x (%d dimensions + 2) is more than %d draws",
               c->source, c->trials, c->disp.ndims, DR_MAX_DRAWS);
      return -1;
    }
    c->draws = (int)nd;
  }
  c->n_trials = c->paired ? 2 * c->draws : c->draws;
  if (c->ts_n > 0 && c->ts_list[c->ts_n - 1] >= c->n_trials) { /* sorted: the last is the largest */
    snprintf(err, errlen, "%s: campaign.store_timeseries: trial index %d is not a trial of this campaign "
             "(indices 0 to %d: %d draws%s)",
             lc->src[DR_CAMPAIGN_KEY_store_timeseries][0] ? lc->src[DR_CAMPAIGN_KEY_store_timeseries] : c->source,
             c->ts_list[c->ts_n - 1], c->n_trials - 1, c->draws, c->paired ? " x 2, paired" : "");
    return -1;
  }
  if (!(c->config_resolved = dump_spec(&c->base)) || !(c->campaign_resolved = resolved_campaign_text(c))) {
    snprintf(err, errlen, "%s: out of memory", c->source);
    return -1;
  }
  if (c->sampling == DR_SAMPLING_LHS && dr_disp_lhs_init(&c->lhs, &c->disp, c->seed, (size_t)c->draws) != 0) {
    snprintf(err, errlen, "%s: out of memory for the Latin-hypercube strata", c->source);
    return -1;
  }
  if (build_schema(c, err, errlen) != 0) return -1;
  if (!validate) return 0;
  /* one sampled spec per half of the first draw must validate and build */
  dr_model *m = malloc(sizeof *m);
  if (!m) {
    snprintf(err, errlen, "%s: out of memory", c->source);
    return -1;
  }
  int rc = 0;
  for (int i = 0; i < (c->paired ? 2 : 1) && rc == 0; i++) {
    dr_spec sp;
    char inner[1024];
    if (dr_campaign_trial_spec(c, i, &sp, NULL, inner, sizeof inner) != 0 ||
        dr_model_build(&sp, m, inner, sizeof inner) != 0) {
      snprintf(err, errlen, "%s: sampled spec of trial %d is not valid: %s", c->source, i, inner);
      rc = -1;
    }
  }
  free(m);
  return rc;
}

static int in_section(const char *key, const char *section, const char **rest) {
  size_t n = strlen(section);
  if (strncmp(key, section, n) != 0) return 0;
  if (key[n] == '\0') {
    *rest = NULL;
    return 1;
  }
  if (key[n] != '.') return 0;
  *rest = key + n + 1;
  return 1;
}

/* the campaign and dispersions sections of doc (its scenario keys: dr_config_apply); with
 * only_sections, any other key is an error */
static int apply_sections(dr_campaign *c, load_ctx *lc, const dr_config_doc *doc, int only_sections, char *err,
                          size_t errlen) {
  int rc = 0;
  for (int i = 0; i < doc->n && rc == 0; i++) {
    const dr_config_entry *e = &doc->e[i];
    char src[300];
    snprintf(src, sizeof src, "%s:%d", e->file, e->line);
    const char *rest;
    if (in_section(e->key, "campaign", &rest)) {
      if (!rest) {
        snprintf(err, errlen, "%s: key 'campaign': expected a mapping of campaign settings", src);
        rc = -1;
      } else {
        rc = set_campaign_key(c, lc, rest, e->value, src, err, errlen);
      }
    } else if (in_section(e->key, "dispersions", &rest)) {
      if (!rest) {
        snprintf(err, errlen, "%s: key 'dispersions': expected a mapping KEY: DIST(...)", src);
        rc = -1;
      } else {
        rc = dr_disp_add(&c->disp, rest, e->value, src, err, errlen);
      }
    } else if (only_sections) {
      snprintf(err, errlen, "%s: key '%s': not a campaign.* or dispersions.* key (file written by another "
               "droprig version?)", src, e->key);
      rc = -1;
    }
  }
  return rc;
}

/* a top-level section that is a misspelled campaign: or dispersions: ("dispersion:", "campaing:")
 * and no scenario section either: named with the section meant, rather than as an unknown key */
static int misspelled_section(const dr_config_doc *doc, const char *const *sections, char *err, size_t errlen) {
  for (int i = 0; i < doc->n; i++) {
    const dr_config_entry *e = &doc->e[i];
    char top[64];
    size_t n = strcspn(e->key, ".");
    if (n >= sizeof top) continue;
    memcpy(top, e->key, n);
    top[n] = '\0';
    char probe[80];
    snprintf(probe, sizeof probe, "%s.", top);
    int scenario = 0, nk;
    const dr_spec_key *k = dr_spec_keys(&nk);
    for (int j = 0; j < nk && !scenario; j++) scenario = !strncmp(k[j].key, probe, n + 1) || !strcmp(k[j].key, top);
    if (scenario) continue;
    for (const char *const *sec = sections; *sec; sec++) {
      if (!strcmp(top, *sec)) break;
      if (dr_edit_distance(top, *sec) <= 2) {
        snprintf(err, errlen, "%s:%d: unknown section '%s:' (key '%s'); did you mean '%s:'?", e->file, e->line, top,
                 e->key, *sec);
        return -1;
      }
    }
  }
  return 0;
}

dr_rc dr_campaign_load(const char *path, const dr_campaign_overrides *ov, dr_campaign **out,
                       char *err, size_t errlen) {
  *out = NULL;
  dr_campaign *c = campaign_alloc();
  if (!c) {
    snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  }
  snprintf(c->source, sizeof c->source, "%s", path);
  load_ctx lc = {{{0}}};
  dr_config_doc doc;
  dr_rc rrc = dr_config_read(path, &doc, err, errlen);
  if (rrc != DR_OK) {
    dr_campaign_free(c);
    return rrc;
  }
  static const char *const extra[] = {"campaign", "dispersions", NULL};
  int rc = misspelled_section(&doc, extra, err, errlen);
  if (rc == 0) rc = dr_config_apply(&doc, &c->base, extra, err, errlen);
  for (int i = 0; ov && rc == 0 && i < ov->nsets; i++) rc = dr_config_apply_set(&c->base, ov->sets[i], err, errlen);
  if (rc == 0) rc = apply_sections(c, &lc, &doc, 0, err, errlen);
  if (rc == 0 && !(c->config_yaml = dup_text(doc.text ? doc.text : ""))) {
    snprintf(err, errlen, "%s: out of memory", path);
    rc = DR_FAIL;
  }
  if (rc == 0 && (rc = dr_spec_validate(&c->base, path, err, errlen)) != 0)
    dr_config_locate_error(&doc, path, err, errlen);
  dr_config_free(&doc);
  if (rc == 0 && ov) {
    if (ov->trials > 0) {
      c->trials = ov->trials > DR_MAX_DRAWS ? DR_MAX_DRAWS : ov->trials;
      snprintf(lc.src[DR_CAMPAIGN_KEY_trials], sizeof lc.src[0], "--trials");
    }
    if (ov->has_seed) c->seed = ov->seed;
  }
  for (int i = 0; i < DR_CAMPAIGN_NKEYS && rc == 0; i++)
    if (!campaign_keys[i].def && !lc.src[i][0]) { /* required: no default */
      snprintf(err, errlen, "%s: campaign.%s is not set (%s); give it in the file%s", path, campaign_keys[i].name,
               campaign_keys[i].doc, i == DR_CAMPAIGN_KEY_trials ? " or with --trials N" : "");
      rc = -1;
    }
  if (rc == 0) rc = finish_load(c, &lc, 1, err, errlen);
  if (rc != 0) { /* the dr_rc of a callee, else (-1) a bad key of the file */
    dr_campaign_free(c);
    return rc > 0 ? (dr_rc)rc : DR_BAD_INPUT;
  }
  *out = c;
  return DR_OK;
}

/* the stored texts config_resolved (cfg) and campaign_resolved (camp) of file `where` into c,
 * by the campaign file's reader: YAML through src/config.c, then the spec keys (the
 * scenario), the campaign key table and dr_disp_add */
static int parse_stored(dr_campaign *c, load_ctx *lc, const char *where, const char *cfg, const char *camp, char *err,
                        size_t errlen) {
  char name[300];
  dr_config_doc doc;
  snprintf(name, sizeof name, "%s (attribute config_resolved)", where);
  if (dr_config_read_text(name, cfg, &doc, err, errlen) != 0) return -1;
  int rc = dr_config_apply(&doc, &c->base, NULL, err, errlen);
  dr_config_free(&doc);
  if (rc != 0) return -1;
  snprintf(name, sizeof name, "%s (attribute campaign_resolved)", where);
  if (dr_config_read_text(name, camp, &doc, err, errlen) != 0) return -1;
  rc = apply_sections(c, lc, &doc, 1, err, errlen);
  dr_config_free(&doc);
  return rc;
}

/* stored texts as this droprig writes them: read back (a key they lack takes its default)
 * and printed again. 0 ok (*cfg_out, *camp_out malloc'd), -1 with err */
static int canonical_texts(const char *where, const char *cfg, const char *camp, char **cfg_out, char **camp_out,
                           char *err, size_t errlen) {
  *cfg_out = *camp_out = NULL;
  dr_campaign *c = campaign_alloc();
  load_ctx lc = {{{0}}};
  if (!c) return snprintf(err, errlen, "%s: out of memory", where), -1;
  int rc = parse_stored(c, &lc, where, cfg, camp, err, errlen);
  if (rc == 0 && (!(*cfg_out = dump_spec(&c->base)) || !(*camp_out = resolved_campaign_text(c)))) {
    snprintf(err, errlen, "%s: out of memory", where);
    free(*cfg_out);
    free(*camp_out);
    *cfg_out = *camp_out = NULL;
    rc = -1;
  }
  dr_campaign_free(c);
  return rc;
}

/* 1 when the texts (cfg, camp) stored in `where` are campaign c's scenario and settings,
 * 0 if not (*which: the attribute that differs), -1 when they do not read (err). Compared
 * as this droprig writes them, so a file of an older droprig that lacks a key added since
 * matches a run with that key at its default; texts equal byte for byte match at once. */
int dr_campaign_same_resolved(const dr_campaign *c, const char *where, const char *cfg, const char *camp,
                              const char **which, char *err, size_t errlen) {
  *which = NULL;
  if (!strcmp(cfg, c->config_resolved) && !strcmp(camp, c->campaign_resolved)) return 1;
  char *a[2] = {NULL, NULL}, *b[2] = {NULL, NULL};
  int rc = canonical_texts(where, cfg, camp, &a[0], &a[1], err, errlen);
  if (rc == 0) rc = canonical_texts(c->source, c->config_resolved, c->campaign_resolved, &b[0], &b[1], err, errlen);
  if (rc == 0) {
    *which = strcmp(a[0], b[0]) ? "config_resolved" : strcmp(a[1], b[1]) ? "campaign_resolved" : NULL;
    rc = *which ? 0 : 1;
  }
  for (int i = 0; i < 2; i++) free(a[i]), free(b[i]);
  return rc;
}

/* a sweep's combined file: /designs' variables and rows, the `design` column; c->n_trials becomes
 * the file's (every point's) count. 0, or -1 with err */
static int load_designs(dr_campaign *c, const char *h5path, int nd, int n_file, char *err, size_t errlen) {
  dr_h5r *r = NULL;
  dr_h5r_table *t = NULL;
  char *vars = NULL;
  double *col = NULL;
  int rc = -1;
  if (nd < 1 || nd > 1 << 20 || c->n_trials < 1 || (long long)nd * c->n_trials != n_file) {
    snprintf(err, errlen, "%s: n_trials attribute %d is not n_designs %d x the %d trials of a design point "
             "(campaign_resolved)", h5path, n_file, nd, c->n_trials);
    return -1;
  }
  if (dr_h5r_open(h5path, &r, err, errlen) != 0 || dr_h5r_table_open(r, "/designs", &t, err, errlen) != 0 ||
      dr_h5r_attr_str(r, "/designs", "variables", &vars, err, errlen) != 0)
    goto done;
  if (dr_h5r_table_nrows(t) != (size_t)nd) {
    snprintf(err, errlen, "%s: /designs has %zu rows, n_designs is %d", h5path, dr_h5r_table_nrows(t), nd);
    goto done;
  }
  c->n_designs = nd;
  c->n_per_point = c->n_trials;
  c->design_nvars = 0;
  if (!(col = malloc((size_t)nd * sizeof *col)) ||
      !(c->design_value = calloc((size_t)nd * DR_CAMPAIGN_MAX_DESIGN_VARS, sizeof *c->design_value))) {
    snprintf(err, errlen, "%s: out of memory", h5path);
    goto done;
  }
  for (char *save = NULL, *key = strtok_r(vars, "\n", &save); key; key = strtok_r(NULL, "\n", &save)) {
    const dr_spec_key *k = dr_spec_find(key);
    if (!k || k->kind == DR_KIND_V || c->design_nvars >= DR_CAMPAIGN_MAX_DESIGN_VARS) {
      snprintf(err, errlen, "%s: /designs variable '%s' is not a scalar key of this droprig (or more than %d)",
               h5path, key, DR_CAMPAIGN_MAX_DESIGN_VARS);
      goto done;
    }
    char name[160];
    snprintf(name, sizeof name, "%s", key);
    for (char *p = name; *p; p++)
      if (*p == '.') *p = '_';
    if (dr_h5r_column_f64(t, name, col, err, errlen) != 0) goto done;
    int j = c->design_nvars++;
    c->design_key[j] = k;
    for (int p = 0; p < nd; p++) c->design_value[p * DR_CAMPAIGN_MAX_DESIGN_VARS + j] = col[p];
  }
  c->col_design = dr_schema_add(&c->schema, "design", DR_COL_I32, 1, "-", "design point of the trial (row of /designs)");
  if (c->col_design < 0) {
    snprintf(err, errlen, "%s: cannot add the design column", h5path);
    goto done;
  }
  dr_schema_finish(&c->schema);
  c->n_trials = n_file;
  rc = 0;
done:
  free(col);
  free(vars);
  dr_h5r_table_close(t);
  dr_h5r_close(r);
  return rc;
}

dr_rc dr_campaign_load_stored(const char *h5path, dr_campaign **out, char *err, size_t errlen) {
  *out = NULL;
  dr_h5_meta_read meta;
  dr_rc mrc = dr_h5_read_meta(h5path, &meta, err, errlen);
  if (mrc != DR_OK) return mrc;
  char *resolved = NULL, *camp = NULL;
  if (dr_h5_read_attr_str(h5path, "/", "config_resolved", &resolved, err, errlen) != 0 ||
      dr_h5_read_attr_str(h5path, "/", "campaign_resolved", &camp, err, errlen) != 0) {
    char inner[512];
    snprintf(inner, sizeof inner, "%s", err);
    snprintf(err, errlen, "%s: not written by `droprig campaign` (missing config_resolved or "
             "campaign_resolved attribute): %s", h5path, inner);
    free(resolved);
    dr_h5_meta_read_free(&meta);
    return DR_BAD_INPUT;
  }
  dr_campaign *c = campaign_alloc();
  int rc = c ? 0 : DR_FAIL;
  if (!c) snprintf(err, errlen, "%s: out of memory", h5path);
  load_ctx lc = {{{0}}};
  if (c) {
    snprintf(c->source, sizeof c->source, "%s", h5path);
    c->config_yaml = dup_text(meta.config_yaml);
    rc = parse_stored(c, &lc, h5path, resolved, camp, err, errlen);
    if (rc == 0 && (c->seed != meta.seed || c->trials <= 0)) {
      snprintf(err, errlen, "%s: campaign_resolved (seed %llu, %d trials) does not match the seed "
               "attribute %llu", h5path, (unsigned long long)c->seed, c->trials, (unsigned long long)meta.seed);
      rc = -1;
    }
    if (rc == 0) rc = finish_load(c, &lc, 0, err, errlen);
    double nd;
    char e2[256];
    if (rc == 0 && dr_h5_read_attr_f64(h5path, "/", "n_designs", &nd, e2, sizeof e2) == 0)
      rc = load_designs(c, h5path, (int)nd, meta.n_trials, err, errlen);
    if (rc == 0 && c->n_trials != meta.n_trials) {
      snprintf(err, errlen, "%s: n_trials attribute %d does not match campaign_resolved (%d trials)", h5path,
               meta.n_trials, c->n_trials);
      rc = -1;
    }
    if (rc == 0) { /* what the file holds, byte for byte (merge compares shards by it) */
      free(c->config_resolved);
      free(c->campaign_resolved);
      c->config_resolved = resolved;
      c->campaign_resolved = camp;
      resolved = camp = NULL;
    }
  }
  free(resolved);
  free(camp);
  dr_h5_meta_read_free(&meta);
  if (rc != 0) { /* out of memory, else (-1) attributes that do not make a campaign */
    dr_campaign_free(c);
    return rc > 0 ? (dr_rc)rc : DR_BAD_INPUT;
  }
  *out = c;
  return DR_OK;
}

