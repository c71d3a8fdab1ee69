/* cmd_pending.c: commands whose modules have not landed yet say so plainly. */
#include <stdio.h>

#include "cli.h"

static int pending(const char *name) {
  fprintf(stderr, "droprig %s: not available in this build yet\n", name);
  return DR_EXIT_FAIL;
}
int dr_cmd_campaign(int argc, char **argv) { (void)argc; (void)argv; return pending("campaign"); }
int dr_cmd_replay(int argc, char **argv) { (void)argc; (void)argv; return pending("replay"); }
int dr_cmd_merge(int argc, char **argv) { (void)argc; (void)argv; return pending("merge"); }
int dr_cmd_report(int argc, char **argv) { (void)argc; (void)argv; return pending("report"); }
int dr_cmd_render(int argc, char **argv) { (void)argc; (void)argv; return pending("render"); }
int dr_cmd_bench(int argc, char **argv) { (void)argc; (void)argv; return pending("bench"); }
