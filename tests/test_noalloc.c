/* test_noalloc.c: no allocation in the step loop (issue 13). This executable counts every
 * malloc / calloc / realloc of the process (its own definitions take precedence over glibc's
 * for the whole process, Bullet and libstdc++'s operator new included) while dr_step runs whole
 * trials: the nine kinds of trial of trial_kinds.h (device off and on, side and inverted
 * landings, breaking compliant gear, Hunt-Crossley ground, the stage lock off, fine sub-steps
 * throughout, a 2 m drop), each in a new world and in one reused world (a campaign thread's
 * dr_workspace) in both orders, and one drop run 1.9 s longer at rest. Every count must be
 * zero. What used to allocate is Bullet when a body joins its world inside dr_step (the ground
 * near touchdown, the locked body at each lock, the bodies back at each unlock: a broadphase
 * proxy and tree nodes, a compound algorithm's child array) and Bullet's arrays growing in a
 * world's first steps (solver rows, manifolds, islands, pairs); src/physics gives those
 * storage reserved when the world is made, through Bullet's allocator hooks (docs/bullet-hooks.md).
 * The counter itself is checked: a world's creation (outside dr_step) allocates.
 * Not built with the sanitizers, which bring their own allocator. */
#define _GNU_SOURCE
#include <stddef.h>
#include <stdio.h>

#include "dr_test.h"
#include "sim.h"
#include "trial_kinds.h"
#include "trial_util.h"

extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *p, size_t n);
static long n_alloc = 0;
static int counting = 0;
void *malloc(size_t n) {
  if (counting) n_alloc++;
  return __libc_malloc(n);
}
void *calloc(size_t n, size_t size) {
  if (counting) n_alloc++;
  return __libc_calloc(n, size);
}
void *realloc(void *p, size_t n) {
  if (counting) n_alloc++;
  return __libc_realloc(p, n);
}

/* allocations while dr_step runs the trial of sets (in world, reused, or NULL: a new one);
 * *steps_out its steps */
static long trial_allocations(const char *what, const char *const *sets, int n, dr_phys *world, long *steps_out) {
  dr_model *m = tu_model(sets, n);
  dr_state s;
  char err[256];
  ENSURE((world ? dr_state_init_reuse(m, &s, 1, 0, world, err, sizeof err) : dr_state_init(m, &s, 1, 0, err, sizeof err)) == 0);
  n_alloc = 0;
  counting = 1;
  long steps = 0;
  while (!dr_step(m, &s)) steps++;
  counting = 0;
  long locked = 0, redone = 0;
  dr_phys_lock_counts(s.phys, &locked, &redone);
  fprintf(stderr, "   %s%s: %ld steps (%ld fine, %ld coasted, %ld locked): %ld allocations\n", what,
          world ? " (reused world)" : "", steps, s.nfine, s.ncoast, locked, n_alloc);
  ENSURE(steps > 500 && s.nfine > 0);
  /* Bullet's blocks come from this thread's arena (src/physics/phys_alloc.cpp), none from malloc */
  dr_phys_alloc_info ai;
  dr_phys_alloc_stats(&ai);
  fprintf(stderr, "      Bullet's arena: %.0f kB in use of %.0f kB reserved, %ld blocks from malloc\n", ai.in_use / 1024,
          ai.reserved / 1024, ai.heap_blocks);
  ENSURE(ai.in_use > 0 && ai.in_use <= ai.reserved && ai.heap_blocks == 0);
  dr_state_free(&s);
  free(m);
  *steps_out = steps;
  return n_alloc;
}

static void no_allocation_in_the_step_loop(void) {
  long k, n0 = 0, n1;
  char what[64];
  for (int i = 0; i < TK_N; i++) {
    snprintf(what, sizeof what, "trial kind %d", i);
    ENSURE(trial_allocations(what, tk_sets[i], tk_nsets(i), NULL, &k) == 0);
    if (i == 0) n0 = k;
  }
  /* kind 0's drop 1.9 s longer at rest */
  const char *longer[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "sim.rest_time=2.0"};
  ENSURE(trial_allocations("the same, 1.9 s longer at rest (sim.rest_time 2)", longer, TU_N(longer), NULL, &n1) == 0);
  ENSURE(n1 > n0 + 1400);
  /* a campaign thread's world (dr_workspace), its first trial included, in both orders */
  dr_model *m = tu_model(tk_sets[0], tk_nsets(0));
  dr_workspace ws = {NULL};
  dr_result r;
  char err[256];
  ENSURE(dr_trial_run_ws(m, 1, 0, &r, NULL, &ws, err, sizeof err) == 0 && ws.phys);
  free(m);
  for (int pass = 0; pass < 2; pass++)
    for (int j = 0; j < TK_N; j++) {
      int i = pass ? TK_N - 1 - j : j;
      snprintf(what, sizeof what, "trial kind %d", i);
      ENSURE(trial_allocations(what, tk_sets[i], tk_nsets(i), ws.phys, &k) == 0);
    }
  dr_workspace_free(&ws);
  /* the counter sees allocations: making a world (outside dr_step) allocates */
  m = tu_model(tk_sets[0], tk_nsets(0));
  dr_state s;
  n_alloc = 0;
  counting = 1;
  ENSURE(dr_state_init(m, &s, 1, 0, err, sizeof err) == 0);
  counting = 0;
  fprintf(stderr, "   a new world: %ld allocations\n", n_alloc);
  ENSURE(n_alloc > 10);
  dr_state_free(&s);
  free(m);
}

int main(void) {
  RUN_TEST(no_allocation_in_the_step_loop);
  return TEST_SUMMARY();
}
