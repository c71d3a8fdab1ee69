/* cmd_export.c: `droprig export CAMPAIGN.h5 -o trials.csv [--force]`: /trials as CSV
 * (`#` lines with the units, then names, then one line per trial) for tools that do not read
 * HDF5. Written to a temporary name beside the target and renamed into place: an existing
 * file is never half-overwritten, and without --force never touched. `-o -` writes to
 * standard output. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "fsutil.h"
#include "report.h"

enum { O_FORCE = 256 };

static const dr_cli_opt export_opts[] = {
    {'o', 'o', "out", "FILE.csv", "the CSV file (written to FILE.tmp, then renamed); - for standard output", DR_OPT_INARGS},
    {O_FORCE, 0, "force", NULL, "replace FILE when it exists", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_export_cmd = {
    "export", "write a campaign file's trial table as CSV", "CAMPAIGN.h5 -o FILE.csv|-",
    "Writes the /trials table of a campaign file as CSV: two comment lines starting with\n"
    "'#' (the file; \"# units:\" and the unit of every column in column order, \"-\" for\n"
    "none), the column names, then one line per trial. Code columns (status, device,\n"
    "cfg_controller_mode, first_contact_part, orientation_at_impact) are written as their\n"
    "names, array members as their scalar columns (com_x, inertia_xx, ...); after\n"
    "tipped_over comes tip_outcome (upright, tipped, undetermined: did not rest). Floats\n"
    "are printed in the shortest form that reads back to the same double.\n"
    "pandas: pd.read_csv(\"FILE.csv\", comment=\"#\") (numeric columns as numbers).\n",
    export_opts,
    "Exit status: 0 ok, 1 write failure, 2 bad input (not a campaign file, bad options,\n"
    "FILE exists without --force).\n",
    "droprig export out.h5 -o trials.csv\n"
    "# to standard output, for a pipe\n"
    "droprig export out.h5 -o - | head"};

int dr_cmd_export(int argc, char **argv) {
  const char *in = NULL, *out = NULL;
  int force = 0;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_export_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (in) {
          fprintf(stderr, "droprig export: more than one campaign file ('%s', '%s')\n", in, p.val);
          return DR_EXIT_USAGE;
        }
        in = p.val;
        break;
      case 'o': out = p.val; break;
      case O_FORCE: force = 1; break;
    }
  }
  if (!in || !out) {
    dr_cli_usage(&dr_cli_export_cmd, stderr);
    return DR_EXIT_USAGE;
  }
  char tmp[4096], err[2048] = "";
  size_t lines = 0;
  if (!strcmp(out, "-")) {
    int src = dr_export_csv_stream(in, stdout, &lines, err, sizeof err);
    if (src != DR_REPORT_OK) {
      fprintf(stderr, "droprig export: %s\n", err[0] ? err : "failed");
      return src;
    }
    fprintf(stderr, "droprig export: %s: %zu trials -> standard output\n", in, lines);
    return DR_EXIT_OK;
  }
  if (dr_output_check(out, 0, err, sizeof err) != DR_OK) { /* "", a device, a FIFO: even with --force */
    fprintf(stderr, "droprig export: %s\n", err);
    return DR_EXIT_USAGE;
  }
  struct stat st;
  if (stat(out, &st) == 0 && (S_ISDIR(st.st_mode) || !force)) {
    fprintf(stderr, "droprig export: %s %s\n", out,
            S_ISDIR(st.st_mode) ? "is a folder" : "exists; use --force to replace it");
    return DR_EXIT_USAGE;
  }
  if (snprintf(tmp, sizeof tmp, "%s.tmp", out) >= (int)sizeof tmp) {
    fprintf(stderr, "droprig export: %s: path too long\n", out);
    return DR_EXIT_USAGE;
  }
  int rc = dr_export_csv(in, tmp, &lines, err, sizeof err);
  if (rc != DR_REPORT_OK) {
    remove(tmp);
    fprintf(stderr, "droprig export: %s\n", err[0] ? err : "failed");
    return rc;
  }
  if (rename(tmp, out) != 0) {
    fprintf(stderr, "droprig export: %s: cannot rename into place: %s\n", out, strerror(errno));
    remove(tmp);
    return DR_EXIT_FAIL;
  }
  fprintf(stderr, "droprig export: %s: %zu trials -> %s\n", in, lines, out);
  return DR_EXIT_OK;
}
