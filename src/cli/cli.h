/* cli.h: shared pieces of the droprig command line (argument helpers, exit status). */
#ifndef DR_CLI_H
#define DR_CLI_H
#include <stddef.h>

#include "dr_rc.h"
#include "spec.h"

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

/* consumes argv[*i] (and its value) if it is -c/--config/--set; returns 1 if consumed,
 * 0 if not, -1 on error (message printed) */
int dr_cli_scenario_arg(dr_cli_scenario *sc, int argc, char **argv, int *i);
/* loads the spec; prints the error and returns DR_EXIT_USAGE on bad input */
int dr_cli_load_spec(const dr_cli_scenario *sc, dr_spec *spec);
int dr_cli_is_help(const char *a);
/* a whole number in [lo, hi] for option opt of command cmd; prints the error and returns -1 */
int dr_cli_parse_count(const char *cmd, const char *opt, const char *v, unsigned long long lo,
                       unsigned long long hi, unsigned long long *out);
/* a non-negative whole number (a seed, an index) for option opt of command cmd; v NULL (no value,
 * already reported) returns -1; prints the error and returns -1 when v is not one */
int dr_cli_parse_u64(const char *cmd, const char *opt, const char *v, unsigned long long *out);
struct dr_model;
/* loads the spec and builds the model (malloc'd into *out); on bad input prints
 * "droprig CMD: ..." and returns DR_EXIT_USAGE */
int dr_cli_load_model(const dr_cli_scenario *sc, const char *cmd, struct dr_model **out);
/* value of an option that takes one: argv[++*i], or an error message */
const char *dr_cli_value(int argc, char **argv, int *i);
/* writes text to path atomically (temp file + rename); DR_OK, or DR_FAIL with err */
dr_rc dr_cli_write_atomic(const char *path, const char *data, size_t n, char *err, size_t errlen);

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

#endif
