/* dispersion.h: campaign dispersions: parsing `dispersions:` entries and sampling them.
 *
 * One entry per config line `KEY: DIST(...)`, KEY any spec key (F, I, B, E, V kinds; for a
 * V key either the whole vector, each component drawn independently, or one component
 * `KEY.x|.y|.z`), or the campaign-only key `rig.mass_scale` (multiplies every mass key,
 * i.e. every F key whose unit is kg; inertias follow because the rig computes them from
 * the masses). Distributions: one row each of DR_DISPERSION_KINDS below, e.g.
 * `uniform(-3, 3)`, `choice([off, roll_pitch])`.
 * I keys round the drawn value to the nearest integer; E and B keys take choice/constant only.
 *
 * Dimensions: every dispersed scalar (a V key counts 3) is one dimension, numbered in the
 * order of the config; dimension d becomes the /trials column dr_disp_column(d)
 * ("p_" + key with '.' -> '_', e.g. p_release_omega_x). Entries apply in config order, so
 * `rig.mass_scale` scales the masses as set so far.
 *
 * Sampling draw k uses only dr_rng_make(seed, k, DR_RNG_STREAM_DISPERSION), the dimensions
 * in order, each through its kind's draw (random: uniform and plusminus 1 draw,
 * normal/truncnormal dr_rng_truncnormal, choice dr_rng_below, constant none). Latin
 * hypercube: dimension d of draw k takes the stratum perm_d[k] of dr_lhs_strata(seed, d,
 * n_draws) and u = dr_lhs_u(stratum, n, U) with one uniform U per dimension of a stratified
 * kind from the same per-draw stream, mapped through the kind's inverse CDF (choice: option
 * floor(u * n_options), so strata map evenly onto the options).
 * Everything is a pure function of (set, seed, n_draws, k): any draw replays alone. */
#ifndef DR_DISPERSION_H
#define DR_DISPERSION_H
#include "dr_rc.h"
#include <stddef.h>
#include <stdint.h>

#include "spec.h"

#define DR_DISP_MAX 64         /* dispersion entries per campaign */
#define DR_DISP_MAX_CHOICES 64 /* options of one choice() */
#define DR_DISP_MASS_SCALE "rig.mass_scale"
/* the dispersion key nearest to a misspelled one (a spec key, KEY.x|.y|.z of a vector, or
 * DR_DISP_MASS_SCALE; buf holds a component name), or NULL when none is close */
const char *dr_disp_nearest_key(const char *key, char *buf, size_t len);

/* Distribution kinds, one row each. Everything else is generated from this list: the
 * dr_dist_kind enum, the names the parser knows, argument counts and the usage text of its
 * errors, and the table dispersion.c parses and samples through, whose functions are named
 * after the row (a missing one fails to compile):
 *   check_NAME  parses and checks the arguments against the key's range into p, lo, hi
 *   ppf_NAME    inverse CDF at u in [0, 1) (Latin hypercube, Saltelli, dr_disp_value_at)
 *   draw_NAME   random sampling from the draw's stream
 *   X(ID, name, nargs, args, continuous, stratified, doc)
 * nargs       argument count; -1: a [list] of one or more
 * args        the arguments as error messages spell them
 * continuous  1: samples a real range (refused for enum and boolean keys)
 * stratified  1: takes one uniform per draw in Latin-hypercube sampling; 0: its value
 *             needs no random number and its draw takes none */
#define DR_DISPERSION_KINDS(X)                                                                     \
  X(UNIFORM, uniform, 2, "a, b", 1, 1, "a < b, [a, b] inside the key's range")                      \
  X(NORMAL, normal, 2, "mu, sigma", 1, 1,                                                           \
    "sigma > 0; mu +- 6 sigma inside the key's range (the draw is confined to that range, which "  \
    "never binds in practice)")                                                                     \
  X(TRUNCNORMAL, truncnormal, 4, "mu, sigma, a, b", 1, 1,                                           \
    "exact truncated normal on [a, b], a < b, inside the key's range")                              \
  X(CHOICE, choice, -1, "[v1, v2, ...]", 0, 1,                                                      \
    "equally likely options (enum keys take names, bools true|false)")                              \
  X(CONSTANT, constant, 1, "v", 0, 0, "always v")                                                   \
  X(PLUSMINUS, plusminus, 2, "a, b", 1, 1,                                                          \
    "+-U(a, b): magnitude uniform on [a, b] (0 <= a < b), sign + or - equally likely (e.g. a 2-3 "  \
    "deg perturbation either way)")

#define DR_DIST_ENUM(ID, name, nargs, args, continuous, stratified, doc) DR_DIST_##ID,
typedef enum { DR_DISPERSION_KINDS(DR_DIST_ENUM) DR_DIST_COUNT } dr_dist_kind;
#undef DR_DIST_ENUM

/* name of a kind ("uniform"); kind must be < DR_DIST_COUNT */
const char *dr_dist_name(int kind);

typedef enum { DR_SAMPLING_RANDOM = 0, DR_SAMPLING_LHS = 1, DR_SAMPLING_SALTELLI = 2 } dr_sampling;
#define DR_SAMPLING_CHOICES "random|lhs|saltelli" /* campaign.sampling names, in dr_sampling order */

typedef struct dr_dispersion {
  char key[128];               /* as written, without "dispersions." */
  char text[256];              /* distribution text as written, e.g. "uniform(-3, 3)" */
  char source[300];            /* "FILE:LINE" */
  const dr_spec_key *spec_key; /* NULL for rig.mass_scale */
  int comp;                    /* V component 0..2 for KEY.x/.y/.z, -1 otherwise */
  int ndim;                    /* 3 for a whole V key, else 1 */
  int dim0;                    /* first dimension of this entry */
  int kind;                    /* dr_dist_kind */
  double p[4];                 /* numeric arguments in the order of the kind's args (unit of the key) */
  double lo, hi;               /* sampling bounds: the key's range (normal), [a, b] (truncnormal) */
  int nchoice;
  double choice[DR_DISP_MAX_CHOICES]; /* options as field values (enum index, 0/1, number) */
} dr_dispersion;

typedef struct dr_disp_set {
  int n;
  int ndims;
  dr_dispersion d[DR_DISP_MAX];
} dr_disp_set;

void dr_disp_init(dr_disp_set *s);

/* adds (or, for a key already present, replaces in place: a later file overrides an
 * included one) the entry `key: text` read at source "FILE:LINE". Errors name
 * "FILE:LINE: dispersions.KEY: ..." (unknown key, unknown distribution, a >= b,
 * sigma <= 0, values out of the key's range, bad choice option). DR_OK, or DR_BAD_INPUT
 * with err. */
dr_rc dr_disp_add(dr_disp_set *s, const char *key, const char *text, const char *source, char *err,
                  size_t errlen);

/* the dispersion entry and component of dimension dim */
const dr_dispersion *dr_disp_of_dim(const dr_disp_set *s, int dim, int *comp);
/* column name of dimension dim ("p_release_omega_x"), and its unit */
void dr_disp_column(const dr_disp_set *s, int dim, char *name, size_t namelen, const char **unit);
/* 1 if key (a spec key, e.g. "controller.mode") is dispersed in whole or part */
int dr_disp_has_key(const dr_disp_set *s, const char *key);

/* Latin-hypercube plan: the strata permutation of every dimension for n_draws draws */
typedef struct dr_disp_lhs {
  size_t n_draws;
  int ndims;
  size_t *perm; /* ndims x n_draws */
} dr_disp_lhs;
/* DR_OK, DR_FAIL out of memory */
dr_rc dr_disp_lhs_init(dr_disp_lhs *l, const dr_disp_set *s, uint64_t seed, size_t n_draws);
void dr_disp_lhs_free(dr_disp_lhs *l);

/* values[0..ndims-1] of draw `draw` (lhs NULL: random sampling). I/E/B dimensions give
 * integral values. */
void dr_disp_sample(const dr_disp_set *s, const dr_disp_lhs *lhs, uint64_t seed, uint64_t draw,
                    double *values);
/* Saltelli (2010) design for Sobol indices, N base rows and d = s->ndims dimensions:
 * N (d + 2) draws, draw k = i (d + 2) + j of base row i = k / (d + 2):
 *   j = 0      row i of matrix A
 *   j = 1      row i of matrix B
 *   j = 2 + m  row i of AB_m: A with column m taken from B (m = 0..d-1)
 * A and B hold uniforms u from dr_rng_make(seed, i, DR_DISP_STREAM_SALTELLI) (draws 0..d-1
 * for A, d..2d-1 for B) mapped through each dimension's inverse CDF as in Latin-hypercube
 * sampling (choice: option floor(u n)). A prefix of whole base rows is a complete smaller
 * design, so a campaign cut short still gives indices from its first rows. */
#define DR_DISP_STREAM_SALTELLI 0xFFFE
int dr_disp_saltelli_block(const dr_disp_set *s); /* d + 2 */
void dr_disp_sample_saltelli(const dr_disp_set *s, uint64_t seed, uint64_t draw, double *values);

/* value of dimension dim at u in [0, 1) through its inverse CDF (rounded for I/E/B keys) */
double dr_disp_value_at(const dr_disp_set *s, int dim, double u);

/* puts the values into spec, entries in config order (dr_spec_put; mass scale multiplies) */
void dr_disp_apply(const dr_disp_set *s, const double *values, dr_spec *spec);

/* inverse standard normal CDF, 0 < p < 1 (Acklam's rational approximation refined by one
 * Halley step on erfc: |error| ~ 1e-15) */
double dr_norm_ppf(double p);

#endif
