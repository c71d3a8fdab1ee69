/* vehicle_fuzz.h: seeded mutations of a vehicle file's text for test_vehicle and
 * test_vehicle_urdf: a byte, a line deleted, duplicated or moved, a number replaced by a
 * hostile one, the text cut short. The same seed gives the same corpus on every run. */
#ifndef DR_VEHICLE_FUZZ_H
#define DR_VEHICLE_FUZZ_H
#include <stdint.h>
#include <string.h>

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

#endif
