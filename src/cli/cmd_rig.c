/* cmd_rig.c: `droprig rig`, the vehicle's part table and the body totals. */
#include <stdio.h>
#include <stdlib.h>

#include <droprig/model.h>

#include "cli.h"
#include "vehicle.h"

static const dr_cli_opt rig_opts[] = {
    DR_CLI_OPT_CONFIG("scenario file (rig.vehicle / rig.urdf name a vehicle; default: the built-in quad7)"),
    DR_CLI_OPT_SET,
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_rig_cmd = {
    "rig", "print the vehicle's parts, masses, CoM and inertia", NULL,
    "Prints the vehicle's parts (class, arm or leg index, shape, body, mass, centre, inertia about the\n"
    "part centre), the bodies' masses, CoMs and principal inertias, and the system's total mass, CoM\n"
    "and inertia tensor. Inertias come from the part geometry by the parallel-axis theorem, or from\n"
    "the part's given inertia (a vehicle file's inertia:, a URDF link's <inertial>). docs/vehicles.md.\n",
    rig_opts, NULL,
    "droprig rig -c config/rig/quad7.yaml --set battery.mass=0.3\n"
    "droprig rig --set rig.vehicle=config/rig/racer5.yaml\n"
    "droprig rig --set rig.urdf=config/rig/x500.urdf"};

int dr_cmd_rig(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_rig_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    int sr = dr_cli_scenario_opt(&sc, "rig", id, p.val);
    if (sr < 0) return DR_EXIT_USAGE;
    if (sr) continue;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG: return dr_cli_unexpected("rig", p.val);
    }
  }
  int prc = dr_cli_refuse_campaign_file("rig", sc.config);
  if (prc) return prc;
  dr_model *model;
  int rc = dr_cli_load_model(&sc, "rig", 0, &model);
  if (rc) return rc;
  dr_vehicle_print(model, stdout);
  free(model);
  return DR_EXIT_OK;
}
