/* journal.c: the append-only, checksummed campaign journal (see journal.h). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* flock */
#include "journal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#define DR_JFILE_MAGIC "DRJRNL01"
#define DR_JREC_MAGIC 0x4a524344u
#define DR_JHDR 24u
#define DR_JMAX_PAYLOAD ((uint64_t)1 << 34) /* 16 GiB: anything larger is garbage */

struct dr_journal {
  int fd;
  char *path;
  uint64_t size;      /* bytes on disk (synced or at least written) */
  uint64_t valid_end; /* end of the last valid record found by scan */
  char *buf;          /* queued records */
  size_t nbuf, cap;
  int failed;         /* a write failed: no more appends */
  int kept, damaged;  /* scan: whole records read; damaged stretches skipped (or a damaged last record) */
  uint64_t damaged_bytes;
};

static uint64_t fnv1a(uint64_t h, const void *p, size_t n) {
  const unsigned char *s = p;
  for (size_t i = 0; i < n; i++) {
    h ^= s[i];
    h *= 1099511628211ull;
  }
  return h;
}
#define FNV_INIT 14695981039346656037ull

static int jfail(char *err, size_t errlen, const char *path, const char *what) {
  snprintf(err, errlen, "%s: %s: %s", path, what, strerror(errno));
  return -1;
}

/* the static helpers' 0 / -1 (errno, I/O) / -2 (the lock is another process's: the output
 * chosen is in use, the caller's to change) as the dr_rc of a public function */
#define DR_JLOCKED (-2)
static dr_rc jrc(int rc) {
  return rc == 0 ? DR_OK : rc == DR_JLOCKED ? DR_BAD_INPUT : rc > 0 ? (dr_rc)rc : DR_FAIL;
}

dr_rc dr_journal_open(const char *path, int create, dr_journal **out, int *created, char *err,
                      size_t errlen) {
  *out = NULL;
  if (created) *created = 0;
  for (int attempt = 0; attempt < 8; attempt++) {
    int made = 0;
    int fd = open(path, O_RDWR | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) {
      if (!create) return DR_OK; /* absent: *out stays NULL */
      fd = open(path, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (fd < 0 && errno == EEXIST) continue; /* another process made it: open that one */
      made = fd >= 0;
    }
    if (fd < 0) return jrc(jfail(err, errlen, path, "cannot open the campaign journal"));
    struct stat a, b;
    if (fstat(fd, &a) != 0 || !S_ISREG(a.st_mode)) {
      close(fd);
      snprintf(err, errlen, "%s: the campaign journal is not a regular file", path);
      return DR_FAIL;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      int e = errno;
      close(fd);
      if (e == ENOLCK || e == EOPNOTSUPP || e == ENOSYS || e == EINVAL) {
        /* a file system without flock (some NFS/Lustre mounts): run unlocked, as HDF5's
         * own file locking does there; fd is reopened below */
        fd = open(path, O_RDWR | O_CLOEXEC);
        if (fd < 0) return jrc(jfail(err, errlen, path, "cannot open the campaign journal"));
        goto locked;
      }
      if (e == EWOULDBLOCK) {
        snprintf(err, errlen, "%s is locked: another droprig campaign is writing this output "
                 "(wait for it, or choose another -o)", path);
        return DR_BAD_INPUT; /* locked by another process */
      }
      errno = e;
      return jrc(jfail(err, errlen, path, "cannot lock the campaign journal"));
    }
  locked:
    /* the holder may have finished and unlinked it between our open and flock */
    if (stat(path, &b) != 0 || a.st_ino != b.st_ino || a.st_dev != b.st_dev) {
      close(fd);
      continue;
    }
    dr_journal *j = calloc(1, sizeof *j);
    if (!j || !(j->path = malloc(strlen(path) + 1))) {
      free(j);
      if (made) unlink(path);
      close(fd);
      snprintf(err, errlen, "%s: out of memory", path);
      return DR_FAIL;
    }
    strcpy(j->path, path);
    j->fd = fd;
    j->size = (uint64_t)a.st_size;
    if (made) dr_fsync_dir_of(path);
    if (created) *created = made;
    *out = j;
    return DR_OK;
  }
  snprintf(err, errlen, "%s: the campaign journal keeps changing under us; is another droprig "
           "campaign starting on the same output?", path);
  return DR_BAD_INPUT; /* locked by another process */
}

uint64_t dr_journal_size(const dr_journal *j) { return j->size; }
const char *dr_journal_path(const dr_journal *j) { return j->path; }

static int read_full(int fd, void *buf, size_t n, uint64_t off) {
  size_t got = 0;
  while (got < n) {
    ssize_t r = pread(fd, (char *)buf + got, n - got, (off_t)(off + got));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return -1;
    if (r == 0) return 1; /* short */
    got += (size_t)r;
  }
  return 0;
}

static int write_full(int fd, const void *buf, size_t n, uint64_t off) {
  size_t put = 0;
  while (put < n) {
    ssize_t w = pwrite(fd, (const char *)buf + put, n - put, (off_t)(off + put));
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return -1;
    if (w == 0) {
      errno = EIO;
      return -1;
    }
    put += (size_t)w;
  }
  return 0;
}

/* the record at off when it is whole and its checksum matches: 1 (header fields and payload
 * in *h, pay), 0 if not, -1 on a read error or out of memory (err) */
static int read_record(dr_journal *j, uint64_t off, unsigned char h[DR_JHDR], void **pay, size_t *paycap,
                       char *err, size_t errlen) {
  uint32_t m, type, zero;
  uint64_t len;
  if (off + DR_JHDR + 8 > j->size) return 0;
  int r = read_full(j->fd, h, DR_JHDR, off);
  if (r != 0) return r < 0 ? jfail(err, errlen, j->path, "cannot read the campaign journal") : 0;
  memcpy(&m, h, 4);
  memcpy(&type, h + 4, 4);
  memcpy(&zero, h + 12, 4);
  memcpy(&len, h + 16, 8);
  if (m != DR_JREC_MAGIC || zero != 0 || type < DR_JREC_META || type > DR_JREC_SERIES || len > DR_JMAX_PAYLOAD ||
      off + DR_JHDR + len + 8 > j->size)
    return 0;
  if (len + 1 > *paycap) {
    void *p = realloc(*pay, (size_t)len + 1);
    if (!p) {
      snprintf(err, errlen, "%s: out of memory reading a %llu-byte record", j->path, (unsigned long long)len);
      return -1;
    }
    *pay = p;
    *paycap = (size_t)len + 1;
  }
  uint64_t sum;
  if (read_full(j->fd, *pay, (size_t)len, off + DR_JHDR) != 0 || read_full(j->fd, &sum, 8, off + DR_JHDR + len) != 0)
    return 0;
  return fnv1a(fnv1a(FNV_INIT, h, DR_JHDR), *pay, (size_t)len) == sum;
}

/* the offset of the next whole record after a damaged one at off (the record magic, then a
 * matching checksum), or 0 when none follows: the rest is a torn tail */
static uint64_t resync(dr_journal *j, uint64_t off, void **pay, size_t *paycap, char *err, size_t errlen) {
  unsigned char buf[1 << 16], h[DR_JHDR];
  const uint32_t magic = DR_JREC_MAGIC;
  for (uint64_t at = off + 1; at + DR_JHDR + 8 <= j->size;) {
    size_t n = j->size - at < sizeof buf ? (size_t)(j->size - at) : sizeof buf;
    if (read_full(j->fd, buf, n, at) != 0) return 0;
    for (size_t i = 0; i + 4 <= n; i++)
      if (!memcmp(buf + i, &magic, 4)) {
        int r = read_record(j, at + i, h, pay, paycap, err, errlen);
        if (r < 0) return 0;
        if (r == 1) return at + i;
      }
    at += n > 3 ? n - 3 : n; /* a magic across the block boundary */
  }
  return 0;
}

int dr_journal_scan(dr_journal *j, int (*fn)(void *user, const dr_jrec *r), void *user, int *torn,
                    char *err, size_t errlen) {
  *torn = 0;
  j->valid_end = 0;
  j->kept = j->damaged = 0;
  j->damaged_bytes = 0;
  char magic[8];
  int r = j->size >= 8 ? read_full(j->fd, magic, 8, 0) : 1;
  if (r < 0) return jfail(err, errlen, j->path, "cannot read the campaign journal");
  if (r > 0) { /* shorter than the magic: a journal killed at birth, empty */
    *torn = j->size > 0;
    return 0;
  }
  if (memcmp(magic, DR_JFILE_MAGIC, 8) != 0) {
    snprintf(err, errlen, "%s: not a droprig campaign journal (its first 8 bytes are not the journal's "
             "magic); nothing was changed. If it is this output's journal and damaged, move it away: "
             "--resume then continues from the output's last checkpoint (if any), --force starts over", j->path);
    return -1;
  }
  uint64_t off = 8;
  j->valid_end = 8;
  void *pay = NULL;
  size_t paycap = 0;
  int rc = 0;
  while (off + DR_JHDR + 8 <= j->size) {
    unsigned char h[DR_JHDR];
    int ok = read_record(j, off, h, &pay, &paycap, err, errlen);
    if (ok < 0) {
      rc = -1;
      break;
    }
    if (!ok) { /* damaged in the middle (a whole record follows), else a torn tail */
      uint64_t next = resync(j, off, &pay, &paycap, err, errlen);
      if (!next) break;
      j->damaged++;
      j->damaged_bytes += next - off;
      off = next;
      continue;
    }
    uint32_t type;
    int32_t index;
    uint64_t len;
    memcpy(&type, h + 4, 4);
    memcpy(&index, h + 8, 4);
    memcpy(&len, h + 16, 8);
    dr_jrec rec = {(int)type, index, off + DR_JHDR, len, pay};
    off += DR_JHDR + len + 8;
    j->valid_end = off;
    j->kept++;
    if (fn && (rc = fn(user, &rec)) != 0) break;
  }
  /* a whole-length last record whose checksum fails is damage too, not a torn write */
  if (rc == 0 && j->valid_end < j->size && j->valid_end + DR_JHDR + 8 <= j->size) {
    unsigned char h[DR_JHDR];
    uint64_t len;
    uint32_t m;
    if (read_full(j->fd, h, DR_JHDR, j->valid_end) == 0) {
      memcpy(&m, h, 4);
      memcpy(&len, h + 16, 8);
      if (m == DR_JREC_MAGIC && len <= DR_JMAX_PAYLOAD && j->valid_end + DR_JHDR + len + 8 == j->size) {
        j->damaged++;
        j->damaged_bytes += j->size - j->valid_end;
      }
    }
  }
  free(pay);
  if (rc == 0 && j->valid_end < j->size) *torn = 1;
  return rc;
}

void dr_journal_damage(const dr_journal *j, int *kept, int *damaged, uint64_t *damaged_bytes) {
  if (kept) *kept = j->kept;
  if (damaged) *damaged = j->damaged;
  if (damaged_bytes) *damaged_bytes = j->damaged_bytes;
}

static int set_size(dr_journal *j, uint64_t size, char *err, size_t errlen) {
  if (ftruncate(j->fd, (off_t)size) != 0 || fsync(j->fd) != 0)
    return jfail(err, errlen, j->path, "cannot truncate the campaign journal");
  j->size = size;
  return 0;
}

dr_rc dr_journal_reset(dr_journal *j, char *err, size_t errlen) {
  if (set_size(j, 0, err, errlen) != 0) return DR_FAIL;
  if (write_full(j->fd, DR_JFILE_MAGIC, 8, 0) != 0 || fsync(j->fd) != 0)
    return jrc(jfail(err, errlen, j->path, "cannot write the campaign journal"));
  j->size = j->valid_end = 8;
  return DR_OK;
}

dr_rc dr_journal_truncate_tail(dr_journal *j, char *err, size_t errlen) {
  if (j->valid_end < 8) return jrc(dr_journal_reset(j, err, errlen));
  if (j->valid_end == j->size) return DR_OK;
  return jrc(set_size(j, j->valid_end, err, errlen));
}

dr_rc dr_journal_append(dr_journal *j, int type, int index, const void *payload, size_t len,
                        uint64_t *payload_offset, char *err, size_t errlen) {
  if (j->failed) {
    snprintf(err, errlen, "%s: the campaign journal failed earlier", j->path);
    return DR_FAIL;
  }
  size_t need = DR_JHDR + len + 8;
  if (j->nbuf + need > j->cap) {
    size_t cap = j->cap ? j->cap : 65536;
    while (cap < j->nbuf + need) cap *= 2;
    char *b = realloc(j->buf, cap);
    if (!b) {
      snprintf(err, errlen, "%s: out of memory queueing a %zu-byte record", j->path, len);
      return DR_FAIL;
    }
    j->buf = b;
    j->cap = cap;
  }
  unsigned char h[DR_JHDR];
  uint32_t m = DR_JREC_MAGIC, t = (uint32_t)type, zero = 0;
  int32_t ix = index;
  uint64_t l = len;
  memcpy(h, &m, 4);
  memcpy(h + 4, &t, 4);
  memcpy(h + 8, &ix, 4);
  memcpy(h + 12, &zero, 4);
  memcpy(h + 16, &l, 8);
  uint64_t sum = fnv1a(fnv1a(FNV_INIT, h, DR_JHDR), payload, len);
  char *p = j->buf + j->nbuf;
  memcpy(p, h, DR_JHDR);
  if (len) memcpy(p + DR_JHDR, payload, len);
  memcpy(p + DR_JHDR + len, &sum, 8);
  if (payload_offset) *payload_offset = j->size + j->nbuf + DR_JHDR;
  j->nbuf += need;
  return DR_OK;
}

dr_rc dr_journal_sync(dr_journal *j, char *err, size_t errlen) {
  if (j->failed) {
    snprintf(err, errlen, "%s: the campaign journal failed earlier", j->path);
    return DR_FAIL;
  }
  if (j->nbuf > 0) {
    if (write_full(j->fd, j->buf, j->nbuf, j->size) != 0) {
      j->failed = 1;
      return jrc(jfail(err, errlen, j->path, "cannot write the campaign journal"));
    }
    j->size += j->nbuf;
    j->nbuf = 0;
  }
  if (fsync(j->fd) != 0) {
    j->failed = 1;
    return jrc(jfail(err, errlen, j->path, "cannot sync the campaign journal"));
  }
  return DR_OK;
}

dr_rc dr_journal_read_at(dr_journal *j, uint64_t offset, void *buf, size_t len, char *err,
                         size_t errlen) {
  int r = read_full(j->fd, buf, len, offset);
  if (r < 0) return jrc(jfail(err, errlen, j->path, "cannot read the campaign journal"));
  if (r > 0) {
    snprintf(err, errlen, "%s: the campaign journal is shorter than expected", j->path);
    return DR_FAIL;
  }
  return DR_OK;
}

void dr_journal_close(dr_journal *j, int remove) {
  if (!j) return;
  if (remove) {
    unlink(j->path);
    dr_fsync_dir_of(j->path);
  }
  close(j->fd); /* releases the flock */
  free(j->buf);
  free(j->path);
  free(j);
}
