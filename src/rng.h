/* rng.h: counter-based random streams, reproducible per (campaign seed, trial, stream).
 *
 * Generator: Philox4x32-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3",
 * SC'11; the Random123 reference, checked against its known-answer vectors in test_rng).
 * A stream is a 64-bit Philox key plus a 64-bit draw counter; draw c is half of the
 * 128-bit Philox block for counter (c >> 1), so the value of draw c depends only on
 * (key, c): no hidden state, any trial replays alone, thread count cannot change results.
 *
 * Key derivation: key = fmix(fmix(seed + golden) + ((trial << 16) | stream)), fmix = splitmix64's
 * bijective finalizer. For one seed, distinct (trial < 2^48, stream < 2^16) pairs therefore
 * get distinct keys (no accidental stream sharing inside a campaign).
 *
 * Not thread-safe per object: give each thread / trial its own dr_rng (they are cheap). */
#ifndef DR_RNG_H
#define DR_RNG_H
#include <stdint.h>

/* well-known stream ids (any value < 2^16 is allowed) */
enum {
  DR_RNG_STREAM_DISPERSION = 0, /* per-trial parameter dispersions */
  DR_RNG_STREAM_IMU = 1,        /* IMU noise */
  DR_RNG_STREAM_GUST = 2,       /* gusts */
  DR_RNG_STREAM_LHS = 0xFFFF    /* reserved: Latin-hypercube permutations (trial = dimension) */
};

typedef struct dr_rng {
  uint64_t key;     /* Philox key (2 x 32 bit), derived from seed/trial/stream */
  uint64_t counter; /* index of the next 64-bit draw */
  int has_spare;    /* 1 when `spare` holds the second normal deviate of a polar pair */
  double spare;     /* cached standard normal deviate */
  /* the last Philox block (a cache: draws 2b and 2b + 1 share block b; the values depend on
     (key, counter) only, whoever sets the counter) */
  uint64_t block_key, block_index;
  uint32_t block[4];
  int block_valid;
} dr_rng;

/* stream for (seed, trial_index, stream); trial_index < 2^48 and stream < 2^16 (asserted) */
dr_rng dr_rng_make(uint64_t seed, uint64_t trial_index, uint64_t stream);

/* one raw 64-bit Philox4x32-10 output word; advances the counter by one */
uint64_t dr_rng_u64(dr_rng *r);

/* the raw Philox4x32-10 block function, exposed for known-answer tests:
 * out = philox4x32_10(ctr, key), word order as in Random123 */
void dr_philox4x32_10(const uint32_t ctr[4], const uint32_t key[2], uint32_t out[4]);

/* uniform on [0,1): top 53 bits of one draw times 2^-53 */
double dr_rng_uniform(dr_rng *r);

/* unbiased integer in [0, n), n >= 1 (asserted): draws below 2^64 mod n are rejected */
uint64_t dr_rng_below(dr_rng *r, uint64_t n);

/* standard normal, Marsaglia polar method; every second call returns the cached spare */
double dr_rng_normal(dr_rng *r);

/* exact draw from N(mu, sigma^2) truncated to [a, b] (a may be -INFINITY, b INFINITY),
 * by rejection (Robert 1995, "Simulation of truncated normal variables"): plain normal
 * rejection when [a,b] holds the mode and is wide, uniform-proposal rejection for narrow
 * intervals, translated-exponential proposal for tails. Requires a <= b and sigma >= 0
 * (asserted); sigma == 0 or a == b returns mu clamped into [a, b]. */
double dr_rng_truncnormal(dr_rng *r, double mu, double sigma, double a, double b);

#endif
