/* main.c: `droprig COMMAND ...` dispatch, --help and --version. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "droprig.h"

int dr_cmd_export(int argc, char **argv); /* cmd_export.c */

typedef struct {
  const char *name;
  int (*fn)(int, char **);
  const char *summary;
} dr_command;

static const dr_command commands[] = {
    {"trial", dr_cmd_trial, "run one drop and print a summary or JSON"},
    {"rig", dr_cmd_rig, "print the rig's parts, masses, CoM and inertia"},
    {"config", dr_cmd_config, "print the resolved configuration or the list of keys"},
    {"campaign", dr_cmd_campaign, "run a Monte Carlo campaign into an HDF5 file"},
    {"replay", dr_cmd_replay, "re-run one trial of a campaign file"},
    {"merge", dr_cmd_merge, "merge campaign shards into one file"},
    {"report", dr_cmd_report, "turn a campaign file into an impact-load report"},
    {"export", dr_cmd_export, "write a campaign file's trial table as CSV"},
    {"render", dr_cmd_render, "render a trial headless (EGL) to PNG frames"},
    {"sensitivity", dr_cmd_sensitivity, "PRCC and Sobol indices of a campaign's outcomes"},
    {"sweep", dr_cmd_sweep, "a design study: a campaign per point of a design grid"},
    {"compare", dr_cmd_compare, "two campaigns side by side (rates, load shifts, matched trials)"},
    {"bench", dr_cmd_bench, "measure stepping cost, thread scaling and logging share"},
    {"contrast", dr_cmd_contrast, "the paper's reduced model beside the full one (two campaign files)"},
    {"fit", dr_cmd_fit, "calibrate contact and gear keys to a measured drop (force plate, accelerometer)"},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *f) {
  fprintf(f,
          "droprig %s: quadcopter drop-test simulator (Bullet) with Monte Carlo statistics\n\n"
          "usage: droprig COMMAND [options]    (droprig COMMAND --help for its options)\n\n"
          "commands:\n",
          dr_version());
  for (size_t i = 0; i < NCOMMANDS; i++) fprintf(f, "  %-11s %s\n", commands[i].name, commands[i].summary);
  fprintf(f,
          "\noptions:\n  -h, --help     this help\n  -V, --version  print the version\n\n"
          "Units are SI; angles in degrees at the interface. World ENU (z up), body FLU.\n"
          "Exit status: 0 ok, 1 failure while running, 2 bad input (config, options, files).\n");
}

/* `--name=value` as `--name value` for every option of every command, so each command
 * parses one form: argv entries after the command that start with "--" and hold a '='
 * are split at the first '=' (`--set=k=v` -> `--set` `k=v`); nothing after a bare "--".
 * Returns one malloc'd block: the new argv, then the copied option names. */
static char **split_eq_options(int argc, char **argv, int *argc_out) {
  size_t text = 0;
  for (int i = 0; i < argc; i++) text += strlen(argv[i]) + 1;
  char **v = malloc((size_t)(2 * argc + 1) * sizeof *v + text);
  if (!v) return NULL;
  char *names = (char *)(v + 2 * argc + 1);
  int n = 0, done = 0;
  for (int i = 0; i < argc; i++) {
    const char *a = argv[i];
    const char *eq = i >= 2 && !done && a[0] == '-' && a[1] == '-' && a[2] && a[2] != '=' ? strchr(a, '=') : NULL;
    if (i >= 2 && !strcmp(a, "--")) done = 1;
    if (!eq) {
      v[n++] = argv[i];
      continue;
    }
    size_t k = (size_t)(eq - a);
    memcpy(names, a, k);
    names[k] = '\0';
    v[n++] = names;
    v[n++] = (char *)(eq + 1);
    names += k + 1;
  }
  v[n] = NULL;
  *argc_out = n;
  return v;
}

static int run(int argc, char **argv) {
  if (argc < 2) {
    usage(stderr);
    return DR_EXIT_USAGE;
  }
  if (dr_cli_is_help(argv[1]) || !strcmp(argv[1], "help")) {
    usage(stdout);
    return DR_EXIT_OK;
  }
  if (!strcmp(argv[1], "-V") || !strcmp(argv[1], "--version")) {
    printf("droprig %s\n", dr_version());
    return DR_EXIT_OK;
  }
  for (size_t i = 0; i < NCOMMANDS; i++)
    if (!strcmp(argv[1], commands[i].name)) return commands[i].fn(argc - 1, argv + 1);
  fprintf(stderr, "droprig: unknown command '%s' (droprig --help lists the commands)\n", argv[1]);
  return DR_EXIT_USAGE;
}

int main(int argc, char **argv) {
  if (argc <= 2) return dr_cli_exit(run(argc, argv));
  int n;
  char **v = split_eq_options(argc, argv, &n);
  if (!v) {
    fprintf(stderr, "droprig: out of memory\n");
    return dr_cli_exit(DR_FAIL);
  }
  int rc = run(n, v);
  free(v);
  return dr_cli_exit(rc);
}
