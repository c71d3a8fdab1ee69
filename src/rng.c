/* rng.c: Philox4x32-10 counter-based streams and the distributions built on them. */
#include "rng.h"

#include "dr_assert.h"
#include <math.h>

/* Philox4x32 multipliers and Weyl key increments (Random123 reference values) */
#define DR_PHILOX_M0 UINT32_C(0xD2511F53)
#define DR_PHILOX_M1 UINT32_C(0xCD9E8D57)
#define DR_PHILOX_W0 UINT32_C(0x9E3779B9)
#define DR_PHILOX_W1 UINT32_C(0xBB67AE85)

void dr_philox4x32_10(const uint32_t ctr[4], const uint32_t key[2], uint32_t out[4]) {
  uint32_t c0 = ctr[0], c1 = ctr[1], c2 = ctr[2], c3 = ctr[3];
  uint32_t k0 = key[0], k1 = key[1];
  for (int round = 0; round < 10; round++) {
    if (round > 0) { /* key schedule bumps before rounds 2..10 */
      k0 += DR_PHILOX_W0;
      k1 += DR_PHILOX_W1;
    }
    uint64_t p0 = (uint64_t)DR_PHILOX_M0 * c0;
    uint64_t p1 = (uint64_t)DR_PHILOX_M1 * c2;
    uint32_t hi0 = (uint32_t)(p0 >> 32), lo0 = (uint32_t)p0;
    uint32_t hi1 = (uint32_t)(p1 >> 32), lo1 = (uint32_t)p1;
    c0 = hi1 ^ c1 ^ k0;
    c1 = lo1;
    c2 = hi0 ^ c3 ^ k1;
    c3 = lo0;
  }
  out[0] = c0;
  out[1] = c1;
  out[2] = c2;
  out[3] = c3;
}

/* splitmix64's finalizer: a bijection on 64-bit words with full avalanche */
static uint64_t fmix64(uint64_t z) {
  z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
  z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
  return z ^ (z >> 31);
}

dr_rng dr_rng_make(uint64_t seed, uint64_t trial_index, uint64_t stream) {
  DR_ASSERT(trial_index < (UINT64_C(1) << 48));
  DR_ASSERT(stream < (UINT64_C(1) << 16));
  dr_rng r;
  /* inner term is injective in (trial, stream); adding a constant and fmix keep it so */
  uint64_t s = fmix64(seed + UINT64_C(0x9E3779B97F4A7C15));
  r.key = fmix64(s + ((trial_index << 16) | stream));
  r.counter = 0;
  r.has_spare = 0;
  r.spare = 0.0;
  r.block_valid = 0;
  return r;
}

uint64_t dr_rng_u64(dr_rng *r) {
  DR_ASSERT(r);
  uint64_t block = r->counter >> 1;
  if (!r->block_valid || r->block_index != block || r->block_key != r->key) {
    uint32_t ctr[4] = {(uint32_t)block, (uint32_t)(block >> 32), 0u, 0u};
    uint32_t key[2] = {(uint32_t)r->key, (uint32_t)(r->key >> 32)};
    dr_philox4x32_10(ctr, key, r->block);
    r->block_index = block;
    r->block_key = r->key;
    r->block_valid = 1;
  }
  int half = (int)(r->counter & 1u) * 2;
  r->counter++;
  return (uint64_t)r->block[half] | ((uint64_t)r->block[half + 1] << 32);
}

double dr_rng_uniform(dr_rng *r) {
  return (double)(dr_rng_u64(r) >> 11) * 0x1.0p-53;
}

uint64_t dr_rng_below(dr_rng *r, uint64_t n) {
  DR_ASSERT(n >= 1);
  uint64_t threshold = (0 - n) % n; /* = 2^64 mod n */
  for (;;) {
    uint64_t x = dr_rng_u64(r);
    if (x >= threshold) return x % n;
  }
}

double dr_rng_normal(dr_rng *r) {
  DR_ASSERT(r);
  if (r->has_spare) {
    r->has_spare = 0;
    return r->spare;
  }
  double u, v, s;
  do {
    u = 2.0 * dr_rng_uniform(r) - 1.0;
    v = 2.0 * dr_rng_uniform(r) - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  double m = sqrt(-2.0 * log(s) / s);
  r->spare = v * m;
  r->has_spare = 1;
  return u * m;
}

/* standard normal truncated to [al, be], al < be */
static double truncnormal_std(dr_rng *r, double al, double be) {
  const double sqrt_2pi = 2.5066282746310002;
  if (al <= 0.0 && be >= 0.0) {
    if (be - al >= sqrt_2pi) { /* acceptance >= Phi(sqrt(2 pi)) - 1/2 ~ 0.49 */
      for (;;) {
        double z = dr_rng_normal(r);
        if (z >= al && z <= be) return z;
      }
    }
    for (;;) { /* uniform proposal beats normal rejection on intervals < sqrt(2 pi) */
      double z = al + (be - al) * dr_rng_uniform(r);
      if (dr_rng_uniform(r) <= exp(-0.5 * z * z)) return z;
    }
  }
  if (be < 0.0) return -truncnormal_std(r, -be, -al); /* mirror the left tail */
  /* right tail al > 0: Robert's optimal exponential rate, and his width rule for
   * choosing the uniform proposal instead */
  double root = sqrt(al * al + 4.0);
  double lambda = 0.5 * (al + root);
  double width = 2.0 * sqrt(exp(1.0)) / (al + root) * exp(0.25 * (al * al - al * root));
  if (be - al < width) {
    for (;;) {
      double z = al + (be - al) * dr_rng_uniform(r);
      if (dr_rng_uniform(r) <= exp(0.5 * (al - z) * (al + z))) return z;
    }
  }
  for (;;) {
    double z = al - log1p(-dr_rng_uniform(r)) / lambda; /* 1 - U in (0, 1] */
    if (z > be) continue;
    double d = z - lambda;
    if (dr_rng_uniform(r) <= exp(-0.5 * d * d)) return z;
  }
}

double dr_rng_truncnormal(dr_rng *r, double mu, double sigma, double a, double b) {
  DR_ASSERT(r);
  DR_ASSERT(a <= b); /* also rejects NaN bounds */
  DR_ASSERT(sigma >= 0.0);
  double x;
  if (sigma == 0.0 || a == b) {
    x = mu;
  } else {
    double al = (a - mu) / sigma, be = (b - mu) / sigma;
    x = mu + sigma * truncnormal_std(r, al, be);
  }
  /* rounding in mu + sigma*z may step a hair outside the bounds */
  if (x < a) x = a;
  if (x > b) x = b;
  return x;
}
