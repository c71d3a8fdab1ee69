/* main.c: `droprig COMMAND ...` dispatch, --help and --version. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <droprig/droprig.h>

#include "cli.h"

static const dr_cli_entry commands[] = {
    {"trial", dr_cmd_trial, &dr_cli_trial_cmd},
    {"rig", dr_cmd_rig, &dr_cli_rig_cmd},
    {"config", dr_cmd_config, &dr_cli_config_cmd},
    {"campaign", dr_cmd_campaign, &dr_cli_campaign_cmd},
    {"replay", dr_cmd_replay, &dr_cli_replay_cmd},
    {"merge", dr_cmd_merge, &dr_cli_merge_cmd},
    {"report", dr_cmd_report, &dr_cli_report_cmd},
    {"export", dr_cmd_export, &dr_cli_export_cmd},
    {"render", dr_cmd_render, &dr_cli_render_cmd},
    {"sensitivity", dr_cmd_sensitivity, &dr_cli_sensitivity_cmd},
    {"sweep", dr_cmd_sweep, &dr_cli_sweep_cmd},
    {"compare", dr_cmd_compare, &dr_cli_compare_cmd},
    {"bench", dr_cmd_bench, &dr_cli_bench_cmd},
    {"contrast", dr_cmd_contrast, &dr_cli_contrast_cmd},
    {"fit", dr_cmd_fit, &dr_cli_fit_cmd},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *f) {
  fprintf(f,
          "droprig %s: quadcopter drop-test simulator (Bullet) with Monte Carlo statistics\n\n"
          "usage: droprig COMMAND [options]    (droprig COMMAND --help for its options)\n\n"
          "commands:\n",
          dr_version());
  for (size_t i = 0; i < NCOMMANDS; i++) fprintf(f, "  %-11s %s\n", commands[i].name, commands[i].cmd->summary);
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
  if (!strcmp(argv[1], "--manpage")) { /* scripts/manpage.sh: the man page from the command tables */
    dr_cli_write_man(stdout, commands, (int)NCOMMANDS, dr_version());
    return fflush(stdout) == 0 ? DR_EXIT_OK : DR_EXIT_FAIL;
  }
  const char *near = NULL;
  int best = 1000;
  for (size_t i = 0; i < NCOMMANDS; i++) {
    if (!strcmp(argv[1], commands[i].name)) return commands[i].fn(argc - 1, argv + 1);
    int d = dr_edit_distance(argv[1], commands[i].name);
    if (d < best) {
      best = d;
      near = commands[i].name;
    }
  }
  if (near && best <= (int)strlen(argv[1]) / 3 + (strlen(argv[1]) >= 3))
    fprintf(stderr, "droprig: unknown command '%s'; did you mean '%s'? (droprig --help lists the commands)\n", argv[1],
            near);
  else fprintf(stderr, "droprig: unknown command '%s' (droprig --help lists the commands)\n", argv[1]);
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
