/* fsutil.h: file-system helpers of the campaign files: the fsync of a folder after a rename
 * or unlink in it. */
#ifndef DR_FSUTIL_H
#define DR_FSUTIL_H
#include "dr_rc.h"

/* fsync of the folder holding path (a rename or unlink in it becomes durable); DR_OK, or
 * DR_FAIL with errno */
dr_rc dr_fsync_dir_of(const char *path);

#endif
