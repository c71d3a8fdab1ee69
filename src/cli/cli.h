/* cli.h: shared pieces of the droprig command line (argument helpers, exit status). */
#ifndef DR_CLI_H
#define DR_CLI_H
#include <stddef.h>

#include <droprig/errors.h>
#include <droprig/spec.h>

/* a command returns a dr_rc (src/dr_rc.h; DR_EXIT_* are its old names here) and main.c turns
 * it into the process exit status with dr_cli_exit */
#define DR_EXIT_OK DR_OK
#define DR_EXIT_FAIL DR_FAIL
#define DR_EXIT_USAGE DR_BAD_INPUT
/* the exit status of a dr_rc, the one mapping: DR_OK 0, DR_FAIL 1, DR_BAD_INPUT 2,
 * DR_INTERRUPTED 130, DR_TERMINATED 143; anything else (a stray -1) is 1 */
int dr_cli_exit(int rc);
#define DR_MAX_SETS 128

/* common scenario options: -c FILE, --set k=v (repeatable) */
typedef struct dr_cli_scenario {
  const char *config;
  const char *sets[DR_MAX_SETS];
  int nsets;
} dr_cli_scenario;

/* the file -c NAME names: NAME when it exists (or is absolute), else NAME in the installed config
 * folder (BIN/../share/droprig/config, then DR_INSTALL_DATADIR/config) when it is there */
const char *dr_cli_find_config(const char *name);
/* DR_EXIT_OK when path is not a campaign or study file; else prints what it is and what to run
 * instead (for command cmd) and returns DR_EXIT_USAGE */
int dr_cli_refuse_campaign_file(const char *cmd, const char *path);
/* loads the spec; prints the error and returns DR_EXIT_USAGE on bad input */
int dr_cli_load_spec(const dr_cli_scenario *sc, dr_spec *spec);
/* the same with dr_spec_check_runnable: a spec to run as a trial (trial, render) */
int dr_cli_load_trial_spec(const dr_cli_scenario *sc, dr_spec *spec);
int dr_cli_is_help(const char *a);
/* a whole number in [lo, hi] for option opt of command cmd; prints the error and returns -1 */
int dr_cli_parse_count(const char *cmd, const char *opt, const char *v, unsigned long long lo,
                       unsigned long long hi, unsigned long long *out);
/* a non-negative whole number (a seed, an index) for option opt of command cmd; v NULL (no value,
 * already reported) returns -1; prints the error and returns -1 when v is not one */
int dr_cli_parse_u64(const char *cmd, const char *opt, const char *v, unsigned long long *out);
struct dr_model;
/* loads the spec (runnable: as a trial, dr_cli_load_trial_spec) and builds the model (malloc'd
 * into *out); on bad input prints "droprig CMD: ..." and returns DR_EXIT_USAGE */
int dr_cli_load_model(const dr_cli_scenario *sc, const char *cmd, int runnable, struct dr_model **out);

/* ---- one options table per command (cli_opts.c): the parser (getopt_long), the usage lines,
 * `--help` and the man page (cli_man.c) are all made from it, so none can leave an option out */
typedef struct dr_cli_opt {
  int id;           /* what dr_cli_next returns for it (a letter, or a DR_O_* value >= 256) */
  char shrt;        /* its short form -X, or 0 */
  const char *lng;  /* its long form without "--" */
  const char *arg;  /* the value's name ("N", "FILE.yaml"), NULL for a flag */
  const char *help; /* what it does; '\n' starts a continuation line */
  int flags;        /* DR_OPT_* */
} dr_cli_opt;
#define DR_OPT_MANY 1   /* repeatable: "[--set KEY=VAL ...]" in the usage line */
#define DR_OPT_INARGS 2 /* written in the command's args (required, or part of an alternative) */
#define DR_OPT_LONG 4   /* the usage line shows the long form even though there is a short one */

typedef struct dr_cli_cmd {
  const char *name;     /* droprig NAME */
  const char *summary;  /* one line: `droprig --help` and the man page */
  const char *args;     /* positional arguments and DR_OPT_INARGS options, as the usage shows them */
  const char *about;    /* what it does (paragraphs) */
  const dr_cli_opt *opts; /* ends with an all-zero row; -h/--help is added */
  const char *after;    /* after the options: output, exit status */
  const char *examples; /* one command line per line; "# ..." lines say what the next one does */
} dr_cli_cmd;

/* option rows of dr_cli_scenario (-c/--config, -s/--set) */
enum { DR_O_CONFIG = 'c', DR_O_SET = 's' };
#define DR_CLI_OPT_CONFIG_F(help, flags) {DR_O_CONFIG, 'c', "config", "FILE", help, flags}
#define DR_CLI_OPT_CONFIG(help) DR_CLI_OPT_CONFIG_F(help, 0)
#define DR_CLI_OPT_SET {DR_O_SET, 's', "set", "KEY=VAL", "override a key (repeatable); `droprig config --keys` lists them", DR_OPT_MANY | DR_OPT_LONG}

enum { DR_CLI_END = -1, DR_CLI_ARG = -2, DR_CLI_HELP = -3, DR_CLI_BAD = -4 };
typedef struct dr_cli_parser {
  const dr_cli_cmd *cmd;
  int argc;
  char **argv;
  const char *val; /* the option's value, or the positional argument (DR_CLI_ARG) */
  int started, rest; /* internal */
} dr_cli_parser;
void dr_cli_parser_init(dr_cli_parser *p, const dr_cli_cmd *cmd, int argc, char **argv);
/* the next option's id (value in p->val), DR_CLI_ARG (a positional in p->val), DR_CLI_END, DR_CLI_HELP
 * (the help is printed: return DR_EXIT_OK) or DR_CLI_BAD (the message is printed, with the nearest option
 * name when one is close: return DR_EXIT_USAGE) */
int dr_cli_next(dr_cli_parser *p);
/* `droprig NAME --help`: usage lines, about, options, after, examples */
void dr_cli_help(const dr_cli_cmd *cmd, FILE *f);
/* the usage lines only ("usage: droprig NAME ..."), wrapped */
void dr_cli_usage(const dr_cli_cmd *cmd, FILE *f);
/* applies an option of dr_cli_scenario: 1 when id was one (-c/--set), 0 when not, -1 on error */
int dr_cli_scenario_opt(dr_cli_scenario *sc, const char *cmd, int id, const char *val);
/* "unexpected argument" for a positional a command does not take; returns DR_EXIT_USAGE */
int dr_cli_unexpected(const char *cmd, const char *arg);

/* the command tables (each in its cmd_*.c), for main.c and the man page */
extern const dr_cli_cmd dr_cli_trial_cmd, dr_cli_rig_cmd, dr_cli_config_cmd, dr_cli_campaign_cmd,
    dr_cli_replay_cmd, dr_cli_merge_cmd, dr_cli_report_cmd, dr_cli_render_cmd, dr_cli_bench_cmd,
    dr_cli_sensitivity_cmd, dr_cli_sweep_cmd, dr_cli_compare_cmd, dr_cli_contrast_cmd,
    dr_cli_export_cmd, dr_cli_fit_cmd;
/* cli_man.c: the droprig(1) page in troff from the command tables (ncmds entries) */
typedef struct dr_cli_entry {
  const char *name;
  int (*fn)(int, char **);
  const dr_cli_cmd *cmd; /* its options table: the parser, usage, --help and the man page */
} dr_cli_entry;
void dr_cli_write_man(FILE *f, const dr_cli_entry *cmds, int ncmds, const char *version);
/* writes text to path atomically (temp file + rename); DR_OK, or DR_FAIL with err */
dr_rc dr_cli_write_atomic(const char *path, const char *data, size_t n, char *err, size_t errlen);

/* what a trial writes: --json to stdout (else the summary), -o FILE.json, --series, --impact */
typedef struct dr_cli_trial_out {
  int json;
  const char *out, *series, *impact;
  int nan_ok; /* a trial with status nan or error is not a failure (replay reproduces it) */
} dr_cli_trial_out;
struct dr_result;
/* runs model (seed, index) with the recorders o asks for, prints its summary or JSON (with
 * extra_json members, may be NULL) and writes o's files; res (may be NULL) receives the result.
 * DR_EXIT_OK, or DR_EXIT_FAIL (a blow-up, a write error; said on stderr as "droprig CMD: ...") */
int dr_cli_trial_run_print(const char *cmd, const struct dr_model *model, unsigned long long seed,
                           unsigned long long index, const dr_cli_trial_out *o, const char *extra_json,
                           struct dr_result *res);

int dr_cmd_trial(int argc, char **argv);
int dr_cmd_rig(int argc, char **argv);
int dr_cmd_config(int argc, char **argv);
int dr_cmd_campaign(int argc, char **argv);
int dr_cmd_replay(int argc, char **argv);
int dr_cmd_merge(int argc, char **argv);
int dr_cmd_report(int argc, char **argv);
int dr_cmd_render(int argc, char **argv);
int dr_cmd_bench(int argc, char **argv);
/* cmd_study.c */
int dr_cmd_sensitivity(int argc, char **argv);
int dr_cmd_compare(int argc, char **argv);
int dr_cmd_sweep(int argc, char **argv);
/* 1 if path has campaign:, dispersions: or design: keys (a campaign or study file) */
int dr_cli_is_campaign_file(const char *path);
/* `droprig config -c CAMPAIGN.yaml`: validates and prints its resolved keys and dispersions */
int dr_cmd_config_campaign(const dr_cli_scenario *sc);
int dr_cmd_contrast(int argc, char **argv);
int dr_cmd_fit(int argc, char **argv); /* cmd_fit.c */
int dr_cmd_export(int argc, char **argv); /* cmd_export.c */

#endif
