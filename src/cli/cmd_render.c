/* cmd_render.c: placeholder until its module lands: says so plainly. */
#include <stdio.h>

#include "cli.h"

int dr_cmd_render(int argc, char **argv) {
  (void)argc;
  (void)argv;
  fprintf(stderr, "droprig render: not available in this build yet\n");
  return DR_EXIT_FAIL;
}
