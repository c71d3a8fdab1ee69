/* cli_man.c: the droprig(1) man page (troff) written from the command tables, so the page, the
 * usage lines and `--help` say the same (scripts/manpage.sh runs `droprig --manpage`). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#ifndef DR_INSTALL_DATADIR
#define DR_INSTALL_DATADIR "/usr/local/share/droprig"
#endif

/* text for troff: backslashes escaped, a line starting with '.' or '\'' protected */
static void esc(FILE *f, const char *s, size_t n) {
  int bol = 1;
  for (size_t i = 0; i < n && s[i]; i++) {
    char c = s[i];
    if (bol && (c == '.' || c == '\'')) fputs("\\&", f);
    if (c == '\\') fputs("\\e", f);
    else fputc(c, f);
    bol = c == '\n';
  }
}
static void esc_s(FILE *f, const char *s) { esc(f, s, strlen(s)); }

/* a block of preformatted lines */
static void nf(FILE *f, const char *s) {
  fputs(".nf\n", f);
  esc_s(f, s);
  if (s[0] && s[strlen(s) - 1] != '\n') fputc('\n', f);
  fputs(".fi\n", f);
}

static char *usage_of(const dr_cli_cmd *c) {
  char *buf = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&buf, &len);
  if (!m) return NULL;
  dr_cli_usage(c, m);
  fclose(m);
  return buf;
}

void dr_cli_write_man(FILE *f, const dr_cli_entry *cmds, int ncmds, const char *version) {
  fprintf(f, ".TH DROPRIG 1 \"\" \"droprig %s\" \"User Commands\"\n", version);
  fputs(".SH NAME\ndroprig \\- quadcopter drop-test simulator (Bullet) with Monte Carlo statistics\n", f);
  fputs(".SH SYNOPSIS\n.nf\ndroprig COMMAND [options]\n", f);
  for (int i = 0; i < ncmds; i++) {
    char *u = usage_of(cmds[i].cmd);
    if (!u) continue;
    /* the usage lines without "usage: " (continuation lines lose as many spaces) */
    for (char *p = u; *p;) {
      char *e = strchr(p, '\n');
      size_t l = e ? (size_t)(e - p) : strlen(p);
      if (l == 0) break; /* the end of the usage lines */
      size_t skip = 0;
      while (skip < 7 && skip < l && (p[skip] == ' ' || !strncmp(p, "usage: ", 7))) skip = !strncmp(p, "usage: ", 7) ? 7 : skip + 1;
      esc(f, p + skip, l - skip);
      fputc('\n', f);
      p += l + (e ? 1 : 0);
    }
    free(u);
  }
  fputs(".fi\n", f);
  fputs(".SH DESCRIPTION\n"
        "droprig drops a quadcopter with a battery on a two-axis stage onto the ground and measures what the\n"
        "drop does to it: one trial with \\fBtrial\\fR, thousands with \\fBcampaign\\fR (dispersed inputs, logged to\n"
        "HDF5), then \\fBreport\\fR, \\fBsensitivity\\fR, \\fBcompare\\fR, \\fBreplay\\fR and \\fBrender\\fR read the file.\n"
        ".PP\n"
        "Units are SI; angles in degrees at the interface. World ENU (z up), body FLU.\n"
        "Every option takes its value as \\fB--opt value\\fR or \\fB--opt=value\\fR; \\fBdroprig COMMAND --help\\fR\n"
        "prints what this page says about COMMAND.\n",
        f);
  fputs(".SH COMMANDS\n", f);
  for (int i = 0; i < ncmds; i++) {
    const dr_cli_cmd *c = cmds[i].cmd;
    fprintf(f, ".SS %s\n", cmds[i].name);
    esc_s(f, c->summary);
    fputs(".\n", f);
    char *u = usage_of(c);
    if (u) nf(f, u);
    free(u);
    if (c->about) {
      fputs(".PP\n", f);
      esc_s(f, c->about);
    }
    for (int k = 0; c->opts[k].lng; k++) {
      const dr_cli_opt *o = &c->opts[k];
      fputs(".TP\n\\fB", f);
      if (o->shrt) fprintf(f, "-%c\\fR, \\fB", o->shrt);
      fprintf(f, "--%s\\fR", o->lng);
      if (o->arg) {
        fputs(" \\fI", f);
        esc_s(f, o->arg);
        fputs("\\fR", f);
      }
      fputc('\n', f);
      esc_s(f, o->help);
      fputc('\n', f);
    }
    if (c->after) {
      fputs(".PP\n", f);
      nf(f, c->after);
    }
  }
  fputs(".SH EXAMPLES\n", f);
  for (int i = 0; i < ncmds; i++) {
    const dr_cli_cmd *c = cmds[i].cmd;
    if (!c->examples) continue;
    fprintf(f, ".PP\n%s:\n", c->name);
    fputs(".RS\n", f);
    nf(f, c->examples);
    fputs(".RE\n", f);
  }
  fputs(".SH EXIT STATUS\n"
        "0 ok; 1 failure while running (a write error, a trial that blew up); 2 bad input (config, options,\n"
        "files), reported before anything is written; 130 and 143 a campaign stopped by SIGINT or SIGTERM\n"
        "(resumable with \\fB--resume\\fR).\n",
        f);
  fputs(".SH ENVIRONMENT\n.TP\n.B DROPRIG_DATA_DIR\nthe folder with paper/table3.csv for \\fBreport\\fR "
        "(default: the installed data folder below)\n",
        f);
  fputs(".SH FILES\n.TP\n.I ", f);
  esc_s(f, DR_INSTALL_DATADIR "/config");
  fputs("\nscenario, campaign and study files (smoke.yaml, tumble.yaml, freefall-15m.yaml, paper-table3.yaml,\n"
        "rig/quad7.yaml, ...); \\fB-c NAME\\fR looks here when NAME is not found relative to the working folder\n"
        ".TP\n.I ",
        f);
  esc_s(f, DR_INSTALL_DATADIR "/data");
  fputs("\nthe paper's tables (paper/table3.csv, used by \\fBdroprig report\\fR)\n", f);
  fputs(".SH SEE ALSO\n"
        ".BR h5dump (1),\n.BR h5ls (1),\n.BR ffmpeg (1),\n.BR mpirun (1);\n"
        "README.md and docs/ in the droprig source tree (model and findings, HDF5 schema, design studies,\n"
        "cluster runs, benchmarks).\n",
        f);
}
