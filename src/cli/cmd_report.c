/* cmd_report.c: `droprig report OUT.h5 -o DIR [--format html,md] [--force]`. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "report.h"

static void report_usage(FILE *f) {
  fprintf(f,
          "usage: droprig report CAMPAIGN.h5 -o DIR [--format html,md] [--force]\n\n"
          "Turns a campaign file into DIR/report.html, DIR/report.md, PNG figures and\n"
          "DIR/trials.csv (every scalar /trials column, arrays as name_0, name_1, ...).\n\n"
          "options:\n"
          "  -o, --out DIR      output folder (created when absent)\n"
          "  --format LIST      html, md or html,md (default); CSV and PNGs are always written\n"
          "  --force            overwrite a report already in DIR\n"
          "  --data DIR         folder with paper/table3.csv (default: $DROPRIG_DATA_DIR, else\n"
          "                     data/ next to the executable's build tree or the source tree)\n"
          "  -q, --quiet        do not list the written files\n"
          "  -h, --help         this help\n\n"
          "Exit status: 0 ok, 1 write failure, 2 bad input (not a campaign file, bad\n"
          "options, DIR already holds a report without --force).\n");
}

int dr_cmd_report(int argc, char **argv) {
  dr_report_opts o = dr_default_report_opts();
  o.exe_path = argc > 0 ? argv[0] : NULL;
  o.log = stdout;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (dr_cli_is_help(a)) {
      report_usage(stdout);
      return DR_EXIT_OK;
    } else if (!strcmp(a, "-o") || !strcmp(a, "--out")) {
      if (!(o.out_dir = dr_cli_value(argc, argv, &i))) return DR_EXIT_USAGE;
    } else if (!strcmp(a, "--format")) {
      const char *v = dr_cli_value(argc, argv, &i);
      if (!v) return DR_EXIT_USAGE;
      if (dr_report_parse_formats(v, &o.formats) != 0) {
        fprintf(stderr, "droprig report: --format '%s': use html, md or html,md\n", v);
        return DR_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--data")) {
      if (!(o.data_dir = dr_cli_value(argc, argv, &i))) return DR_EXIT_USAGE;
    } else if (!strcmp(a, "--force")) {
      o.force = 1;
    } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
      o.log = NULL;
    } else if (a[0] == '-' && a[1]) {
      fprintf(stderr, "droprig report: unknown option '%s' (droprig report --help)\n", a);
      return DR_EXIT_USAGE;
    } else if (!o.input) {
      o.input = a;
    } else {
      fprintf(stderr, "droprig report: more than one campaign file ('%s', '%s')\n", o.input, a);
      return DR_EXIT_USAGE;
    }
  }
  if (!o.input || !o.out_dir) {
    report_usage(stderr);
    return DR_EXIT_USAGE;
  }
  char err[2048] = "";
  int rc = dr_report_write(&o, err, sizeof err);
  if (rc != DR_REPORT_OK) {
    fprintf(stderr, "droprig report: %s\n", err[0] ? err : "failed");
    return rc == DR_REPORT_BAD_INPUT ? DR_EXIT_USAGE : DR_EXIT_FAIL;
  }
  return DR_EXIT_OK;
}
