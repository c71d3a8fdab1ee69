/* cmd_report.c: `droprig report OUT.h5 -o DIR [--format html,md] [--force] [--no-render]`;
 * the filmstrips of section 8 are rendered here (render_trial.c), called back by the report. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "render_trial.h"
#include "report.h"

#define FILM_W 320   /* px per filmstrip tile */
#define FILM_H 240
#define FILM_FPS 10.0

typedef struct film_ctx {
  int no_renderer;   /* the renderer could not be opened once: not tried again */
  char why[1536];    /* its reason */
  char warned[1536]; /* the last warning printed (the same one is not repeated) */
} film_ctx;

/* dr_report_filmstrip_fn: trial `index` of the campaign file, filmstrip only (no frame files) */
static int render_film(void *user, const char *input, int index, const char *label, const char *png_path, char *err,
                       size_t errlen) {
  film_ctx *fc = user;
  if (fc->no_renderer) {
    snprintf(err, errlen, "%s", fc->why);
    return -1;
  }
  dr_render_trial_opts ro = {.width = FILM_W, .height = FILM_H, .fps = FILM_FPS, .filmstrip = png_path,
                             .label = label};
  dr_render_trial_info info;
  char e[1400];
  int rc = dr_render_campaign_trial(input, index, &ro, &info, NULL, e, sizeof e);
  const char *pfx = "cannot open the headless renderer: ";
  if (rc == DR_EXIT_OK && info.truncated)
    snprintf(err, errlen, "the run needs more than %d frames at %g fps", info.nframes, FILM_FPS);
  else if (rc == DR_EXIT_OK) return 0;
  else if (info.no_renderer) {
    const char *m = strncmp(e, pfx, strlen(pfx)) ? e : e + strlen(pfx);
    snprintf(fc->why, sizeof fc->why, "the headless EGL renderer could not be opened (%s)", m);
    fc->no_renderer = 1;
    snprintf(err, errlen, "%s", fc->why);
  } else if (rc == DR_EXIT_USAGE) snprintf(err, errlen, "the trial cannot be re-run from this file (%s)", e);
  else snprintf(err, errlen, "rendering failed (%s)", e);
  if (strcmp(fc->warned, err)) {
    fprintf(stderr, "droprig report: warning: filmstrip of trial %d not rendered: %s\n", index, err);
    snprintf(fc->warned, sizeof fc->warned, "%s", err);
  }
  return -1;
}

static void report_usage(FILE *f) {
  fprintf(f,
          "usage: droprig report CAMPAIGN.h5 -o DIR [--format html,md] [--force] [--no-render]\n\n"
          "Turns a campaign file into DIR/report.html, DIR/report.md, PNG figures and\n"
          "DIR/trials.csv (every scalar /trials column, arrays as name_0, name_1, ...).\n"
          "Section 8 shows the filmstrips DIR/filmstrip_off.png and DIR/filmstrip_on.png: one\n"
          "device-off and one device-on trial re-run from the file's stored scenario and rendered\n"
          "headless (EGL) as by `droprig render CAMPAIGN.h5 --trial I`: %d key frames of %dx%d px\n"
          "picked from frames taken %g times per simulated second (no frame files are kept).\n"
          "When a filmstrip cannot be rendered (no EGL display, a file without the stored\n"
          "scenario) the section says why and the report is written all the same.\n\n"
          "options:\n"
          "  -o, --out DIR      output folder (created when absent)\n"
          "  --format LIST      html, md or html,md (default); CSV and PNGs are always written\n"
          "  --force            overwrite a report already in DIR (filmstrips included)\n"
          "  --no-render        do not render the filmstrips (faster; section 8 says so)\n"
          "  --data DIR         folder with paper/table3.csv (default: $DROPRIG_DATA_DIR, else\n"
          "                     data/ next to the executable's build tree or the source tree)\n"
          "  -q, --quiet        do not list the written files\n"
          "  -h, --help         this help\n\n"
          "Exit status: 0 ok, 1 write failure, 2 bad input (not a campaign file, bad\n"
          "options, DIR already holds a report or filmstrips without --force).\n",
          DR_RTRIAL_NKEY, FILM_W, FILM_H, FILM_FPS);
}

int dr_cmd_report(int argc, char **argv) {
  dr_report_opts o = dr_default_report_opts();
  o.exe_path = argc > 0 ? argv[0] : NULL;
  o.log = stdout;
  film_ctx fc = {0};
  o.filmstrip = render_film;
  o.filmstrip_user = &fc;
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
    } else if (!strcmp(a, "--no-render")) {
      o.filmstrip = NULL;
      o.no_filmstrip_reason = "`--no-render` was given";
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
