/* fsutil.c: file-system helpers of the campaign files (fsutil.h). */
#define _POSIX_C_SOURCE 200809L
#include "fsutil.h"

#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

dr_rc dr_fsync_dir_of(const char *path) {
  char dir[4096];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash == dir) dir[1] = '\0';
  else if (slash) *slash = '\0';
  else snprintf(dir, sizeof dir, ".");
  int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return DR_FAIL;
  int rc = fsync(fd);
  close(fd);
  return rc == 0 ? DR_OK : DR_FAIL;
}
