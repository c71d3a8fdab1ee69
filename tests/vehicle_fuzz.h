/* vehicle_fuzz.h: seeded mutations of a vehicle file's text for test_vehicle and
 * test_vehicle_urdf: a byte, a line deleted, duplicated or moved, a number replaced by a
 * hostile one, the text cut short. The same seed gives the same corpus on every run. */
#ifndef DR_VEHICLE_FUZZ_H
#define DR_VEHICLE_FUZZ_H
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dr_test.h"

typedef struct vf_rng {
  uint64_t s;
} vf_rng;

static inline uint32_t vf_rnd(vf_rng *r, uint32_t n) {
  r->s = r->s * 6364136223846793005ull + 1442695040888963407ull;
  return (uint32_t)(r->s >> 33) % n;
}

/* 1-3 mutations of buf (len bytes, cap the buffer's size); returns the new length */
static inline size_t vf_mutate(vf_rng *r, char *buf, size_t len, size_t cap) {
  static const char *const numbers[] = {"0", "-1", "1e308", "nan", "-0.5", "1e-300", "inf", "", "0x10", "3 4", "[", "{a: ["};
  int ops = 1 + (int)vf_rnd(r, 3);
  for (int o = 0; o < ops && len > 2; o++) {
    uint32_t op = vf_rnd(r, 6), at = vf_rnd(r, (uint32_t)len);
    if (op == 0) { /* a byte */
      buf[at] = (char)(32 + vf_rnd(r, 95));
    } else if (op == 1 || op == 2 || op == 5) { /* delete, duplicate or move a line */
      char *s = buf + at;
      while (s > buf && s[-1] != '\n') s--;
      char *e = strchr(s, '\n');
      size_t ll = e ? (size_t)(e - s) + 1 : strlen(s);
      char line[4096];
      if (ll >= sizeof line || len + 2 * ll >= cap) continue;
      memcpy(line, s, ll);
      memmove(s, s + ll, len - (size_t)(s - buf) - ll + 1);
      len -= ll;
      if (op == 1) continue;
      size_t to = op == 2 ? (size_t)(s - buf) : vf_rnd(r, (uint32_t)len + 1);
      for (int k = 0; k < (op == 2 ? 2 : 1); k++) {
        memmove(buf + to + ll, buf + to, len - to + 1);
        memcpy(buf + to, line, ll);
        len += ll;
      }
    } else if (op == 3) { /* a number becomes another text */
      char *q = strpbrk(buf + at, "0123456789");
      if (!q) continue;
      size_t nl = strspn(q, "0123456789.e-");
      const char *t = numbers[vf_rnd(r, sizeof numbers / sizeof numbers[0])];
      size_t tl = strlen(t);
      if (len + tl >= cap - 8) continue;
      memmove(q + tl, q + nl, len - (size_t)(q - buf) - nl + 1);
      memcpy(q, t, tl);
      len = len - nl + tl;
    } else { /* cut short */
      buf[at] = '\0';
      len = at;
    }
  }
  return len;
}

/* the tests' one fuzz loop: 300 mutants (seeded by seed) of the vehicle file at path (more
 * than 1000 bytes) written to name (NAME.EXT) and loaded by rig("rig --set KEY=name"), whose
 * output is then in out. Each must exit 0 or exit 2 naming name, never another status (a
 * signal); a failing mutant is kept as NAME_fail_T.EXT. More than 100 must be refused. */
static inline void vf_fuzz_rig(const char *path, uint64_t seed, const char *name, const char *key,
                               int (*rig)(const char *args), const char *out) {
  FILE *f = fopen(path, "r");
  static char base[65536], buf[140000];
  size_t n = f ? fread(base, 1, sizeof base - 1, f) : 0;
  if (f) fclose(f);
  base[n] = '\0';
  ENSURE(n > 1000);
  vf_rng r = {seed};
  int counts[3] = {0, 0, 0}; /* exit 0, exit 2, other */
  const char *ext = strrchr(name, '.');
  int stem = ext ? (int)(ext - name) : (int)strlen(name);
  char args[600];
  snprintf(args, sizeof args, "rig --set %s=%s", key, name);
  for (int t = 0; t < 300; t++) {
    memcpy(buf, base, n + 1);
    size_t len = vf_mutate(&r, buf, n, sizeof buf);
    FILE *g = fopen(name, "w");
    fwrite(buf, 1, len, g);
    fclose(g);
    int st = rig(args);
    int k = st == 0 ? 0 : st == 2 ? 1 : 2;
    counts[k]++;
    if (k == 2 || (k == 1 && !strstr(out, name))) {
      fprintf(stderr, "   mutant %d: exit %d: %.300s\n", t, st, out);
      char keep[600];
      snprintf(keep, sizeof keep, "%.*s_fail_%d%s", stem, name, t, ext ? ext : "");
      rename(name, keep);
      ENSURE(0);
    }
  }
  fprintf(stderr, "   300 mutants: %d still valid (exit 0), %d refused (exit 2), %d other\n", counts[0], counts[1], counts[2]);
  ENSURE(counts[2] == 0 && counts[1] > 100);
}

#endif
