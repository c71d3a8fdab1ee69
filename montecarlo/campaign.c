/* campaign.c: loading campaign files, running trials in parallel into the HDF5 log,
 * resume, and merging shards (see campaign.h). */
#define _POSIX_C_SOURCE 200809L
#include "campaign.h"
#include "progress.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "config.h"
#include "dr_assert.h"
#include "journal.h"
#include "droprig.h"
#include "rig.h"
#include "summary.h"
#include "trial.h"

#define DR_MAX_DRAWS DR_CAMPAIGN_MAX_DRAWS
#define DR_MAX_MESSAGES 10     /* per-trial warnings printed before going quiet */

#define DR_CHECKPOINT_S 30.0   /* s between HDF5 checkpoints of a running campaign (default) */
#define DR_WRITE_BLOCK (1 << 18) /* bytes of rows read back from the journal per /trials append */

static void iso_now(char *buf, size_t len) {
  time_t t = time(NULL);
  struct tm tm;
  if (gmtime_r(&t, &tm) == NULL || strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
    snprintf(buf, len, "1970-01-01T00:00:00Z");
}

/* ------------------------------------------------------------------ loading */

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

static int cmp_int(const void *a, const void *b) {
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
  qsort(c->ts_list, (size_t)c->ts_n, sizeof *c->ts_list, cmp_int);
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
    snprintf(err, errlen, "%s: unknown key 'campaign.%s' (value '%s'); campaign keys: %s", src, key, v, names);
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
  int rc = dr_config_apply(&doc, &c->base, extra, err, errlen);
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
static int same_resolved(const dr_campaign *c, const char *where, const char *cfg, const char *camp,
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

/* ------------------------------------------------------------------ one trial */

int dr_campaign_draw_of(const dr_campaign *c, int index, int *k) {
  if (k) *k = c->paired ? index % 2 : 0;
  return c->paired ? index / 2 : index;
}

dr_rc dr_campaign_trial_spec(const dr_campaign *c, int index, dr_spec *spec, double *values, char *err,
                             size_t errlen) {
  double v[DR_DISP_MAX * 3];
  int k, draw = dr_campaign_draw_of(c, index, &k);
  *spec = c->base;
  if (c->sampling == DR_SAMPLING_SALTELLI) dr_disp_sample_saltelli(&c->disp, c->seed, (uint64_t)draw, v);
  else dr_disp_sample(&c->disp, c->sampling == DR_SAMPLING_LHS ? &c->lhs : NULL, c->seed, (uint64_t)draw, v);
  dr_disp_apply(&c->disp, v, spec);
  if (c->paired) spec->controller_mode = k ? c->device_mode : DR_MODE_OFF;
  if (values) memcpy(values, v, (size_t)c->disp.ndims * sizeof *v);
  char src[96];
  snprintf(src, sizeof src, "trial %d (draw %d)", index, draw);
  return dr_spec_validate(spec, src, err, errlen);
}

int dr_campaign_stores_series(const dr_campaign *c, int index) {
  if (index < c->ts_first) return 1;
  return c->ts_n > 0 && bsearch(&index, c->ts_list, (size_t)c->ts_n, sizeof *c->ts_list, cmp_int) != NULL;
}

static void pack_row(const dr_campaign *c, int index, const dr_spec *sp, const double *values,
                     const dr_result *r, int status, void *row) {
  const dr_schema *s = &c->schema;
  memset(row, 0, s->row_size); /* padding bytes too: rows compare with memcmp */
  int k, draw = dr_campaign_draw_of(c, index, &k);
  *dr_row_i32(s, row, 0, 0) = index;
  *dr_row_i32(s, row, 0, 1) = status;
  *dr_row_i32(s, row, 0, c->col_draw) = draw;
  *dr_row_i32(s, row, 0, c->col_device) = sp->controller_mode != DR_MODE_OFF;
  *dr_row_f64(s, row, 0, c->col_height) = sp->release_height;
  *dr_row_i32(s, row, 0, c->col_mode) = sp->controller_mode;
  for (int d = 0; d < c->disp.ndims; d++) *dr_row_f64(s, row, 0, c->col_p0 + d) = values[d];
  int nf;
  const dr_result_field *f = dr_result_fields(&nf);
  for (int i = 0; i < nf; i++) {
    int col = c->res_col[i];
    if (col < 0) continue;
    for (int j = 0; j < s->cols[col].count; j++) {
      double v = dr_result_get(r, &f[i], j);
      if (s->cols[col].type == DR_COL_I32) dr_row_i32(s, row, 0, col)[j] = (int)v;
      else dr_row_f64(s, row, 0, col)[j] = v;
    }
  }
  dr_schema_fill_split(s, row, 1); /* com_x, ... (h5log.h) */
}

dr_rc dr_campaign_run_trial(const dr_campaign *c, int index, void *row, dr_result *res,
                            dr_series *series, char *err, size_t errlen) {
  return dr_campaign_run_trial_ws(c, index, row, res, series, NULL, err, errlen);
}

dr_rc dr_campaign_run_trial_ws(const dr_campaign *c, int index, void *row, dr_result *res, dr_series *series,
                               dr_workspace *ws, char *err, size_t errlen) {
  double values[DR_DISP_MAX * 3];
  dr_spec sp;
  dr_result local;
  dr_result *r = res ? res : &local;
  dr_rc rc = dr_campaign_trial_spec(c, index, &sp, values, err, errlen);
  if (rc == 0) {
    dr_model *m = malloc(sizeof *m);
    char inner[768];
    if (!m) {
      snprintf(err, errlen, "trial %d: out of memory", index);
      rc = DR_FAIL;
    } else if (dr_model_build(&sp, m, inner, sizeof inner) != 0) {
      snprintf(err, errlen, "trial %d: model: %s", index, inner);
      rc = DR_BAD_INPUT;
    } else {
      dr_observer obs;
      if (series) obs = dr_series_observer(series);
      if (dr_trial_run_ws(m, c->seed, (uint64_t)index, r, series ? &obs : NULL, ws, inner, sizeof inner) != 0) {
        snprintf(err, errlen, "trial %d: %s", index, inner);
        rc = DR_FAIL;
      }
    }
    free(m);
  }
  if (rc != 0) dr_result_init(r);
  pack_row(c, index, &sp, values, r, rc == 0 ? r->status : DR_STATUS_ERROR, row);
  if (rc != 0) r->status = DR_STATUS_ERROR;
  return rc;
}

/* ------------------------------------------------------------------ running */

typedef struct slot {
  void *row;        /* packed row, NULL when the trial could not allocate */
  double *ts;       /* series samples (owned), or NULL */
  int ts_n;
  char *msg;        /* set-up error of the trial, or NULL */
} slot;

/* a stored series in the journal */
typedef struct ts_ref {
  int index, nsamples, nchan;
  uint64_t offset;  /* payload offset of the DR_JREC_SERIES record */
} ts_ref;

/* where the journal holds everything: in memory only the offset of each trial's row and
 * the list of stored series; the rows themselves are read back from the journal when the
 * HDF5 file is built (write_output), so memory does not grow with the row size */
typedef struct run_state {
  const dr_campaign *c;
  dr_journal *j;
  const char *out;      /* output path */
  char tmp[4096];       /* OUT.tmp: where the HDF5 file is built */
  char shard[32];
  char created[40];     /* creation time of the campaign (first run), ISO-8601 */
  uint64_t *row_off;    /* [n_trials]: journal payload offset of the index's first journalled
                           row (the one the file keeps, as dr_rows_sort_dedupe), 0: none yet */
  int n_distinct, n_failed; /* distinct rows, rows with status != ok */
  ts_ref *ts;
  size_t nts, tscap;
  int have_meta;        /* scan: the journal's META record matched */
} run_state;

typedef struct writer {
  const dr_campaign *c;
  run_state *rs;
  slot *slots;
  int *queue;       /* positions of finished trials, in completion order */
  int nq, qhead;    /* nq: guarded by the critical section dr_campaign_queue */
  int since_flush;
  int written, ok_rows, retained_rows, not_ok;
  int has_retained; /* the results have a `retained` field */
  int failed;       /* journal, HDF5 or memory failure: stop */
  int max_failed;   /* stop when the file holds more failed trials (< 0: no limit) */
  int too_many_failed;
  char err[1024];
  double h5_s;
  int nmsg;
  /* checkpoints: the HDF5 file rebuilt from the journal while the run goes on */
  double ckpt_every, ckpt_last, ckpt_cost;
  double t_run_start;
  /* progress */
  int show;         /* the one-line display on a terminal */
  int plain;        /* plain lines every few seconds when stderr is not a terminal (CI logs) */
  dr_progress pl;
  double t_start, t_last;
  int total, present; /* trials of this shard; rows present before this run */
  /* work shared with a remote side (dr_campaign_execute_remote) */
  const int *todo;
  int ntodo, next;  /* to-do positions; next: the next one to hand out */
  int stop;         /* stop handing out (failure, --max-failed) */
  int remote_run;   /* trials handed in by dr_campaign_feed_put */
  dr_workspace *ws; /* per OpenMP thread (omp_get_thread_num): its reused physics world */
  int nws;
} writer;

static void progress(writer *w, int final) {
  if (w->plain)
    dr_progress_line(&w->pl, omp_get_wtime(), w->present + w->written, w->written, w->ok_rows,
                     w->has_retained ? w->retained_rows : -1, final);
  if (!w->show) return;
  double now = omp_get_wtime();
  if (!final && now - w->t_last < 0.2) return; /* at most 5 updates per second */
  w->t_last = now;
  double el = now - w->t_start;
  double rate = el > 0 ? w->written / el : 0;
  int done = w->present + w->written;
  char eta[32] = "-";
  if (rate > 0) {
    double s = (w->total - done) / rate;
    if (s >= 3600) snprintf(eta, sizeof eta, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
    else snprintf(eta, sizeof eta, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
  }
  char ret[48] = "";
  if (w->has_retained && w->ok_rows > 0)
    snprintf(ret, sizeof ret, "  retained %.1f%%", 100.0 * w->retained_rows / w->ok_rows);
  fprintf(stderr, "\r\033[Kcampaign: %d/%d trials  %.1f trials/s  ETA %s%s%s", done, w->total, rate, eta, ret,
          final ? "\n" : "");
  fflush(stderr);
}

/* ---- journal contents */

/* notes a journalled row (payload at off, never 0: the file magic comes first); the
 * first row of an index is the one kept */
static void rs_add_row(run_state *rs, const void *row, uint64_t off) {
  const dr_schema *s = &rs->c->schema;
  int index = *dr_row_i32(s, (void *)row, 0, 0);
  DR_ASSERT(off > 0 && index >= 0 && index < rs->c->n_trials);
  if (!rs->row_off[index]) {
    rs->row_off[index] = off;
    rs->n_distinct++;
    if (*dr_row_i32(s, (void *)row, 0, 1) != DR_STATUS_OK) rs->n_failed++;
  }
}

static int rs_add_ts(run_state *rs, int index, int nsamples, int nchan, uint64_t off, char *err, size_t errlen) {
  if (rs->nts == rs->tscap) {
    size_t cap = rs->tscap ? 2 * rs->tscap : 64;
    ts_ref *t = realloc(rs->ts, cap * sizeof *t);
    if (!t) {
      snprintf(err, errlen, "%s: out of memory", rs->out);
      return -1;
    }
    rs->ts = t;
    rs->tscap = cap;
  }
  rs->ts[rs->nts++] = (ts_ref){index, nsamples, nchan, off};
  return 0;
}

/* journal META payload: length-prefixed strings, then seed, n_trials, row_size */
#define META_NSTR 7
enum { M_VERSION, M_YAML, M_RESOLVED, M_CAMPAIGN, M_SHARD, M_CREATED, M_SCHEMA };

static char *schema_signature(const dr_schema *s) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  for (int i = 0; i < s->ncols; i++) fprintf(f, "%s:%d:%d\n", s->cols[i].name, s->cols[i].type, s->cols[i].count);
  fclose(f);
  return buf;
}

static int journal_meta(run_state *rs, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  char *sig = schema_signature(&c->schema);
  const char *str[META_NSTR] = {dr_version(), c->config_yaml, c->config_resolved, c->campaign_resolved, rs->shard,
                                rs->created, sig};
  size_t n = 8 + 4 + 4;
  for (int i = 0; i < META_NSTR; i++) n += 4 + (str[i] ? strlen(str[i]) : 0);
  char *p = malloc(n), *q = p;
  if (!p || !sig) {
    free(p);
    free(sig);
    snprintf(err, errlen, "%s: out of memory", rs->out);
    return -1;
  }
  for (int i = 0; i < META_NSTR; i++) {
    uint32_t l = str[i] ? (uint32_t)strlen(str[i]) : 0;
    memcpy(q, &l, 4);
    if (l) memcpy(q + 4, str[i], l);
    q += 4 + l;
  }
  uint64_t seed = c->seed;
  int32_t nt = c->n_trials;
  uint32_t rsz = (uint32_t)c->schema.row_size;
  memcpy(q, &seed, 8);
  memcpy(q + 8, &nt, 4);
  memcpy(q + 12, &rsz, 4);
  int rc = dr_journal_append(rs->j, DR_JREC_META, 0, p, n, NULL, err, errlen);
  free(p);
  free(sig);
  return rc;
}

/* compares a journal META record with this run; 0 same campaign, -1 (err) */
/* same_resolved over the journal META strings (not NUL-terminated) */
static int meta_same_resolved(const dr_campaign *c, const char *jp, const char *const *str, const uint32_t *len,
                              const char **which, char *err, size_t errlen) {
  char *cfg = malloc((size_t)len[M_RESOLVED] + 1), *camp = malloc((size_t)len[M_CAMPAIGN] + 1);
  int rc = -1;
  if (!cfg || !camp) {
    snprintf(err, errlen, "%s: out of memory", jp);
  } else {
    memcpy(cfg, str[M_RESOLVED], len[M_RESOLVED]);
    cfg[len[M_RESOLVED]] = '\0';
    memcpy(camp, str[M_CAMPAIGN], len[M_CAMPAIGN]);
    camp[len[M_CAMPAIGN]] = '\0';
    rc = same_resolved(c, jp, cfg, camp, which, err, errlen);
  }
  free(cfg);
  free(camp);
  return rc;
}

static int check_meta(run_state *rs, const dr_jrec *r, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  const char *jp = dr_journal_path(rs->j);
  const char *p = r->data, *end = p + r->len;
  const char *str[META_NSTR];
  uint32_t len[META_NSTR];
  for (int i = 0; i < META_NSTR; i++) {
    if (end - p < 4) goto bad;
    memcpy(&len[i], p, 4);
    if ((uint64_t)(end - p - 4) < len[i]) goto bad;
    str[i] = p + 4;
    p += 4 + len[i];
  }
  if (end - p != 16) goto bad;
  uint64_t seed;
  int32_t nt;
  uint32_t rsz;
  memcpy(&seed, p, 8);
  memcpy(&nt, p + 8, 4);
  memcpy(&rsz, p + 12, 4);
#define SAME(i, s) (len[i] == strlen(s) && memcmp(str[i], s, len[i]) == 0)
  char *sig = schema_signature(&c->schema);
  int rc = -1, same;
  const char *which;
  if (!sig) snprintf(err, errlen, "%s: out of memory", jp);
  else if (!SAME(M_YAML, c->config_yaml))
    snprintf(err, errlen, "%s: --resume: the unfinished run was started from a different campaign config "
             "(its config_yaml differs from %s)", rs->out, c->source);
  else if (seed != c->seed)
    snprintf(err, errlen, "%s: --resume: the unfinished run has seed %llu, this run seed %llu", rs->out,
             (unsigned long long)seed, (unsigned long long)c->seed);
  else if (nt != c->n_trials)
    snprintf(err, errlen, "%s: --resume: the unfinished run has n_trials %d, this run %d (same --trials?)", rs->out,
             (int)nt, c->n_trials);
  else if (!SAME(M_SHARD, rs->shard))
    snprintf(err, errlen, "%s: --resume: the unfinished run is shard %.*s, this run shard %s", rs->out,
             (int)len[M_SHARD], str[M_SHARD], rs->shard);
  else if ((same = meta_same_resolved(c, jp, str, len, &which, err, errlen)) <= 0) {
    if (same == 0)
      snprintf(err, errlen, "%s: --resume: the stored %s differs from this run's (an included file changed?); "
               "start a new file instead", rs->out, which);
  } else if (!SAME(M_SCHEMA, sig) || rsz != c->schema.row_size)
    snprintf(err, errlen, "%s: --resume: the unfinished run has other /trials columns (another droprig "
             "version?); start a new file instead", rs->out);
  else {
    snprintf(rs->created, sizeof rs->created, "%.*s", (int)(len[M_CREATED] < 39 ? len[M_CREATED] : 39),
             str[M_CREATED]);
    rc = 0;
  }
#undef SAME
  free(sig);
  return rc;
bad:
  snprintf(err, errlen, "%s: damaged campaign journal (bad META record)", jp);
  return -1;
}

typedef struct scan_ctx {
  run_state *rs;
  char *err;
  size_t errlen;
} scan_ctx;

/* 2: mismatch or damage (bad input), 1: out of memory */
static int scan_record(void *user, const dr_jrec *r) {
  scan_ctx *sc = user;
  run_state *rs = sc->rs;
  const dr_campaign *c = rs->c;
  if (r->type == DR_JREC_META) {
    if (rs->have_meta) return 0;
    if (check_meta(rs, r, sc->err, sc->errlen) != 0) return 2;
    rs->have_meta = 1;
    return 0;
  }
  if (!rs->have_meta) {
    snprintf(sc->err, sc->errlen, "%s: damaged campaign journal (rows before its META record)",
             dr_journal_path(rs->j));
    return 2;
  }
  if (r->index < 0 || r->index >= c->n_trials) {
    snprintf(sc->err, sc->errlen, "%s: campaign journal record for trial %d outside [0, %d)", dr_journal_path(rs->j),
             r->index, c->n_trials);
    return 2;
  }
  if (r->type == DR_JREC_ROW) {
    if (r->len != c->schema.row_size || *dr_row_i32(&c->schema, (void *)r->data, 0, 0) != r->index) {
      snprintf(sc->err, sc->errlen, "%s: damaged campaign journal (row of trial %d)", dr_journal_path(rs->j),
               r->index);
      return 2;
    }
    rs_add_row(rs, r->data, r->offset);
    return 0;
  }
  int32_t ns = 0, nc = 0;
  if (r->len >= 8) {
    memcpy(&ns, r->data, 4);
    memcpy(&nc, (const char *)r->data + 4, 4);
  }
  if (r->len < 8 || ns < 1 || nc != DR_SERIES_NCHAN || r->len != 8 + (uint64_t)ns * (uint64_t)nc * 8) {
    snprintf(sc->err, sc->errlen, "%s: damaged campaign journal (series of trial %d)", dr_journal_path(rs->j),
             r->index);
    return 2;
  }
  return rs_add_ts(rs, r->index, ns, nc, r->offset + 8, sc->err, sc->errlen) ? 1 : 0;
}

/* queues one trial's series (before its row: a journalled row implies its series) */
static int journal_series(run_state *rs, int index, int nsamples, const double *data, char *err, size_t errlen) {
  size_t n = 8 + (size_t)nsamples * DR_SERIES_NCHAN * sizeof(double);
  char *p = malloc(n);
  if (!p) {
    snprintf(err, errlen, "%s: out of memory for the series of trial %d", rs->out, index);
    return -1;
  }
  int32_t ns = nsamples, nc = DR_SERIES_NCHAN;
  memcpy(p, &ns, 4);
  memcpy(p + 4, &nc, 4);
  memcpy(p + 8, data, n - 8);
  uint64_t off;
  int rc = dr_journal_append(rs->j, DR_JREC_SERIES, index, p, n, &off, err, errlen);
  free(p);
  if (rc == 0) rc = rs_add_ts(rs, index, nsamples, DR_SERIES_NCHAN, off + 8, err, errlen);
  return rc;
}

static int journal_row(run_state *rs, const void *row, char *err, size_t errlen) {
  const dr_schema *s = &rs->c->schema;
  int index = *dr_row_i32(s, (void *)row, 0, 0);
  uint64_t off;
  if (dr_journal_append(rs->j, DR_JREC_ROW, index, row, s->row_size, &off, err, errlen) != 0) return -1;
  rs_add_row(rs, row, off);
  return 0;
}

static int cmp_ts(const void *a, const void *b) {
  const ts_ref *x = a, *y = b;
  if (x->index != y->index) return (x->index > y->index) - (x->index < y->index);
  return (x->offset > y->offset) - (x->offset < y->offset);
}

static int write_root_attrs(dr_h5 *h, const dr_campaign *c, char *err, size_t errlen) {
  if (dr_h5_write_attr_str(h, "/", "config_resolved", c->config_resolved, err, errlen) ||
      dr_h5_write_attr_str(h, "/", "campaign_resolved", c->campaign_resolved, err, errlen))
    return -1;
  return 0;
}

/* builds the HDF5 file from the journal (synced first) as OUT.tmp and renames it onto
 * OUT. final: the summary, run_time_s and complete = 1; else a checkpoint (complete = 0,
 * no summary). */
static int write_output(run_state *rs, int final, double run_time, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  if (dr_journal_sync(rs->j, err, errlen) != 0) return -1;
  dr_h5_meta meta = {dr_version(), c->config_yaml, c->seed, c->n_trials, rs->shard, rs->created};
  dr_h5 *h = NULL;
  if (dr_h5_create(rs->tmp, 1, &meta, &c->schema, &h, err, errlen) != 0) return -1;
  size_t rsz = c->schema.row_size, n = (size_t)rs->n_distinct;
  size_t blk = DR_WRITE_BLOCK / rsz > 0 ? DR_WRITE_BLOCK / rsz : 1; /* ~260 rows of ~1 kB */
  if (blk > n) blk = n;
  char *rows = blk ? malloc(blk * rsz) : NULL;
  double *data = NULL;
  size_t datacap = 0;
  dr_summary_cols sc;
  int rc = -1, have_sc = 0;
  if (blk && !rows) {
    snprintf(err, errlen, "%s: out of memory", rs->out);
    goto bad;
  }
  if (write_root_attrs(h, c, err, errlen) != 0) goto bad;
  if (rs->nts) qsort(rs->ts, rs->nts, sizeof *rs->ts, cmp_ts);
  for (size_t i = 0; i < rs->nts; i++) {
    const ts_ref *t = &rs->ts[i];
    if (i + 1 < rs->nts && rs->ts[i + 1].index == t->index) continue; /* a rerun's later copy wins */
    if (!rs->row_off[t->index]) continue;                              /* its row was torn off */
    size_t need = (size_t)t->nsamples * (size_t)t->nchan;
    if (need > datacap) {
      double *d = realloc(data, need * sizeof *d);
      if (!d) {
        snprintf(err, errlen, "%s: out of memory for the series of trial %d", rs->out, t->index);
        goto bad;
      }
      data = d;
      datacap = need;
    }
    if (dr_journal_read_at(rs->j, t->offset, data, need * sizeof *data, err, errlen) != 0 ||
        dr_h5_write_timeseries(h, t->index, t->nsamples, t->nchan, data, dr_series_names, dr_series_units, err,
                               errlen) != 0)
      goto bad;
  }
  if (final) {
    if (dr_summary_cols_init(&sc, &c->schema, n) != 0) {
      snprintf(err, errlen, "%s: out of memory for the /summary columns", rs->out);
      goto bad;
    }
    have_sc = 1;
  }
  /* the rows by index, the first journalled one of each (dr_rows_sort_dedupe's choice),
     read back from the journal and appended a block at a time */
  size_t put = 0, nb = 0;
  for (int i = 0; i < c->n_trials; i++) {
    if (rs->row_off[i]) {
      char *row = rows + nb * rsz;
      if (dr_journal_read_at(rs->j, rs->row_off[i], row, rsz, err, errlen) != 0) goto bad;
      if (*dr_row_i32(&c->schema, row, 0, 0) != i) {
        snprintf(err, errlen, "%s: damaged campaign journal (the row of trial %d reads back as trial %d)",
                 dr_journal_path(rs->j), i, *dr_row_i32(&c->schema, row, 0, 0));
        goto bad;
      }
      nb++;
    }
    if (nb && (nb == blk || i == c->n_trials - 1)) {
      if (dr_h5_append(h, rows, nb, err, errlen) != 0) goto bad;
      if (have_sc) dr_summary_cols_put(&sc, &c->schema, rows, put, nb);
      put += nb;
      nb = 0;
    }
  }
  DR_ASSERT(put == n);
  if (final && (dr_summary_write_input(h, &c->schema, &sc.in, c->paired, err, errlen) != 0 ||
                dr_h5_write_attr_f64(h, "/", "run_time_s", run_time, err, errlen) != 0))
    goto bad;
  if (dr_h5_write_attr_int(h, "/", "complete", final ? 1 : 0, err, errlen) != 0) goto bad;
  rc = 0;
bad:
  if (have_sc) dr_summary_cols_free(&sc);
  free(rows);
  free(data);
  if (rc != 0) {
    dr_h5_close(h);
    unlink(rs->tmp);
    return -1;
  }
  if (dr_h5_finish(h, err, errlen) != 0) {
    unlink(rs->tmp);
    return -1;
  }
  return dr_h5_commit(rs->tmp, rs->out, err, errlen);
}

/* journals every queued trial: series first, then the row; fsync every flush_every rows
 * (or at the end); a checkpoint of the HDF5 file when one is due. Master thread only. */
static void drain(writer *w, int final) {
  int from, to;
#pragma omp critical(dr_campaign_queue)
  {
    from = w->qhead;
    to = w->nq;
    w->qhead = to;
  }
  const dr_campaign *c = w->c;
  run_state *rs = w->rs;
  int cst = 1, cret = dr_schema_find(&c->schema, "retained");
  double t0 = omp_get_wtime();
  for (int q = from; q < to; q++) {
    slot *s = &w->slots[w->queue[q]];
    if (s->msg) {
      if (w->nmsg < DR_MAX_MESSAGES) fprintf(stderr, "droprig campaign: warning: %s\n", s->msg);
      else if (w->nmsg == DR_MAX_MESSAGES) fprintf(stderr, "droprig campaign: (further warnings suppressed)\n");
      w->nmsg++;
      free(s->msg);
      s->msg = NULL;
    }
    if (!s->row && !w->failed) {
      w->failed = 1;
      snprintf(w->err, sizeof w->err, "%s: out of memory for a trial row", rs->out);
    }
    if (s->row && !w->failed) {
      int index = *dr_row_i32(&c->schema, s->row, 0, 0);
      if ((s->ts && journal_series(rs, index, s->ts_n, s->ts, w->err, sizeof w->err) != 0) ||
          journal_row(rs, s->row, w->err, sizeof w->err) != 0) {
        w->failed = 1;
      } else {
        w->written++;
        w->since_flush++;
        int st = *dr_row_i32(&c->schema, s->row, 0, cst);
        if (st == DR_STATUS_OK) {
          w->ok_rows++;
          if (cret >= 0) w->retained_rows += dr_summary_retained(&c->schema, s->row, 0);
        } else {
          w->not_ok++;
        }
      }
    }
    free(s->ts);
    s->ts = NULL;
    free(s->row);
    s->row = NULL;
  }
  if (!w->failed && w->max_failed >= 0 && rs->n_failed > w->max_failed) w->too_many_failed = 1;
  if (!w->failed && w->since_flush > 0 && (w->since_flush >= c->flush_every || final || w->too_many_failed)) {
    if (dr_journal_sync(rs->j, w->err, sizeof w->err) != 0) w->failed = 1;
    w->since_flush = 0;
    double now = omp_get_wtime();
    if (!w->failed && !final && w->ckpt_every > 0 && now - w->ckpt_last >= w->ckpt_every &&
        now - w->ckpt_last >= 20 * w->ckpt_cost) { /* a checkpoint costs at most ~5 % of the run */
      if (write_output(rs, 0, 0, w->err, sizeof w->err) != 0) w->failed = 1;
      w->ckpt_last = omp_get_wtime();
      w->ckpt_cost = w->ckpt_last - now;
    }
  }
  w->h5_s += omp_get_wtime() - t0;
  progress(w, 0);
}

/* runs trial index into slot p and queues it (any thread) */
static void run_slot(writer *w, int index, int p) {
  const dr_campaign *c = w->c;
  slot *s = &w->slots[p];
  s->row = malloc(c->schema.row_size);
  if (s->row) {
    dr_series ser;
    int keep = dr_campaign_stores_series(c, index);
    dr_series_init(&ser);
    char terr[1024];
    int t = omp_get_thread_num();
    dr_workspace *ws = t < w->nws ? &w->ws[t] : NULL;
    if (dr_campaign_run_trial_ws(c, index, s->row, NULL, keep ? &ser : NULL, ws, terr, sizeof terr) != 0) {
      size_t n = strlen(terr) + 1;
      if ((s->msg = malloc(n))) memcpy(s->msg, terr, n);
    }
    if (keep && ser.n > 0) {
      s->ts = ser.data; /* ownership moves to the writer */
      s->ts_n = ser.n;
    } else {
      dr_series_free(&ser);
    }
  }
#pragma omp critical(dr_campaign_queue)
  w->queue[w->nq++] = p;
}

/* same_resolved over the config_resolved and campaign_resolved attributes of path */
static int file_same_resolved(const dr_campaign *c, const char *path, const char **which, char *err, size_t errlen) {
  char *cfg = NULL, *camp = NULL;
  int rc = -1;
  if (dr_h5_read_attr_str(path, "/", "config_resolved", &cfg, err, errlen) == 0 &&
      dr_h5_read_attr_str(path, "/", "campaign_resolved", &camp, err, errlen) == 0)
    rc = same_resolved(c, path, cfg, camp, which, err, errlen);
  free(cfg);
  free(camp);
  return rc;
}

/* --resume from the HDF5 file alone (no journal): it must belong to this very campaign */
static int check_resume(const dr_campaign *c, const char *path, const char *shard, char *created, size_t clen,
                        char *err, size_t errlen) {
  dr_h5_meta_read m;
  if (dr_h5_read_meta(path, &m, err, errlen) != 0) return -1;
  int rc = 0;
  if (strcmp(m.config_yaml, c->config_yaml) != 0)
    snprintf(err, errlen, "%s: --resume: the file was written from a different campaign config "
             "(its config_yaml differs from %s)", path, c->source), rc = -1;
  else if (m.seed != c->seed)
    snprintf(err, errlen, "%s: --resume: the file has seed %llu, this run seed %llu", path,
             (unsigned long long)m.seed, (unsigned long long)c->seed), rc = -1;
  else if (m.n_trials != c->n_trials)
    snprintf(err, errlen, "%s: --resume: the file has n_trials %d, this run %d (same --trials?)", path,
             m.n_trials, c->n_trials), rc = -1;
  else if (strcmp(m.shard, shard) != 0)
    snprintf(err, errlen, "%s: --resume: the file is shard %s, this run shard %s", path, m.shard, shard), rc = -1;
  if (rc == 0) snprintf(created, clen, "%s", m.created);
  dr_h5_meta_read_free(&m);
  if (rc) return -1;
  const char *which;
  int eq = file_same_resolved(c, path, &which, err, errlen);
  if (eq == 0)
    snprintf(err, errlen, "%s: --resume: the stored %s differs from this run's (an included file "
             "changed?); start a new file instead", path, which);
  return eq == 1 ? 0 : -1;
}

/* 1 when the HDF5 file at path is a finished campaign file (complete = 1; files of
 * droprig before the journal: run_time_s present), 0 if not */
static int file_complete(const char *path) {
  double v;
  char e[512];
  if (dr_h5_read_attr_f64(path, "/", "complete", &v, e, sizeof e) == 0) return v == 1;
  return dr_h5_read_attr_f64(path, "/", "run_time_s", &v, e, sizeof e) == 0;
}

/* marks in has[n_trials] the trial indices of the n rows behind rd (schema fs), reading blk
 * rows at a time into rows, and counts the newly marked ones in *count (also those before a
 * read error); 0, or -1 on a read error (err) */
static int mark_file_indices(dr_h5_trials_reader *rd, const dr_schema *fs, size_t n, size_t blk, char *rows,
                             unsigned char *has, int n_trials, int *count, char *err, size_t errlen) {
  for (size_t at = 0; at < n; at += blk) {
    size_t m = n - at < blk ? n - at : blk;
    if (dr_h5_trials_read(rd, at, m, rows, err, errlen) != 0) return -1;
    for (size_t i = 0; i < m; i++) {
      int ix = *dr_row_i32(fs, rows, i, 0);
      if (ix >= 0 && ix < n_trials && !has[ix]) {
        has[ix] = 1;
        (*count)++;
      }
    }
  }
  return 0;
}

/* distinct trial indices in /trials of path (a finished file: its rows), read a block at a
 * time; 0 when unreadable */
static int file_distinct_rows(const dr_campaign *c, const char *path) {
  dr_schema *fs = malloc(sizeof *fs);
  dr_h5_trials_reader *rd = NULL;
  unsigned char *has = calloc((size_t)(c->n_trials ? c->n_trials : 1), 1);
  char *rows = NULL, e[1024];
  size_t n = 0;
  int count = 0;
  if (fs && has && dr_h5_trials_open(path, fs, &rd, &n, e, sizeof e) == 0 && fs->ncols > 0 &&
      !strcmp(fs->cols[0].name, "index") && fs->cols[0].type == DR_COL_I32 && fs->row_size > 0) {
    size_t blk = DR_WRITE_BLOCK / fs->row_size > 0 ? DR_WRITE_BLOCK / fs->row_size : 1;
    if ((rows = malloc(blk * fs->row_size))) mark_file_indices(rd, fs, n, blk, rows, has, c->n_trials, &count, e, sizeof e);
  }
  dr_h5_trials_close(rd);
  free(rows);
  free(has);
  free(fs);
  return count;
}

/* --resume of an unfinished file without a journal (written by droprig before the
 * journal, or its journal deleted): the journal is seeded from the file's rows + series.
 * The file is read a block of rows at a time: first which indices have a row, then the
 * series of those (journalled and synced first: a journalled row implies its series), then
 * the first row of each index in file order (dr_rows_sort_dedupe's choice), synced per
 * block, so the journal's queue holds one block, not the file. */
static int seed_from_file(run_state *rs, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  dr_schema *fs = malloc(sizeof *fs);
  dr_h5_trials_reader *rd = NULL;
  char *rows = NULL;
  unsigned char *has = NULL;
  size_t n = 0, rsz = c->schema.row_size, blk = DR_WRITE_BLOCK / rsz > 0 ? DR_WRITE_BLOCK / rsz : 1;
  int *idx = NULL, nts = 0, rc = DR_CAMPAIGN_USAGE;
  if (!fs) {
    snprintf(err, errlen, "%s: out of memory", rs->out);
    return DR_CAMPAIGN_FAIL;
  }
  if (dr_h5_trials_open(rs->out, fs, &rd, &n, err, errlen) != 0) goto done;
  if (!dr_schema_equal(fs, &c->schema)) {
    snprintf(err, errlen, "%s: --resume: /trials columns differ from this campaign's (another droprig version?)",
             rs->out);
    goto done;
  }
  if (dr_h5_list_timeseries(rs->out, &idx, &nts, err, errlen) != 0) goto done;
  rc = DR_CAMPAIGN_FAIL;
  if (blk > n) blk = n ? n : 1;
  if (!(rows = malloc(blk * rsz)) || !(has = calloc((size_t)(c->n_trials ? c->n_trials : 1), 1))) {
    snprintf(err, errlen, "%s: out of memory", rs->out);
    goto done;
  }
  int present = 0;
  if (mark_file_indices(rd, &c->schema, n, blk, rows, has, c->n_trials, &present, err, errlen) != 0) {
    rc = DR_CAMPAIGN_USAGE;
    goto done;
  }
  for (int k = 0; k < nts; k++) {
    if (idx[k] < 0 || idx[k] >= c->n_trials || !has[idx[k]]) continue;
    dr_h5_timeseries ts;
    if (dr_h5_read_timeseries(rs->out, idx[k], &ts, err, errlen) != 0) {
      rc = DR_CAMPAIGN_USAGE;
      goto done;
    }
    int bad = ts.nchan != DR_SERIES_NCHAN || journal_series(rs, idx[k], ts.nsamples, ts.data, err, errlen) != 0;
    dr_h5_timeseries_free(&ts);
    if (bad) goto done;
  }
  if (dr_journal_sync(rs->j, err, errlen) != 0) goto done;
  for (size_t at = 0; at < n; at += blk) {
    size_t m = n - at < blk ? n - at : blk;
    if (dr_h5_trials_read(rd, at, m, rows, err, errlen) != 0) {
      rc = DR_CAMPAIGN_USAGE;
      goto done;
    }
    for (size_t i = 0; i < m; i++) {
      int ix = *dr_row_i32(&c->schema, rows, i, 0);
      if (ix < 0 || ix >= c->n_trials || rs->row_off[ix]) continue; /* fill row, or a later copy */
      if (journal_row(rs, rows + i * rsz, err, errlen) != 0) goto done;
    }
    if (dr_journal_sync(rs->j, err, errlen) != 0) goto done;
  }
  rc = dr_journal_sync(rs->j, err, errlen) == 0 ? DR_CAMPAIGN_OK : DR_CAMPAIGN_FAIL;
done:
  dr_h5_trials_close(rd);
  free(has);
  free(rows);
  free(idx);
  free(fs);
  return rc;
}

static volatile sig_atomic_t dr_campaign_sig = 0;
static int dr_campaign_handlers = 0;

static void on_signal(int sig) { dr_campaign_sig = sig; }

void dr_campaign_signals_install(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND; /* a second signal kills at once; the journal is still valid */
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGXFSZ, SIG_IGN); /* a file-size limit: write() fails with EFBIG, reported as such */
  dr_campaign_handlers = 1;
}

int dr_campaign_signal(void) { return dr_campaign_sig; }

void dr_campaign_signal_raise(int sig) {
  if (!dr_campaign_sig) dr_campaign_sig = sig;
}

static const char *sig_name(int sig) { return sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "a signal"; }

static void rs_free(run_state *rs) {
  free(rs->row_off);
  free(rs->ts);
  rs->row_off = NULL;
  rs->ts = NULL;
}

/* ---- work done elsewhere (campaign.h, dr_campaign_execute_remote) */

int dr_campaign_feed_claim(dr_campaign_feed *f, int n, int *first) {
  writer *w = (writer *)f;
  int stop;
#pragma omp atomic read
  stop = w->stop;
  if (stop || dr_campaign_sig || n <= 0) return 0;
  int v;
#pragma omp atomic capture
  {
    v = w->next;
    w->next += n;
  }
  if (v >= w->ntodo) return 0;
  *first = v;
  return v + n > w->ntodo ? w->ntodo - v : n;
}

int dr_campaign_feed_index(const dr_campaign_feed *f, int p) {
  const writer *w = (const writer *)f;
  return p >= 0 && p < w->ntodo ? w->todo[p] : -1;
}

dr_rc dr_campaign_feed_put(dr_campaign_feed *f, int p, const void *row, const double *ts, int ts_n, const char *msg) {
  writer *w = (writer *)f;
  const dr_campaign *c = w->c;
  if (p < 0 || p >= w->ntodo || w->slots[p].row) return DR_FAIL;
  if (*dr_row_i32(&c->schema, (void *)row, 0, 0) != w->todo[p]) return DR_FAIL; /* not the trial handed out */
  slot *s = &w->slots[p];
  size_t nts = (size_t)ts_n * DR_SERIES_NCHAN * sizeof(double);
  if (!(s->row = malloc(c->schema.row_size))) return DR_FAIL;
  memcpy(s->row, row, c->schema.row_size);
  if (ts && ts_n > 0) {
    if (!(s->ts = malloc(nts))) return DR_FAIL;
    memcpy(s->ts, ts, nts);
    s->ts_n = ts_n;
  }
  if (msg && *msg) {
    size_t n = strlen(msg) + 1;
    if ((s->msg = malloc(n))) memcpy(s->msg, msg, n);
  }
  w->remote_run++;
#pragma omp critical(dr_campaign_queue)
  w->queue[w->nq++] = p;
  return DR_OK;
}

/* the master thread serves remote->poll and journals; threads others run trials */
static int run_with_remote(writer *w, const dr_campaign_remote *remote, int *todo, int ntodo, int threads) {
  int nlocal = 0, local_done = 0;
  w->todo = todo;
  w->ntodo = ntodo;
  w->stop = w->too_many_failed;
#pragma omp parallel num_threads(threads + 1) reduction(+ : nlocal)
  {
    if (omp_get_thread_num() == 0) {
      for (;;) {
        int stop, ldone;
#pragma omp atomic read
        stop = w->stop;
        char rerr[1024];
        int r = remote->poll(remote->user, (dr_campaign_feed *)w, stop || dr_campaign_sig != 0, rerr, sizeof rerr);
        drain(w, 0);
        if (r < 0 && !w->failed) {
          w->failed = 1;
          snprintf(w->err, sizeof w->err, "%s", rerr);
        }
        if (w->failed || w->too_many_failed) {
#pragma omp atomic write
          w->stop = 1;
        }
#pragma omp atomic read
        ldone = local_done;
        if (r != 0 && ldone == threads) break;
        struct timespec ts = {0, 500000}; /* 0.5 ms */
        nanosleep(&ts, NULL);
      }
    } else {
      int p;
      while (dr_campaign_feed_claim((dr_campaign_feed *)w, 1, &p) == 1) {
        run_slot(w, todo[p], p);
        nlocal++;
      }
#pragma omp atomic update
      local_done++;
    }
  }
  return nlocal + w->remote_run;
}

/* opens (or starts) the journal of o->out_path; returns DR_CAMPAIGN_OK, or a code with
 * err when the run must not start. *noop = 1: --resume of a finished file, nothing to do. */
static int open_run(run_state *rs, const dr_campaign_run_opts *o, int *noop, char *err, size_t errlen) {
  const dr_campaign *c = rs->c;
  const char *path = rs->out;
  char jpath[4096];
  *noop = 0;
  if (strlen(path) + 16 > sizeof jpath) {
    snprintf(err, errlen, "%s: output path too long", path);
    return DR_CAMPAIGN_USAGE;
  }
  snprintf(jpath, sizeof jpath, "%s.journal", path);
  snprintf(rs->tmp, sizeof rs->tmp, "%s.tmp", path);
  struct stat sb;
  int out_exists = stat(path, &sb) == 0;
  if (out_exists && S_ISDIR(sb.st_mode)) {
    snprintf(err, errlen, "%s is a directory, not a campaign file", path);
    return DR_CAMPAIGN_USAGE;
  }
  if (!(rs->row_off = calloc((size_t)(c->n_trials ? c->n_trials : 1), sizeof *rs->row_off))) {
    snprintf(err, errlen, "%s: out of memory for %d trials", path, c->n_trials);
    return DR_CAMPAIGN_FAIL;
  }
  int created = 0;
  if (!o->resume) {
    if (out_exists && !o->force) {
      snprintf(err, errlen, "%s exists; use --force to overwrite it (or --resume to continue it)", path);
      return DR_CAMPAIGN_USAGE;
    }
    if (!o->force && stat(jpath, &sb) == 0) {
      snprintf(err, errlen, "%s: an unfinished run of a campaign is journalled in %s; use --resume to "
               "continue it or --force to start over", path, jpath);
      return DR_CAMPAIGN_USAGE;
    }
    /* the lock first: --force must not touch a file another campaign is writing */
    int r = dr_journal_open(jpath, 1, &rs->j, &created, err, errlen);
    if (r != 0) return DR_CAMPAIGN_USAGE;
    iso_now(rs->created, sizeof rs->created);
    unlink(rs->tmp);
    if (o->force) unlink(path);
    if (dr_journal_reset(rs->j, err, errlen) != 0 || journal_meta(rs, err, errlen) != 0 ||
        dr_journal_sync(rs->j, err, errlen) != 0) {
      dr_journal_close(rs->j, 1);
      rs->j = NULL;
      return DR_CAMPAIGN_FAIL;
    }
    return DR_CAMPAIGN_OK;
  }
  dr_rc r = dr_journal_open(jpath, 0, &rs->j, NULL, err, errlen);
  if (r != DR_OK) return DR_CAMPAIGN_USAGE;
  if (!rs->j) { /* no journal: the HDF5 file is all there is */
    if (!out_exists) {
      snprintf(err, errlen, "%s: --resume: no such file (run without --resume to start the campaign)", path);
      return DR_CAMPAIGN_USAGE;
    }
    if (check_resume(c, path, rs->shard, rs->created, sizeof rs->created, err, errlen) != 0) return DR_CAMPAIGN_USAGE;
    if (file_complete(path)) {
      *noop = 1;
      return DR_CAMPAIGN_OK;
    }
    if ((r = dr_journal_open(jpath, 1, &rs->j, &created, err, errlen)) != 0) return DR_CAMPAIGN_USAGE;
    if (!rs->created[0]) iso_now(rs->created, sizeof rs->created);
    unlink(rs->tmp);
    int rc = DR_CAMPAIGN_FAIL;
    if (dr_journal_reset(rs->j, err, errlen) == 0 && journal_meta(rs, err, errlen) == 0)
      rc = seed_from_file(rs, err, errlen);
    if (rc != DR_CAMPAIGN_OK) {
      dr_journal_close(rs->j, 1);
      rs->j = NULL;
    }
    return rc;
  }
  /* the journal: validate everything before writing anything */
  scan_ctx sc = {rs, err, errlen};
  int torn = 0;
  int s = dr_journal_scan(rs->j, scan_record, &sc, &torn, err, errlen);
  if (s != 0) {
    dr_journal_close(rs->j, 0);
    rs->j = NULL;
    return s == 1 ? DR_CAMPAIGN_FAIL : DR_CAMPAIGN_USAGE;
  }
  if (!rs->have_meta) { /* killed while the run was starting: nothing in it yet */
    if (out_exists && file_complete(path) &&
        check_resume(c, path, rs->shard, rs->created, sizeof rs->created, err, errlen) == 0) {
      dr_journal_close(rs->j, 1);
      rs->j = NULL;
      *noop = 1;
      return DR_CAMPAIGN_OK;
    }
    if (out_exists && check_resume(c, path, rs->shard, rs->created, sizeof rs->created, err, errlen) != 0) {
      dr_journal_close(rs->j, 0);
      rs->j = NULL;
      return DR_CAMPAIGN_USAGE;
    }
    iso_now(rs->created, sizeof rs->created);
    int rc = DR_CAMPAIGN_FAIL;
    if (dr_journal_reset(rs->j, err, errlen) == 0 && journal_meta(rs, err, errlen) == 0)
      rc = out_exists && !file_complete(path) ? seed_from_file(rs, err, errlen)
                                              : (dr_journal_sync(rs->j, err, errlen) == 0 ? DR_CAMPAIGN_OK
                                                                                          : DR_CAMPAIGN_FAIL);
    return rc;
  }
  if (torn && dr_journal_truncate_tail(rs->j, err, errlen) != 0) return DR_CAMPAIGN_FAIL;
  unlink(rs->tmp);
  return DR_CAMPAIGN_OK;
}

dr_rc dr_campaign_execute(const dr_campaign *c, const dr_campaign_run_opts *o, dr_campaign_stats *stats,
                          char *err, size_t errlen) {
  return dr_campaign_execute_remote(c, o, NULL, stats, err, errlen);
}

dr_rc dr_campaign_execute_remote(const dr_campaign *c, const dr_campaign_run_opts *o, const dr_campaign_remote *remote,
                                 dr_campaign_stats *stats, char *err, size_t errlen) {
  double t_start = omp_get_wtime();
  dr_campaign_stats st;
  memset(&st, 0, sizeof st);
  if (stats) *stats = st;
  int sk = o->shard_n > 0 ? o->shard_k : 0, sn = o->shard_n > 0 ? o->shard_n : 1;
  if (sk < 0 || sk >= sn) {
    snprintf(err, errlen, "--shard %d/%d: K must be in [0, N)", sk, sn);
    return DR_CAMPAIGN_USAGE;
  }
  if (o->resume && o->force) {
    snprintf(err, errlen, "--resume and --force exclude each other");
    return DR_CAMPAIGN_USAGE;
  }
  int own_handlers = !dr_campaign_handlers;
  struct sigaction old_int, old_term;
  if (own_handlers) {
    sigaction(SIGINT, NULL, &old_int);
    sigaction(SIGTERM, NULL, &old_term);
    dr_campaign_sig = 0;
    dr_campaign_signals_install();
  }
  const char *path = o->out_path;
  run_state rs;
  memset(&rs, 0, sizeof rs);
  rs.c = c;
  rs.out = path;
  snprintf(rs.shard, sizeof rs.shard, "%d/%d", sk, sn);
  int rc = DR_CAMPAIGN_OK, noop = 0;
  int *todo = NULL;
  writer w;
  memset(&w, 0, sizeof w);
  double t0 = omp_get_wtime();
  if (dr_campaign_sig) {
    snprintf(err, errlen, "interrupted (%s) before the campaign started; nothing was written to %s",
             sig_name(dr_campaign_sig), path);
    rc = 128 + dr_campaign_sig;
    goto out;
  }
  rc = open_run(&rs, o, &noop, err, errlen);
  if (rc != DR_CAMPAIGN_OK) goto out;
  if (noop) {
    st.n_rows = file_distinct_rows(c, path);
    if (!o->quiet) fprintf(stderr, "droprig campaign: %s is already complete; nothing to resume\n", path);
    goto out;
  }
  w.h5_s = omp_get_wtime() - t0;
  /* trials of this shard still to run */
  int total = 0, present = 0, ntodo = 0;
  todo = malloc((size_t)(c->n_trials ? c->n_trials : 1) * sizeof *todo);
  if (todo)
    for (int i = sk; i < c->n_trials; i += sn) {
      total++;
      if (rs.row_off[i]) present++;
      else todo[ntodo++] = i;
    }
  w.c = c;
  w.rs = &rs;
  w.slots = calloc((size_t)(ntodo ? ntodo : 1), sizeof *w.slots);
  w.queue = malloc((size_t)(ntodo ? ntodo : 1) * sizeof *w.queue);
  w.has_retained = dr_schema_find(&c->schema, "retained") >= 0;
  w.show = o->progress > 0 || (o->progress < 0 && !o->quiet && isatty(STDERR_FILENO));
  w.plain = !o->quiet && !w.show && o->progress != 0;
  if (w.plain) dr_progress_start(&w.pl, stderr, total, omp_get_wtime());
  w.t_start = w.t_last = w.ckpt_last = omp_get_wtime();
  w.ckpt_every = o->checkpoint_s == 0 ? DR_CHECKPOINT_S : o->checkpoint_s;
  w.max_failed = o->has_max_failed ? o->max_failed : -1;
  w.total = total;
  w.present = present;
  if (!todo || !w.slots || !w.queue) {
    snprintf(err, errlen, "%s: out of memory for %d trials", path, ntodo);
    rc = DR_CAMPAIGN_FAIL;
    goto out;
  }
  if (w.max_failed >= 0 && rs.n_failed > w.max_failed) w.too_many_failed = 1;
  int threads = o->threads > 0 ? o->threads : omp_get_num_procs();
  st.threads = threads;
  w.nws = threads + 1; /* run_with_remote's team has a thread more */
  w.ws = calloc((size_t)w.nws, sizeof *w.ws);
  if (!w.ws) w.nws = 0; /* a new world per trial then */
  st.n_todo = ntodo;
  int abort_run = w.too_many_failed, nrun = 0;
  progress(&w, 0);
  if (remote) {
    st.n_run = run_with_remote(&w, remote, todo, ntodo, threads);
  } else {
#pragma omp parallel for schedule(dynamic) num_threads(threads) reduction(+ : nrun)
  for (int p = 0; p < ntodo; p++) {
    int stop;
#pragma omp atomic read
    stop = abort_run;
    if (stop || dr_campaign_sig) continue; /* stop handing out trials */
    run_slot(&w, todo[p], p);
    nrun++;
    if (omp_get_thread_num() == 0) { /* the master writes: one writer thread */
      drain(&w, 0);
      if (w.failed || w.too_many_failed) {
#pragma omp atomic write
        abort_run = 1;
      }
    }
  }
  st.n_run = nrun;
  }
  drain(&w, 1);
  st.n_not_ok = w.not_ok;
  st.n_rows = rs.n_distinct;
  int all = present + w.written == total;
  int sig = dr_campaign_sig;
  progress(&w, 1);
  t0 = omp_get_wtime();
  if (w.failed) {
    snprintf(err, errlen, "%s; the %d trials journalled before are safe in %s.journal: free the space or fix the "
             "fault, then run the same command with --resume", w.err, rs.n_distinct, path);
    rc = DR_CAMPAIGN_FAIL;
  } else if (all && !w.too_many_failed) {
    if (write_output(&rs, 1, omp_get_wtime() - t_start, err, errlen) != 0) {
      char inner[1024];
      snprintf(inner, sizeof inner, "%s", err);
      snprintf(err, errlen, "%s; every trial is safe in %s.journal: run the same command with --resume once "
               "the fault is fixed", inner, path);
      rc = DR_CAMPAIGN_FAIL;
    } else {
      dr_journal_close(rs.j, 1);
      rs.j = NULL;
      if ((sig = dr_campaign_sig) != 0) { /* also one that came while finishing */
        snprintf(err, errlen, "interrupted (%s) while finishing: %s is complete (%d trials); nothing to resume",
                 sig_name(sig), path, rs.n_distinct);
        rc = 128 + sig;
      }
    }
  } else {
    /* stopped early: a checkpoint of what is done, the journal kept for --resume */
    int wrc = write_output(&rs, 0, 0, err, errlen);
    char inner[1024];
    snprintf(inner, sizeof inner, "%s", wrc ? err : "");
    if (w.too_many_failed)
      snprintf(err, errlen, "%d trials failed (status != ok), more than --max-failed %d; stopped with %d of %d "
               "trials in %s%s%s", rs.n_failed, w.max_failed, rs.n_distinct, total, path, wrc ? "; " : "", inner);
    else if (wrc)
      snprintf(err, errlen, "interrupted (%s); %s; the %d finished trials are safe in %s.journal: run the same "
               "command with --resume", sig_name(sig), inner, rs.n_distinct, path);
    else
      snprintf(err, errlen,
               "interrupted (%s): %d of %d trials are in %s; run the same command with --resume to continue "
               "(the file is not finished: no summary yet)",
               sig_name(sig), rs.n_distinct, total, path);
    rc = w.too_many_failed || wrc ? DR_CAMPAIGN_FAIL : 128 + (sig ? sig : SIGINT);
  }
  w.h5_s += omp_get_wtime() - t0;
out:
  st.h5_s = w.h5_s;
  free(todo);
  free(w.slots);
  free(w.queue);
  for (int i = 0; i < w.nws; i++) dr_workspace_free(&w.ws[i]);
  free(w.ws);
  dr_journal_close(rs.j, 0);
  rs_free(&rs);
  if (own_handlers) {
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    dr_campaign_handlers = 0;
  }
  st.wall_s = omp_get_wtime() - t_start;
  if (stats) *stats = st;
  return rc;
}

/* ------------------------------------------------------------------ merge */

/* one merge input: its /trials read a block at a time, the block last read cached */
typedef struct merge_in {
  dr_h5_trials_reader *rd;
  size_t nrows;
  char *cache;            /* rows [first, first + nc) of the input, room for cap */
  size_t first, nc, cap;
} merge_in;

dr_rc dr_campaign_merge(const char *const *inputs, int n, const char *out, int force, int allow_partial,
                        int *missing, char *err, size_t errlen) {
  if (missing) *missing = 0;
  if (n < 1) {
    snprintf(err, errlen, "merge: no input files");
    return DR_CAMPAIGN_USAGE;
  }
  struct stat so;
  int out_exists = stat(out, &so) == 0;
  if (out_exists && !force) {
    snprintf(err, errlen, "%s exists; use --force to overwrite it", out);
    return DR_CAMPAIGN_USAGE;
  }
  dr_h5_meta_read first;
  if (dr_h5_read_meta(inputs[0], &first, err, errlen) != 0) return DR_CAMPAIGN_USAGE;
  dr_campaign *c = NULL;
  int rc = DR_CAMPAIGN_USAGE;
  merge_in *in = calloc((size_t)n, sizeof *in);
  dr_schema *sch = malloc(sizeof *sch);
  unsigned char *have = NULL;
  uint64_t *src = NULL;
  char *rows = NULL;
  dr_summary_cols sc;
  int have_sc = 0;
  dr_h5 *h = NULL;
  double run_time = 0;
  char tmp[4096];
  if (!in || !sch) {
    snprintf(err, errlen, "merge: out of memory");
    rc = DR_CAMPAIGN_FAIL;
    goto done;
  }
  if (dr_campaign_load_stored(inputs[0], &c, err, errlen) != 0) goto done;
  for (int i = 0; i < n; i++) {
    struct stat si;
    if (out_exists && stat(inputs[i], &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino) {
      snprintf(err, errlen, "merge: output %s is also an input", out);
      goto done;
    }
    dr_h5_meta_read m;
    if (dr_h5_read_meta(inputs[i], &m, err, errlen) != 0) goto done;
    const char *what = strcmp(m.config_yaml, first.config_yaml) ? "config_yaml (campaign file text)"
                       : m.seed != first.seed                   ? "seed"
                       : m.n_trials != first.n_trials           ? "n_trials"
                                                                : NULL;
    dr_h5_meta_read_free(&m);
    if (what) {
      snprintf(err, errlen, "merge: %s and %s are not shards of one campaign: their %s differ", inputs[0],
               inputs[i], what);
      goto done;
    }
    const char *which;
    int eq = file_same_resolved(c, inputs[i], &which, err, errlen);
    if (eq <= 0) {
      if (eq == 0)
        snprintf(err, errlen, "merge: %s and %s are not shards of one campaign: their %s differ", inputs[0],
                 inputs[i], which);
      goto done;
    }
    if (dr_h5_trials_open(inputs[i], sch, &in[i].rd, &in[i].nrows, err, errlen) != 0) goto done;
    if (!dr_schema_equal(sch, &c->schema)) {
      snprintf(err, errlen, "merge: %s: /trials columns differ from %s's campaign (another droprig version?)",
               inputs[i], inputs[0]);
      goto done;
    }
    double t;
    char e2[256];
    if (dr_h5_read_attr_f64(inputs[i], "/", "run_time_s", &t, e2, sizeof e2) == 0) run_time += t;
  }
  rc = DR_CAMPAIGN_FAIL;
  /* which trials the inputs hold, before anything is written: src[ix] = the first row of ix
     (input order, then file order: dr_rows_sort_dedupe's choice), read a block at a time */
  size_t rsz = c->schema.row_size, blk = DR_WRITE_BLOCK / rsz > 0 ? DR_WRITE_BLOCK / rsz : 1;
  size_t iblk = blk / (size_t)n > 16 ? blk / (size_t)n : 16; /* rows cached per input */
  int distinct = 0;
  if (!(have = calloc((size_t)(c->n_trials ? c->n_trials : 1), 1)) ||
      !(src = calloc((size_t)(c->n_trials ? c->n_trials : 1), sizeof *src)) || !(rows = malloc(blk * rsz))) {
    snprintf(err, errlen, "merge: out of memory");
    goto done;
  }
  for (int i = 0; i < n; i++) {
    if (!(in[i].cache = malloc(iblk * rsz))) {
      snprintf(err, errlen, "merge: out of memory");
      goto done;
    }
    in[i].cap = iblk;
    if (in[i].nrows >= UINT32_MAX) {
      snprintf(err, errlen, "merge: %s: too many rows (%zu)", inputs[i], in[i].nrows);
      goto done;
    }
    for (size_t at = 0; at < in[i].nrows; at += blk) {
      size_t m = in[i].nrows - at < blk ? in[i].nrows - at : blk;
      if (dr_h5_trials_read(in[i].rd, at, m, rows, err, errlen) != 0) goto done;
      for (size_t r = 0; r < m; r++) {
        int ix = *dr_row_i32(&c->schema, rows, r, 0);
        if (ix >= 0 && ix < c->n_trials && !src[ix]) {
          src[ix] = ((uint64_t)i << 32 | (uint64_t)(at + r)) + 1;
          distinct++;
        }
      }
    }
  }
  {
    if (missing) *missing = c->n_trials - distinct;
    if (distinct < c->n_trials && !allow_partial) {
      int first = 0;
      while (first < c->n_trials && src[first]) first++;
      snprintf(err, errlen, "merge: %d of %d trials are in none of the inputs (first missing: trial %d; a shard "
               "missing or unfinished?); nothing written. --allow-partial merges them anyway",
               c->n_trials - distinct, c->n_trials, first);
      goto done;
    }
  }
  /* built under a temporary name, renamed into place when complete */
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld", out, (long)getpid());
  dr_h5_meta meta = {dr_version(), c->config_yaml, c->seed, c->n_trials, "0/1", NULL};
  if (dr_h5_create(tmp, 1, &meta, &c->schema, &h, err, errlen) != 0) goto done;
  if (write_root_attrs(h, c, err, errlen) != 0) goto bad;
  /* the rows by index, appended a block at a time (in order: dr_h5_finish rewrites nothing),
     and the /summary columns from the same blocks */
  if (dr_summary_cols_init(&sc, &c->schema, (size_t)distinct) != 0) {
    snprintf(err, errlen, "merge: out of memory for the /summary columns");
    goto bad;
  }
  have_sc = 1;
  {
    size_t put = 0, nb = 0;
    for (int ix = 0; ix < c->n_trials; ix++) {
      if (src[ix]) {
        merge_in *mi = &in[(src[ix] - 1) >> 32];
        size_t r = (size_t)((src[ix] - 1) & 0xffffffffu);
        if (r < mi->first || r >= mi->first + mi->nc) { /* shards are sorted: each block read once */
          mi->first = r;
          mi->nc = mi->nrows - r < mi->cap ? mi->nrows - r : mi->cap;
          if (dr_h5_trials_read(mi->rd, mi->first, mi->nc, mi->cache, err, errlen) != 0) goto bad;
        }
        memcpy(rows + nb * rsz, mi->cache + (r - mi->first) * rsz, rsz);
        nb++;
      }
      if (nb && (nb == blk || ix == c->n_trials - 1)) {
        if (dr_h5_append(h, rows, nb, err, errlen) != 0) goto bad;
        dr_summary_cols_put(&sc, &c->schema, rows, put, nb);
        put += nb;
        nb = 0;
      }
    }
    DR_ASSERT(put == (size_t)distinct);
  }
  for (int i = 0; i < n; i++) {
    int *idx = NULL, nts = 0;
    if (dr_h5_list_timeseries(inputs[i], &idx, &nts, err, errlen) != 0) goto bad;
    for (int k = 0; k < nts; k++) {
      if (idx[k] < 0 || idx[k] >= c->n_trials || have[idx[k]]) continue;
      dr_h5_timeseries ts;
      if (dr_h5_read_timeseries(inputs[i], idx[k], &ts, err, errlen) != 0 ||
          dr_h5_write_timeseries(h, idx[k], ts.nsamples, ts.nchan, ts.data, (const char *const *)ts.names,
                                 (const char *const *)ts.units, err, errlen) != 0) {
        dr_h5_timeseries_free(&ts);
        free(idx);
        goto bad;
      }
      dr_h5_timeseries_free(&ts);
      have[idx[k]] = 1;
    }
    free(idx);
  }
  {
    if (dr_summary_write_input(h, &c->schema, &sc.in, c->paired, err, errlen) != 0) goto bad;
    int complete = distinct == c->n_trials;
    char mf[4096];
    size_t len = 0;
    mf[0] = '\0';
    for (int i = 0; i < n && len < sizeof mf - 2; i++)
      len += (size_t)snprintf(mf + len, sizeof mf - len, "%s%s", i ? "\n" : "", inputs[i]);
    if (dr_h5_write_attr_str(h, "/", "merged_from", mf, err, errlen) != 0 ||
        dr_h5_write_attr_f64(h, "/", "run_time_s", run_time, err, errlen) != 0 ||
        dr_h5_write_attr_int(h, "/", "complete", complete, err, errlen) != 0)
      goto bad;
  }
  {
    dr_h5 *hh = h;
    h = NULL;
    if (dr_h5_finish(hh, err, errlen) != 0) {
      unlink(tmp);
      goto done;
    }
  }
  if (dr_h5_commit(tmp, out, err, errlen) != 0) goto done;
  rc = DR_CAMPAIGN_OK;
  goto done;
bad:
  dr_h5_close(h);
  h = NULL;
  unlink(tmp); /* no half-merged file */
done:
  if (in)
    for (int i = 0; i < n; i++) {
      dr_h5_trials_close(in[i].rd);
      free(in[i].cache);
    }
  free(in);
  if (have_sc) dr_summary_cols_free(&sc);
  free(rows);
  free(src);
  free(sch);
  free(have);
  dr_campaign_free(c);
  dr_h5_meta_read_free(&first);
  return rc;
}
