/* cmd_campaign.c: placeholder until its module lands: says so plainly. */
#include <stdio.h>

#include "cli.h"

int dr_cmd_campaign(int argc, char **argv) {
  (void)argc;
  (void)argv;
  fprintf(stderr, "droprig campaign: not available in this build yet\n");
  return DR_EXIT_FAIL;
}
int dr_cmd_replay(int argc, char **argv) {
  (void)argc;
  (void)argv;
  fprintf(stderr, "droprig replay: not available in this build yet\n");
  return DR_EXIT_FAIL;
}
int dr_cmd_merge(int argc, char **argv) {
  (void)argc;
  (void)argv;
  fprintf(stderr, "droprig merge: not available in this build yet\n");
  return DR_EXIT_FAIL;
}
int dr_cmd_bench(int argc, char **argv) {
  (void)argc;
  (void)argv;
  fprintf(stderr, "droprig bench: not available in this build yet\n");
  return DR_EXIT_FAIL;
}
