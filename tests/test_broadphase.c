/* test_broadphase.c: the broadphase on fixed storage (src/physics/pool_broadphase.h, issue 13:
 * no allocation when a body joins or leaves the world inside dr_step) is Bullet's
 * btDbvtBroadphase step for step. dr_phys_check_broadphase runs random boxes through both side
 * by side: made, moved a little (Bullet's update of a moving leaf, the tree's incremental
 * optimisation), teleported, moved out of the resting tree, removed, the pairs computed (the
 * resting proxies moved to the fixed tree, the pair cleanup), with the pools reset when all are
 * gone. After every operation both trees must match node by node (shape, volumes to the bit,
 * the box of each leaf), as must the stage lists, the counters and the pairs in order, and the
 * pools must account for every proxy and node. Broken on purpose, the first seed fails: a new
 * leaf's parent given the old leaf's volume alone (no merge) at operation 4, the volumes above a
 * removed leaf not refitted at 26, a proxy leaving the fixed tree not tested for pairs at 12;
 * a pooled node handed to Bullet's remove (which frees it) crashes. */
#include <stdio.h>

#include "dr_test.h"
#include "physics/phys.h"

static void pooled_broadphase_is_bullets(void) {
  const uint64_t seeds[] = {1, 2, 0x5eed};
  for (int i = 0; i < 3; i++) {
    char msg[160];
    long ops = 100000;
    long done = dr_phys_check_broadphase(seeds[i], ops, msg, sizeof msg);
    fprintf(stderr, "   seed %llu: %s\n", (unsigned long long)seeds[i], msg);
    ENSURE(done == ops);
  }
}

int main(void) {
  RUN_TEST(pooled_broadphase_is_bullets);
  return TEST_SUMMARY();
}
