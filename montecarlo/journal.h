/* journal.h: the append-only campaign journal, OUT.h5.journal beside the output file.
 *
 * It is the campaign's record of truth while a run is unfinished: every finished trial's
 * packed /trials row and stored time series is appended as a checksummed record and the
 * journal is fsync'ed at each flush (campaign.flush_every rows). The HDF5 file is only ever
 * a product of the journal, written under a temporary name and renamed into place
 * (campaign_run.c), so a kill at any write leaves the journal's fsync'ed records intact and
 * the output path either absent or a complete HDF5 file.
 *
 * Layout (little-endian host order; the journal is not meant to move between machines):
 *   "DRJRNL01"                 8-byte magic
 *   records, each:  u32 magic 0x4a524344 ("DCRJ"), u32 type, i32 index, u32 0,
 *                   u64 payload length, payload, u64 FNV-1a 64 of the 24 header bytes
 *                   and the payload
 * A reader stops at the first short or mismatching record: a torn tail (a kill during an
 * append) drops only the records after the last complete one.
 *
 * The journal file is also the campaign's lock: dr_journal_open takes an exclusive
 * flock(2) on it (non-blocking) before anything else is touched, and it is held until
 * dr_journal_close (on a file system without flock, ENOLCK, it runs unlocked). */
#ifndef DR_JOURNAL_H
#define DR_JOURNAL_H
#include "dr_rc.h"
#include "fsutil.h" /* dr_fsync_dir_of */
#include <stddef.h>
#include <stdint.h>

enum {
  DR_JREC_META = 1,   /* campaign identity, see campaign_resume.c (first record) */
  DR_JREC_ROW = 2,    /* one packed /trials row; index = trial index */
  DR_JREC_SERIES = 3  /* i32 nsamples, i32 nchan, then nsamples * nchan doubles; index = trial */
};

typedef struct dr_journal dr_journal;

/* one valid record found by dr_journal_scan */
typedef struct dr_jrec {
  int type;
  int index;
  uint64_t offset;    /* file offset of the payload */
  uint64_t len;       /* payload bytes */
  const void *data;   /* payload, valid during the callback only */
} dr_jrec;

/* The functions below with an err buffer return DR_OK, or DR_FAIL (I/O, out of memory) /
 * DR_BAD_INPUT with err. */

/* opens (create: creating when absent) path and locks it. Returns DR_OK (*out NULL when
 * path is absent and !create: nothing created); DR_BAD_INPUT when another process holds
 * the lock (the output is in use; err says so), DR_FAIL on any other error. *created = 1
 * when this call created the file. */
dr_rc dr_journal_open(const char *path, int create, dr_journal **out, int *created, char *err,
                      size_t errlen);
/* file size in bytes (0 for a new journal) */
uint64_t dr_journal_size(const dr_journal *j);
/* reads every valid record in order, calling fn (return nonzero to stop with that value).
 * *torn = 1 when bytes after the last valid record exist (a torn tail or garbage).
 * Returns 0, -1 on a read error / bad magic (err), or fn's nonzero value (not a dr_rc: the
 * campaign maps -1 to its exit status 2 and fn's own codes as they are). */
int dr_journal_scan(dr_journal *j, int (*fn)(void *user, const dr_jrec *r), void *user, int *torn,
                    char *err, size_t errlen);
/* after dr_journal_scan: the whole records it read (also those before fn stopped it), and
 * the damaged stretches it skipped to reach whole records after them (a flipped bit, a
 * disk fault; a damaged last record counts, a torn tail does not) with their bytes */
void dr_journal_damage(const dr_journal *j, int *kept, int *damaged, uint64_t *damaged_bytes);
/* empties the journal and writes the file magic (fresh run), or drops a torn tail after
 * the last valid record found by dr_journal_scan (resume). Synced. */
dr_rc dr_journal_reset(dr_journal *j, char *err, size_t errlen);
dr_rc dr_journal_truncate_tail(dr_journal *j, char *err, size_t errlen);
/* queues a record (memory only until dr_journal_sync) */
dr_rc dr_journal_append(dr_journal *j, int type, int index, const void *payload, size_t len,
                        uint64_t *payload_offset, char *err, size_t errlen);
/* writes the queued records and fsyncs: after it returns DR_OK they survive a kill or a crash */
dr_rc dr_journal_sync(dr_journal *j, char *err, size_t errlen);
/* reads len payload bytes at offset (from dr_jrec.offset or dr_journal_append) */
dr_rc dr_journal_read_at(dr_journal *j, uint64_t offset, void *buf, size_t len, char *err,
                         size_t errlen);
const char *dr_journal_path(const dr_journal *j);
/* unlocks and closes; remove: unlink the file first (the campaign is finished). NULL ok. */
void dr_journal_close(dr_journal *j, int remove);


#endif
