/* fsutil.h: file-system helpers of the campaign files: the fsync of a folder after a rename
 * or unlink in it, the refusal of output paths droprig must not write, the temporaries a
 * killed process left, and the exclusive lock of an output (sweep). */
#ifndef DR_FSUTIL_H
#define DR_FSUTIL_H
#include <stddef.h>

#include "dr_rc.h"

/* fsync of the folder holding path (a rename or unlink in it becomes durable); DR_OK, or
 * DR_FAIL with errno */
dr_rc dr_fsync_dir_of(const char *path);

/* an output path droprig must not write, even with --force: empty ("-o ''"), or an existing
 * object that is not a regular file (a character or block device, a FIFO, a socket; a folder
 * unless dir_ok). DR_BAD_INPUT with err naming it, else DR_OK (absent or writable kind). */
dr_rc dr_output_check(const char *path, int dir_ok, char *err, size_t errlen);

/* removes the temporaries PATH<sep><pid> beside path (a file, or a folder of files) whose
 * process is gone (kill(pid, 0) fails with ESRCH: a killed merge, report or sweep) and that
 * nothing wrote for a minute (the pid may be another host's on a shared file system); a live
 * process's and this process's own stay. Returns how many were removed. */
int dr_remove_stale_tmps(const char *path, const char *sep);

/* the exclusive lock of an output: lock_path created if absent and flock'ed (LOCK_EX |
 * LOCK_NB; run unlocked where the file system has no flock, as the campaign journal does).
 * *fd >= 0 on DR_OK; DR_BAD_INPUT "... is locked: another droprig WHAT is writing OUTPUT"
 * when another process holds it. */
dr_rc dr_lock_take(const char *lock_path, const char *what, const char *output, int *fd, char *err, size_t errlen);
/* unlinks lock_path (the run is over) and releases the lock; fd < 0 is a no-op */
void dr_lock_release(const char *lock_path, int fd);

#endif
