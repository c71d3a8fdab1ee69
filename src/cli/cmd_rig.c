/* cmd_rig.c: `droprig rig`, the vehicle's part table and the body totals. */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "rig.h"
#include "vehicle.h"

/* one table drives getopt_long and the usage text */
static const struct {
  struct option opt;
  const char *arg, *doc;
} rig_options[] = {
    {{"config", required_argument, NULL, 'c'}, "FILE", "scenario file (rig.vehicle / rig.urdf name a vehicle; default: the built-in quad7)"},
    {{"set", required_argument, NULL, 's'}, "KEY=VAL", "override a key (repeatable), e.g. --set rig.vehicle=config/rig/racer5.yaml"},
    {{"help", no_argument, NULL, 'h'}, NULL, "this help"},
};
#define RIG_NOPT ((int)(sizeof rig_options / sizeof rig_options[0]))

static void rig_usage(FILE *f) {
  fprintf(f, "usage: droprig rig [-c FILE.yaml] [--set key=value ...]\n\n"
             "Prints the vehicle's parts (class, arm or leg index, shape, body, mass, centre, inertia about the\n"
             "part centre), the bodies' masses, CoMs and principal inertias, and the system's total mass, CoM\n"
             "and inertia tensor. Inertias come from the part geometry by the parallel-axis theorem, or from\n"
             "the part's given inertia (a vehicle file's inertia:, a URDF link's <inertial>). docs/vehicles.md.\n\n");
  for (int i = 0; i < RIG_NOPT; i++) {
    char left[40];
    snprintf(left, sizeof left, "-%c, --%s%s%s", rig_options[i].opt.val, rig_options[i].opt.name,
             rig_options[i].arg ? " " : "", rig_options[i].arg ? rig_options[i].arg : "");
    fprintf(f, "  %-22s %s\n", left, rig_options[i].doc);
  }
}

int dr_cmd_rig(int argc, char **argv) {
  struct option longopts[RIG_NOPT + 1];
  for (int i = 0; i < RIG_NOPT; i++) longopts[i] = rig_options[i].opt;
  longopts[RIG_NOPT] = (struct option){0, 0, 0, 0};
  dr_cli_scenario sc = {0};
  optind = 1;
  opterr = 0;
  int c;
  while ((c = getopt_long(argc, argv, ":c:s:h", longopts, NULL)) != -1) {
    switch (c) {
      case 'c': sc.config = optarg; break;
      case 's':
        if (sc.nsets >= DR_MAX_SETS) {
          fprintf(stderr, "droprig rig: too many --set options (at most %d)\n", DR_MAX_SETS);
          return DR_EXIT_USAGE;
        }
        sc.sets[sc.nsets++] = optarg;
        break;
      case 'h': rig_usage(stdout); return DR_EXIT_OK;
      case ':': fprintf(stderr, "droprig rig: option '%s' needs a value\n", argv[optind - 1]); return DR_EXIT_USAGE;
      default: fprintf(stderr, "droprig rig: unknown option '%s' (droprig rig --help)\n", argv[optind - 1]); return DR_EXIT_USAGE;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "droprig rig: unexpected argument '%s' (droprig rig --help)\n", argv[optind]);
    return DR_EXIT_USAGE;
  }
  dr_model *model;
  int rc = dr_cli_load_model(&sc, "rig", &model);
  if (rc) return rc;
  dr_vehicle_print(model, stdout);
  free(model);
  return DR_EXIT_OK;
}
