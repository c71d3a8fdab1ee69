/* test_noalloc.c: no allocation per step (issue 13). This executable counts every malloc /
 * calloc / realloc of the process (its own definitions take precedence over glibc's for the
 * whole process, Bullet and libstdc++'s operator new included) while dr_step runs whole trials:
 * device off and on, a side landing, the stage lock on and off, in a new world and in a
 * reused one (a campaign thread's dr_workspace). What allocates is Bullet when a body joins its
 * world (the ground near touchdown, the locked body at each lock and the three bodies back at
 * each unlock): the broadphase proxy and its tree nodes, and for each new ground pair the
 * compound algorithm's child array (its manifold array lives in the algorithm: none); in a
 * reused world 38 (device off) to 85 (device on, more locks) a trial, and 79-130 in a new one
 * (48 with the lock off). The
 * count must not grow with the number of steps: the same drop run 1.9 s longer at rest
 * allocates no more. Not built with the sanitizers, which bring their own allocator. */
#define _GNU_SOURCE
#include <stddef.h>
#include <stdio.h>

#include "dr_test.h"
#include "sim.h"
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
 * *steps its steps */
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
  ENSURE(steps > 1000 && s.nfine > 0 && s.ncoast > 0);
  ENSURE(n_alloc < 400); /* a few per body joining the world, not one per step */
  dr_state_free(&s);
  free(m);
  *steps_out = steps;
  return n_alloc;
}

static void no_allocation_per_step(void) {
  const char *off[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5"};
  const char *longer[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "sim.rest_time=2.0"};
  const char *on[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "controller.mode=roll_pitch"};
  const char *side[] = {"aero.enabled=true", "release.height=5", "release.roll=60", "release.pitch=20"};
  const char *nolock[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "sim.stage_lock=false"};
  long n0, n1, k;
  long a0 = trial_allocations("15 m, device off", off, TU_N(off), NULL, &n0);
  long a1 = trial_allocations("the same, 1.9 s longer at rest (sim.rest_time 2)", longer, TU_N(longer), NULL, &n1);
  ENSURE(n1 > n0 + 1500);
  ENSURE(a1 <= a0); /* the extra steps at rest allocate nothing */
  trial_allocations("15 m, device on", on, TU_N(on), NULL, &k);
  trial_allocations("5 m side landing", side, TU_N(side), NULL, &k);
  trial_allocations("15 m, stage lock off", nolock, TU_N(nolock), NULL, &k);
  /* a campaign thread's world (dr_workspace): after its first trial, what a trial's steps
     allocate is what Bullet frees and makes again when a body joins (see the header) */
  dr_model *m = tu_model(off, TU_N(off));
  dr_workspace ws = {NULL};
  dr_result r;
  char err[256];
  ENSURE(dr_trial_run_ws(m, 1, 0, &r, NULL, &ws, err, sizeof err) == 0 && ws.phys);
  free(m);
  long a2 = trial_allocations("15 m, device off", off, TU_N(off), ws.phys, &k);
  ENSURE(k == n0 && a2 <= a0);
  trial_allocations("15 m, device on", on, TU_N(on), ws.phys, &k);
  dr_workspace_free(&ws);
}

int main(void) {
  RUN_TEST(no_allocation_per_step);
  return TEST_SUMMARY();
}
