/* fsutil.c: file-system helpers of the campaign files (fsutil.h). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* flock */
#include "fsutil.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define DR_STALE_AGE_S 60 /* s without a write before a dead process's temporary is removed */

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

dr_rc dr_output_check(const char *path, int dir_ok, char *err, size_t errlen) {
  if (!path || !path[0]) {
    snprintf(err, errlen, "-o: the output path is empty");
    return DR_BAD_INPUT;
  }
  struct stat st;
  if (stat(path, &st) != 0) return DR_OK; /* absent (or unreadable: the write says why) */
  if (S_ISREG(st.st_mode) || (dir_ok && S_ISDIR(st.st_mode))) return DR_OK;
  const char *kind = S_ISDIR(st.st_mode)    ? "a directory"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : "not a regular file";
  snprintf(err, errlen, "%s is %s: droprig writes only regular files%s and never replaces anything else, "
           "not even with --force; choose another -o", path, kind, dir_ok ? " and folders" : "");
  return DR_BAD_INPUT;
}

/* removes a flat folder of files (a report's staging folder) */
static int remove_flat(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return -1;
  struct dirent *e;
  char p[5600];
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
      snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
      unlink(p);
    }
  closedir(d);
  return rmdir(dir);
}

int dr_remove_stale_tmps(const char *path, const char *sep) {
  char dir[4096], base[1024];
  const char *slash = strrchr(path, '/');
  if (slash) {
    snprintf(dir, sizeof dir, "%.*s", (int)(slash - path == 0 ? 1 : slash - path), path);
    snprintf(base, sizeof base, "%s%s", slash + 1, sep);
  } else {
    snprintf(dir, sizeof dir, ".");
    snprintf(base, sizeof base, "%s%s", path, sep);
  }
  size_t nb = strlen(base);
  if (nb == strlen(sep)) return 0; /* no file name */
  DIR *d = opendir(dir);
  if (!d) return 0;
  int removed = 0;
  struct dirent *e;
  char p[5200];
  while ((e = readdir(d))) {
    if (strncmp(e->d_name, base, nb) != 0) continue;
    const char *num = e->d_name + nb;
    char *end;
    errno = 0;
    long pid = strtol(num, &end, 10);
    if (end == num || *end || errno || pid <= 0 || pid == (long)getpid()) continue;
    if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue; /* alive (or not ours to ask): keep */
    snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
    struct stat st;
    if (lstat(p, &st) != 0) continue;
    /* a process of another host (a shared file system) has a pid this one cannot see: a
       temporary written in the last minute may still be growing, so it stays */
    if (st.st_mtime > time(NULL) - DR_STALE_AGE_S) continue;
    if (S_ISDIR(st.st_mode) ? remove_flat(p) == 0 : unlink(p) == 0) removed++;
  }
  closedir(d);
  if (removed) dr_fsync_dir_of(path);
  return removed;
}

dr_rc dr_lock_take(const char *lock_path, const char *what, const char *output, int *fd, char *err, size_t errlen) {
  *fd = -1;
  for (int attempt = 0; attempt < 8; attempt++) {
    int f = open(lock_path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (f < 0) {
      snprintf(err, errlen, "%s: cannot create the lock file: %s", lock_path, strerror(errno));
      return DR_FAIL;
    }
    if (flock(f, LOCK_EX | LOCK_NB) != 0) {
      int e = errno;
      if (e == ENOLCK || e == EOPNOTSUPP || e == ENOSYS || e == EINVAL) { /* no flock here: unlocked */
        *fd = f;
        return DR_OK;
      }
      close(f);
      if (e == EWOULDBLOCK) {
        snprintf(err, errlen, "%s is locked: another droprig %s is writing %s (wait for it, or choose another -o)",
                 lock_path, what, output);
        return DR_BAD_INPUT;
      }
      snprintf(err, errlen, "%s: cannot lock: %s", lock_path, strerror(e));
      return DR_FAIL;
    }
    /* the holder may have finished and unlinked it between our open and flock */
    struct stat a, b;
    if (fstat(f, &a) == 0 && stat(lock_path, &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev) {
      *fd = f;
      return DR_OK;
    }
    close(f);
  }
  snprintf(err, errlen, "%s: the lock file keeps changing under us; is another droprig %s starting on %s?",
           lock_path, what, output);
  return DR_BAD_INPUT;
}

void dr_lock_release(const char *lock_path, int fd) {
  if (fd < 0) return;
  unlink(lock_path); /* while still holding it: a waiting run then sees a new inode */
  close(fd);
}
