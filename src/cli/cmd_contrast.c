/* cmd_contrast.c: `droprig contrast A.h5 B.h5 [-o FILE.md] [--force]`: the paper's reduced
 * model beside the full one (analysis/report_reduced.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "report.h"
#include "report_reduced.h"

enum { O_FORCE = 256 };

static const dr_cli_opt contrast_opts[] = {
    {'o', 'o', "output", "FILE.md", "write the section to FILE instead of standard output (refused if FILE exists)", 0},
    {O_FORCE, 0, "force", NULL, "overwrite FILE", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_contrast_cmd = {
    "contrast", "the paper's reduced model beside the full one (two campaign files)", "A.h5 B.h5",
    "Two campaigns of the same setup, one run with model: full and one with model: paper_reduced\n"
    "(either order; e.g. config/paper-table3.yaml and config/paper-table3-reduced.yaml). Prints a\n"
    "Markdown section: retention, max tilt, tilt at impact and settling time per model and device\n"
    "group, and the term that makes them differ (m_s g y_s, the moment of the battery's weight\n"
    "about the hub, which free fall does not have).\n",
    contrast_opts, NULL,
    "droprig campaign -c config/paper-table3.yaml -o full.h5\n"
    "droprig campaign -c config/paper-table3-reduced.yaml -o reduced.h5\n"
    "droprig contrast full.h5 reduced.h5 -o contrast.md"};

int dr_cmd_contrast(int argc, char **argv) {
  const char *files[2] = {NULL, NULL}, *out = NULL;
  int nfiles = 0, force = 0;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_contrast_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (nfiles == 2) {
          fprintf(stderr, "droprig contrast: one full and one reduced campaign file, not '%s' as well\n", p.val);
          return DR_EXIT_USAGE;
        }
        files[nfiles++] = p.val;
        break;
      case 'o': out = p.val; break;
      case O_FORCE: force = 1; break;
    }
  }
  if (nfiles != 2) {
    dr_cli_usage(&dr_cli_contrast_cmd, stderr);
    return DR_EXIT_USAGE;
  }
  struct stat st;
  if (out && !force && stat(out, &st) == 0) {
    fprintf(stderr, "droprig contrast: %s: exists; use --force to overwrite it\n", out);
    return DR_EXIT_USAGE;
  }
  char *text = NULL;
  size_t n = 0;
  FILE *mem = open_memstream(&text, &n);
  if (!mem) {
    fprintf(stderr, "droprig contrast: out of memory\n");
    return DR_EXIT_FAIL;
  }
  char err[2048] = "";
  int rc = dr_report_contrast_files(files[0], files[1], mem, err, sizeof err);
  fclose(mem);
  if (rc == DR_REPORT_OK) {
    if (out) {
      if (dr_cli_write_atomic(out, text, n, err, sizeof err) != 0) rc = DR_REPORT_FAIL;
    } else if (fwrite(text, 1, n, stdout) != n) {
      snprintf(err, sizeof err, "write failed");
      rc = DR_REPORT_FAIL;
    }
  }
  free(text);
  if (rc != DR_REPORT_OK) fprintf(stderr, "droprig contrast: %s\n", err);
  return rc;
}
