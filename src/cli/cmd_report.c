/* cmd_report.c: `droprig report OUT.h5 -o DIR [--format html,md] [--force] [--no-render]`;
 * the filmstrips of section 8 are rendered here (the film library, src/film/render_trial.c),
 * called back by the report.
 * The report is written into a fresh sibling folder DIR.tmp-PID and only moved into DIR when
 * it is complete, so a failed (or killed) report leaves a previous report in DIR intact. */
#define _GNU_SOURCE /* renameat2 (RENAME_EXCHANGE) */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "fsutil.h"
#include "render_campaign.h"
#include "render_trial.h"
#include "report.h"

#define FILM_W 320   /* px per filmstrip tile */
#define FILM_H 240
#define FILM_FPS_INT 10 /* frames per simulated second */
#define FILM_FPS ((double)FILM_FPS_INT)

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
  int rc = dr_cli_render_campaign_trial(input, index, &ro, &info, NULL, e, sizeof e);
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

#define STR_(x) #x
#define STR(x) STR_(x)
enum { O_FORMAT = 256, O_FORCE, O_NO_RENDER, O_DATA, O_VECTOR };

static const dr_cli_opt report_opts[] = {
    {'o', 'o', "out", "DIR", "output folder (created when absent)", DR_OPT_INARGS},
    {O_FORMAT, 0, "format", "LIST", "html, md or html,md (default); CSV and PNGs are always written", 0},
    {O_FORCE, 0, "force", NULL, "overwrite a report already in DIR (filmstrips included)", 0},
    {O_NO_RENDER, 0, "no-render", NULL, "do not render the filmstrips (faster; section 8 says so)", 0},
    {O_VECTOR, 0, "vector", "svg|pdf", "every figure also as FIG.svg or FIG.pdf, with its data as FIG.csv", 0},
    {O_DATA, 0, "data", "DIR",
     "folder with paper/table3.csv (default: $DROPRIG_DATA_DIR, else\ndata/ next to the executable's build tree, "
     "the source tree or\nthe installed share/droprig/data)", 0},
    {'q', 'q', "quiet", NULL, "do not list the written files", DR_OPT_LONG},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_report_cmd = {
    "report", "turn a campaign file into an impact-load report", "CAMPAIGN.h5 -o DIR",
    "Turns a campaign file into DIR/report.html, DIR/report.md, PNG figures and\n"
    "DIR/trials.csv (every scalar /trials column, arrays as name_0, name_1, ...).\n"
    "Section 8 shows the filmstrips DIR/filmstrip_off.png and DIR/filmstrip_on.png: one\n"
    "device-off and one device-on trial re-run from the file's stored scenario and rendered\n"
    "headless (EGL) as by `droprig render CAMPAIGN.h5 --trial I`: " STR(DR_RTRIAL_NKEY) " key frames of "
    STR(FILM_W) "x" STR(FILM_H) " px\npicked from frames taken " STR(FILM_FPS_INT) " times per simulated second "
    "(no frame files are kept).\n"
    "When a filmstrip cannot be rendered (no EGL display, a file without the stored\n"
    "scenario) the section says why and the report is written all the same.\n",
    report_opts,
    "Exit status: 0 ok, 1 write failure, 2 bad input (not a campaign file, bad\n"
    "options, DIR already holds a report or filmstrips without --force).\n",
    "droprig report smoke.h5 -o report\n"
    "droprig report smoke.h5 -o report --format md --no-render --force"};

/* ---- staging: DIR.tmp-PID, then into DIR */

static int is_dir(const char *p) {
  struct stat st;
  return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static void rm_tree(const char *path) {
  DIR *d = opendir(path);
  if (d) {
    struct dirent *e;
    while ((e = readdir(d))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      char p[4096];
      snprintf(p, sizeof p, "%s/%s", path, e->d_name);
      if (is_dir(p)) rm_tree(p);
      else unlink(p);
    }
    closedir(d);
  }
  rmdir(path);
}

static int ends_with(const char *s, const char *suf) {
  size_t n = strlen(s), m = strlen(suf);
  return n >= m && !strcmp(s + n - m, suf);
}

/* 1 when DIR holds nothing but files a report writes (then the whole folder may be
 * swapped for the new one); 0 when it holds anything else of the user's */
static int only_report_files(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return 0;
  int only = 1;
  struct dirent *e;
  while (only && (e = readdir(d))) {
    const char *n = e->d_name;
    if (!strcmp(n, ".") || !strcmp(n, "..")) continue;
    char p[4096];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, n);
    only = lstat(p, &st) == 0 && S_ISREG(st.st_mode) &&
           (ends_with(n, ".png") || ends_with(n, ".md") || ends_with(n, ".html") || ends_with(n, ".csv") ||
            (n[0] == '.' && ends_with(n, ".tmp")));
  }
  closedir(d);
  return only;
}

/* moves the finished report in tmp to dir: a rename when dir is absent, an atomic swap
 * (RENAME_EXCHANGE) when dir holds only an older report, else file by file */
static int move_report(const char *tmp, const char *dir, char *err, size_t errlen) {
  if (!is_dir(dir)) {
    if (rename(tmp, dir) == 0) return 0;
    snprintf(err, errlen, "%.1500s: cannot move the report into place: %s", dir, strerror(errno));
    return -1;
  }
  if (only_report_files(dir) && renameat2(AT_FDCWD, tmp, AT_FDCWD, dir, RENAME_EXCHANGE) == 0) {
    rm_tree(tmp); /* now the older report */
    return 0;
  }
  DIR *d = opendir(tmp);
  if (!d) {
    snprintf(err, errlen, "%.1500s: cannot read the finished report: %s", tmp, strerror(errno));
    return -1;
  }
  struct dirent *e;
  int rc = 0;
  while (rc == 0 && (e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    char a[4608], b[4608];
    snprintf(a, sizeof a, "%s/%s", tmp, e->d_name);
    snprintf(b, sizeof b, "%s/%s", dir, e->d_name);
    if (rename(a, b) != 0) {
      snprintf(err, errlen, "%.1500s: cannot move the report into place: %s", b, strerror(errno));
      rc = -1;
    }
  }
  closedir(d);
  rm_tree(tmp);
  return rc;
}

/* text with every occurrence of from replaced by to */
static void replace_all(const char *text, const char *from, const char *to, FILE *out) {
  size_t fl = strlen(from);
  for (const char *p = text; *p;) {
    const char *q = fl ? strstr(p, from) : NULL;
    if (!q) {
      fputs(p, out);
      break;
    }
    fwrite(p, 1, (size_t)(q - p), out);
    fputs(to, out);
    p = q + fl;
  }
}

int dr_cmd_report(int argc, char **argv) {
  dr_report_opts o = dr_default_report_opts();
  o.exe_path = argc > 0 ? argv[0] : NULL;
  o.log = stdout;
  film_ctx fc = {0};
  o.filmstrip = render_film;
  o.filmstrip_user = &fc;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_report_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    const char *v = p.val;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (o.input) {
          fprintf(stderr, "droprig report: more than one campaign file ('%s', '%s')\n", o.input, v);
          return DR_EXIT_USAGE;
        }
        o.input = v;
        break;
      case 'o': o.out_dir = v; break;
      case O_FORMAT:
        if (dr_report_parse_formats(v, &o.formats) != 0) {
          fprintf(stderr, "droprig report: --format '%s': use html, md or html,md\n", v);
          return DR_EXIT_USAGE;
        }
        break;
      case O_DATA: o.data_dir = v; break;
      case O_FORCE: o.force = 1; break;
      case O_NO_RENDER:
        o.filmstrip = NULL;
        o.no_filmstrip_reason = "`--no-render` was given";
        break;
      case O_VECTOR:
        if (strcmp(v, "svg") && strcmp(v, "pdf")) {
          fprintf(stderr, "droprig report: --vector '%s': use svg or pdf\n", v);
          return DR_EXIT_USAGE;
        }
        o.vector = !strcmp(v, "svg") ? 1 : 2; /* DR_PLOT_SVG, DR_PLOT_PDF (analysis/plot.h) */
        break;
      case 'q': o.log = NULL; break;
    }
  }
  if (!o.input || !o.out_dir) {
    dr_cli_usage(&dr_cli_report_cmd, stderr);
    return DR_EXIT_USAGE;
  }
  char err[2048] = "";
  /* the checks on DIR itself first (the report is written elsewhere, then moved) */
  char dir[4096], tmp[4200];
  if (dr_output_check(o.out_dir, 1, err, sizeof err) != DR_OK) { /* "-o ''", a device, a FIFO */
    fprintf(stderr, "droprig report: %s\n", err);
    return DR_EXIT_USAGE;
  }
  snprintf(dir, sizeof dir, "%s", o.out_dir);
  for (size_t n = strlen(dir); n > 1 && dir[n - 1] == '/'; n--) dir[n - 1] = '\0';
  struct stat st;
  if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode)) {
    fprintf(stderr, "droprig report: %s: exists and is not a folder\n", dir);
    return DR_EXIT_USAGE;
  }
  static const char *const refuse[] = {"report.md", "report.html", "trials.csv", "filmstrip_off.png",
                                       "filmstrip_on.png"};
  for (int k = 0; k < 5 && !o.force; k++) {
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", dir, refuse[k]);
    if (stat(p, &st) == 0) {
      fprintf(stderr, "droprig report: %s: the folder already contains a report (%s); use --force to overwrite it\n",
              dir, refuse[k]);
      return DR_EXIT_USAGE;
    }
  }
  dr_remove_stale_tmps(dir, ".tmp-"); /* a killed report's DIR.tmp-PID */
  snprintf(tmp, sizeof tmp, "%s.tmp-%ld", dir, (long)getpid());
  rm_tree(tmp);
  FILE *log = o.log;
  char *logbuf = NULL;
  size_t loglen = 0;
  if (log && !(o.log = open_memstream(&logbuf, &loglen))) o.log = NULL;
  o.out_dir = tmp;
  o.force = 1;
  int rc = dr_report_write(&o, err, sizeof err);
  if (o.log) fclose(o.log);
  if (rc == DR_REPORT_OK && move_report(tmp, dir, err, sizeof err) != 0) rc = DR_REPORT_FAIL;
  if (rc != DR_REPORT_OK) {
    rm_tree(tmp);
    fprintf(stderr, "droprig report: ");
    replace_all(err[0] ? err : "failed", tmp, dir, stderr);
    fprintf(stderr, "%s\n", is_dir(dir) ? " (the folder is unchanged)" : "");
    free(logbuf);
    return rc;
  }
  if (log && logbuf) replace_all(logbuf, tmp, dir, log);
  free(logbuf);
  return DR_EXIT_OK;
}
