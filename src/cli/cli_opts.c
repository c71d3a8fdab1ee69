/* cli_opts.c: one options table per command (dr_cli_cmd, cli.h): the getopt_long parser, the
 * usage lines and `--help`, all made from the table. */
#define _GNU_SOURCE /* getopt_long */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dr_assert.h"

#define MAX_OPTS 48
#define USAGE_WIDTH 100
#define NAME_COL 22 /* option help starts in this column (readme_cli reads the names before it) */

static int nopts(const dr_cli_cmd *c) {
  int n = 0;
  while (c->opts && c->opts[n].lng) n++;
  return n;
}

static const dr_cli_opt help_opt = {'h', 'h', "help", NULL, "this help", DR_OPT_LONG};

void dr_cli_parser_init(dr_cli_parser *p, const dr_cli_cmd *cmd, int argc, char **argv) {
  memset(p, 0, sizeof *p);
  p->cmd = cmd;
  p->argc = argc;
  p->argv = argv;
}

/* the option whose long name is nearest to name (without dashes), within a third of its length */
static const dr_cli_opt *nearest(const dr_cli_cmd *c, const char *name) {
  const dr_cli_opt *best = NULL;
  int bd = 1000, n = nopts(c);
  for (int i = 0; i <= n; i++) {
    const dr_cli_opt *o = i < n ? &c->opts[i] : &help_opt;
    int d = dr_edit_distance(name, o->lng);
    if (d < bd) {
      bd = d;
      best = o;
    }
  }
  int lim = (int)strlen(name) / 3;
  return bd <= (lim < 1 ? 1 : lim) ? best : NULL;
}

static void unknown(const dr_cli_cmd *c, const char *arg) {
  const char *name = arg;
  while (*name == '-') name++;
  /* a prefix of several options (getopt_long takes an unambiguous prefix) */
  char list[512] = "";
  int nprefix = 0, n = nopts(c);
  size_t len = strlen(name);
  for (int i = 0; arg[1] == '-' && len && i < n; i++)
    if (!strncmp(c->opts[i].lng, name, len)) {
      size_t l = strlen(list);
      snprintf(list + l, sizeof list - l, "%s--%s", nprefix ? ", " : "", c->opts[i].lng);
      nprefix++;
    }
  if (nprefix > 1) {
    fprintf(stderr, "droprig %s: option '%s' is ambiguous: %s (droprig %s --help)\n", c->name, arg, list, c->name);
    return;
  }
  const dr_cli_opt *o = arg[1] == '-' ? nearest(c, name) : NULL;
  if (o) fprintf(stderr, "droprig %s: unknown option '%s'; did you mean '--%s'? (droprig %s --help)\n", c->name, arg, o->lng, c->name);
  else fprintf(stderr, "droprig %s: unknown option '%s' (droprig %s --help)\n", c->name, arg, c->name);
}

int dr_cli_next(dr_cli_parser *p) {
  const dr_cli_cmd *c = p->cmd;
  int n = nopts(c);
  DR_ASSERT(n < MAX_OPTS);
  struct option lo[MAX_OPTS + 2];
  char so[3 * MAX_OPTS + 8];
  size_t k = 0;
  so[k++] = '-'; /* positionals in order, as value 1 */
  so[k++] = ':'; /* a missing value as ':' */
  for (int i = 0; i <= n; i++) {
    const dr_cli_opt *o = i < n ? &c->opts[i] : &help_opt;
    lo[i] = (struct option){o->lng, o->arg ? required_argument : no_argument, NULL, o->id};
    if (o->shrt) {
      so[k++] = o->shrt;
      if (o->arg) so[k++] = ':';
    }
  }
  lo[n + 1] = (struct option){NULL, 0, NULL, 0};
  so[k] = '\0';
  if (!p->started) {
    optind = 0; /* glibc: a full re-initialisation */
    opterr = 0;
    p->started = 1;
  }
  if (p->rest) { /* after "--": the rest are positionals */
    if (optind >= p->argc) return DR_CLI_END;
    p->val = p->argv[optind++];
    return DR_CLI_ARG;
  }
  optopt = 0;
  int r = getopt_long(p->argc, p->argv, so, lo, NULL);
  p->val = optarg;
  if (r == -1) {
    if (optind < p->argc) { /* stopped at "--" */
      p->rest = 1;
      p->val = p->argv[optind++];
      return DR_CLI_ARG;
    }
    return DR_CLI_END;
  }
  if (r == 1) return DR_CLI_ARG;
  /* the argument at fault: the long option as typed, else the short letter (getopt_long sets optopt
     to a long option's id, or 0 for an unknown one) */
  const char *at = optind > 0 && optind <= p->argc ? p->argv[optind - 1] : "";
  char s[3] = {'-', (char)optopt, 0};
  if (!(at[0] == '-' && at[1] == '-') && optopt > 0 && optopt < 128) at = s;
  if (r == ':') {
    fprintf(stderr, "droprig %s: option '%s' needs a value (droprig %s --help)\n", c->name, at, c->name);
    return DR_CLI_BAD;
  }
  if (r == '?') {
    unknown(c, at);
    return DR_CLI_BAD;
  }
  if (r == 'h') {
    dr_cli_help(c, stdout);
    return DR_CLI_HELP;
  }
  for (int i = 0; i < n; i++) /* a short letter: the row's id */
    if (c->opts[i].shrt && c->opts[i].shrt == r) return c->opts[i].id;
  return r;
}

int dr_cli_unexpected(const char *cmd, const char *arg) {
  fprintf(stderr, "droprig %s: unexpected argument '%s' (droprig %s --help)\n", cmd, arg, cmd);
  return DR_EXIT_USAGE;
}

int dr_cli_scenario_opt(dr_cli_scenario *sc, const char *cmd, int id, const char *val) {
  if (id == DR_O_CONFIG) {
    sc->config = dr_cli_find_config(val);
    return 1;
  }
  if (id != DR_O_SET) return 0;
  if (sc->nsets >= DR_MAX_SETS) {
    fprintf(stderr, "droprig %s: too many --set options (at most %d)\n", cmd, DR_MAX_SETS);
    return -1;
  }
  sc->sets[sc->nsets++] = val;
  return 1;
}

/* ---- usage and help */

/* "-c FILE" or "--set KEY=VAL ..." as the usage line shows it */
static void opt_usage(const dr_cli_opt *o, char *buf, size_t len) {
  if (o->shrt && !(o->flags & DR_OPT_LONG)) snprintf(buf, len, "[-%c%s%s%s]", o->shrt, o->arg ? " " : "", o->arg ? o->arg : "",
                                                     o->flags & DR_OPT_MANY ? " ..." : "");
  else snprintf(buf, len, "[--%s%s%s%s]", o->lng, o->arg ? " " : "", o->arg ? o->arg : "",
                o->flags & DR_OPT_MANY ? " ..." : "");
}

/* words of s appended with wrapping: a word never splits inside brackets or parentheses */
static void put_words(FILE *f, const char *s, int *col, int indent) {
  while (*s) {
    while (*s == ' ') s++;
    if (!*s) break;
    const char *e = s;
    int depth = 0;
    while (*e && (depth > 0 || *e != ' ')) {
      if (*e == '[' || *e == '(') depth++;
      else if ((*e == ']' || *e == ')') && depth > 0) depth--;
      e++;
    }
    int w = (int)(e - s);
    if (*col + 1 + w > USAGE_WIDTH && *col > indent) {
      fprintf(f, "\n%*s", indent, "");
      *col = indent;
    } else {
      fputc(' ', f);
      (*col)++;
    }
    fwrite(s, 1, (size_t)w, f);
    *col += w;
    s = e;
  }
}

void dr_cli_usage(const dr_cli_cmd *c, FILE *f) {
  int col = fprintf(f, "usage: droprig %s", c->name), indent = col + 1;
  if (c->args) put_words(f, c->args, &col, indent);
  for (int i = 0, n = nopts(c); i < n; i++) {
    if (c->opts[i].flags & DR_OPT_INARGS) continue;
    char b[160];
    opt_usage(&c->opts[i], b, sizeof b);
    put_words(f, b, &col, indent);
  }
  fputc('\n', f);
}

static void opt_names(const dr_cli_opt *o, char *buf, size_t len) {
  if (o->shrt) snprintf(buf, len, "-%c, --%s%s%s", o->shrt, o->lng, o->arg ? " " : "", o->arg ? o->arg : "");
  else snprintf(buf, len, "--%s%s%s", o->lng, o->arg ? " " : "", o->arg ? o->arg : "");
}

/* text with every line indented by `indent` spaces after the first */
static void put_indented(FILE *f, const char *text, int indent) {
  for (const char *p = text; *p; p++) {
    fputc(*p, f);
    if (*p == '\n' && p[1]) fprintf(f, "%*s", indent, "");
  }
  fputc('\n', f);
}

void dr_cli_help(const dr_cli_cmd *c, FILE *f) {
  dr_cli_usage(c, f);
  if (c->about) fprintf(f, "\n%s", c->about);
  fprintf(f, "\noptions:\n");
  for (int i = 0, n = nopts(c); i <= n; i++) {
    const dr_cli_opt *o = i < n ? &c->opts[i] : &help_opt;
    char b[160];
    opt_names(o, b, sizeof b);
    int w = fprintf(f, "  %s", b);
    if (w > NAME_COL - 2) fprintf(f, "\n%*s", NAME_COL, "");
    else fprintf(f, "%*s", NAME_COL - w, "");
    put_indented(f, o->help, NAME_COL);
  }
  if (c->after) fprintf(f, "\n%s", c->after);
  if (c->examples) {
    fprintf(f, "\nexamples:\n");
    for (const char *p = c->examples; *p;) {
      const char *e = strchr(p, '\n');
      size_t l = e ? (size_t)(e - p) : strlen(p);
      fprintf(f, "  %.*s\n", (int)l, p);
      p += l + (e ? 1 : 0);
    }
  }
}
