// island_solve.h: the constraint solve of Bullet's world step (Bullet 3.24's
// btDiscreteDynamicsWorld::solveConstraints, with btSimulationIslandManager's buildIslands and
// processIslands and the world's InplaceSolverIslandCallback) on arrays of its own, sized at
// construction.
//
// Why: Bullet's versions keep the step's lists of island manifolds, island bodies and batched
// bodies, manifolds and constraints in arrays that start empty and double as they fill, inside
// dr_step; they are private to Bullet's island manager or to a class in its .cpp, so they cannot
// be sized from outside. Here the same lists live in arrays reserved for what a rig can need
// (the sizes the caller gives; more would grow them as Bullet's do).
//
// What is Bullet's code, step for step: the same sort of the constraints by island, the same
// sleeping-state updates, the same manifolds kept and sorted (the same unstable quickSort, so
// the same order), the same islands batched into the same solveGroup calls with the same
// arguments. BT_PROFILE scopes are left out. test_bullet_mirrors checks that nine kinds of trial
// give the bits of Bullet's own code. Bullet 3.24 is under the zlib licence: altered copies,
// marked as such here.
#ifndef DR_ISLAND_SOLVE_H
#define DR_ISLAND_SOLVE_H

#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <btBulletDynamicsCommon.h>

class IslandSolve {
 public:
  IslandSolve(int max_bodies, int max_manifolds, int max_constraints) {
    island_manifolds_.reserve(max_manifolds);
    island_bodies_.reserve(max_bodies);
    batch_bodies_.reserve(max_bodies);
    batch_manifolds_.reserve(max_manifolds);
    batch_constraints_.reserve(max_constraints);
  }

  // btDiscreteDynamicsWorld::solveConstraints: constraints are the world's, sorted its array
  // for their copy sorted by island
  void solve(btCollisionWorld *world, btSimulationIslandManager *islands, btConstraintSolver *solver,
             const btAlignedObjectArray<btTypedConstraint *> &constraints, btAlignedObjectArray<btTypedConstraint *> &sorted,
             btContactSolverInfo &info, btIDebugDraw *debug) {
    sorted.resize(constraints.size());
    for (int i = 0; i < constraints.size(); i++) sorted[i] = constraints[i];
    sorted.quickSort(ConstraintOnIsland());
    // InplaceSolverIslandCallback::setup
    info_ = &info;
    sorted_ = constraints.size() ? &sorted[0] : 0;
    n_sorted_ = sorted.size();
    debug_ = debug;
    solver_ = solver;
    dispatcher_ = world->getDispatcher();  // the island callback's
    batch_bodies_.resize(0);
    batch_manifolds_.resize(0);
    batch_constraints_.resize(0);
    solver->prepareSolve(world->getNumCollisionObjects(), dispatcher_->getNumManifolds());
    build_islands(dispatcher_, world, islands);
    process_islands(dispatcher_, world, islands);
    process_batch();
    solver->allSolved(info, debug);
  }

 private:
  btAlignedObjectArray<btPersistentManifold *> island_manifolds_;  // the island manager's m_islandmanifold
  btAlignedObjectArray<btCollisionObject *> island_bodies_;         // its m_islandBodies
  btAlignedObjectArray<btCollisionObject *> batch_bodies_;          // the island callback's m_bodies
  btAlignedObjectArray<btPersistentManifold *> batch_manifolds_;    // its m_manifolds
  btAlignedObjectArray<btTypedConstraint *> batch_constraints_;     // its m_constraints
  btContactSolverInfo *info_ = nullptr;
  btTypedConstraint **sorted_ = nullptr;
  int n_sorted_ = 0;
  btIDebugDraw *debug_ = nullptr;
  btConstraintSolver *solver_ = nullptr;
  btDispatcher *dispatcher_ = nullptr;

  static int constraint_island(const btTypedConstraint *c) {  // btGetConstraintIslandId
    const btCollisionObject &a = c->getRigidBodyA();
    const btCollisionObject &b = c->getRigidBodyB();
    return a.getIslandTag() >= 0 ? a.getIslandTag() : b.getIslandTag();
  }
  struct ConstraintOnIsland {  // btSortConstraintOnIslandPredicate
    bool operator()(const btTypedConstraint *lhs, const btTypedConstraint *rhs) const {
      return constraint_island(lhs) < constraint_island(rhs);
    }
  };
  static int manifold_island(const btPersistentManifold *m) {  // getIslandId
    const btCollisionObject *a = static_cast<const btCollisionObject *>(m->getBody0());
    const btCollisionObject *b = static_cast<const btCollisionObject *>(m->getBody1());
    return a->getIslandTag() >= 0 ? a->getIslandTag() : b->getIslandTag();
  }
  struct ManifoldOnIsland {  // btPersistentManifoldSortPredicate
    bool operator()(const btPersistentManifold *lhs, const btPersistentManifold *rhs) const {
      return manifold_island(lhs) < manifold_island(rhs);
    }
  };
  struct ManifoldOnIslandDeterministic {  // btPersistentManifoldSortPredicateDeterministic
    bool operator()(const btPersistentManifold *lhs, const btPersistentManifold *rhs) const {
      return ((manifold_island(lhs) < manifold_island(rhs)) ||
              ((manifold_island(lhs) == manifold_island(rhs)) &&
               lhs->getBody0()->getBroadphaseHandle()->m_uniqueId < rhs->getBody0()->getBroadphaseHandle()->m_uniqueId) ||
              ((manifold_island(lhs) == manifold_island(rhs)) &&
               (lhs->getBody0()->getBroadphaseHandle()->m_uniqueId == rhs->getBody0()->getBroadphaseHandle()->m_uniqueId) &&
               (lhs->getBody1()->getBroadphaseHandle()->m_uniqueId < rhs->getBody1()->getBroadphaseHandle()->m_uniqueId)));
    }
  };

  // btSimulationIslandManager::buildIslands
  void build_islands(btDispatcher *dispatcher, btCollisionWorld *collisionWorld, btSimulationIslandManager *im) {
    btCollisionObjectArray &collisionObjects = collisionWorld->getCollisionObjectArray();
    island_manifolds_.resize(0);
    btUnionFind &uf = im->getUnionFind();
    uf.sortIslands();
    int numElem = uf.getNumElements();
    int endIslandIndex = 1;
    int startIslandIndex;
    // the sleeping state of the bodies, if all are sleeping
    for (startIslandIndex = 0; startIslandIndex < numElem; startIslandIndex = endIslandIndex) {
      int islandId = uf.getElement(startIslandIndex).m_id;
      for (endIslandIndex = startIslandIndex + 1; (endIslandIndex < numElem) && (uf.getElement(endIslandIndex).m_id == islandId);
           endIslandIndex++) {
      }
      bool allSleeping = true;
      for (int idx = startIslandIndex; idx < endIslandIndex; idx++) {
        int i = uf.getElement(idx).m_sz;
        btCollisionObject *colObj0 = collisionObjects[i];
        btAssert((colObj0->getIslandTag() == islandId) || (colObj0->getIslandTag() == -1));
        if (colObj0->getIslandTag() == islandId) {
          if (colObj0->getActivationState() == ACTIVE_TAG || colObj0->getActivationState() == DISABLE_DEACTIVATION) {
            allSleeping = false;
            break;
          }
        }
      }
      if (allSleeping) {
        for (int idx = startIslandIndex; idx < endIslandIndex; idx++) {
          int i = uf.getElement(idx).m_sz;
          btCollisionObject *colObj0 = collisionObjects[i];
          btAssert((colObj0->getIslandTag() == islandId) || (colObj0->getIslandTag() == -1));
          if (colObj0->getIslandTag() == islandId) colObj0->setActivationState(ISLAND_SLEEPING);
        }
      } else {
        for (int idx = startIslandIndex; idx < endIslandIndex; idx++) {
          int i = uf.getElement(idx).m_sz;
          btCollisionObject *colObj0 = collisionObjects[i];
          btAssert((colObj0->getIslandTag() == islandId) || (colObj0->getIslandTag() == -1));
          if (colObj0->getIslandTag() == islandId) {
            if (colObj0->getActivationState() == ISLAND_SLEEPING) {
              colObj0->setActivationState(WANTS_DEACTIVATION);
              colObj0->setDeactivationTime(0.f);
            }
          }
        }
      }
    }
    int maxNumManifolds = dispatcher->getNumManifolds();
    for (int i = 0; i < maxNumManifolds; i++) {
      btPersistentManifold *manifold = dispatcher->getManifoldByIndexInternal(i);
      if (collisionWorld->getDispatchInfo().m_deterministicOverlappingPairs) {
        if (manifold->getNumContacts() == 0) continue;
      }
      const btCollisionObject *colObj0 = static_cast<const btCollisionObject *>(manifold->getBody0());
      const btCollisionObject *colObj1 = static_cast<const btCollisionObject *>(manifold->getBody1());
      if (((colObj0) && colObj0->getActivationState() != ISLAND_SLEEPING) ||
          ((colObj1) && colObj1->getActivationState() != ISLAND_SLEEPING)) {
        // kinematic objects don't merge islands, but wake up all connected objects
        if (colObj0->isKinematicObject() && colObj0->getActivationState() != ISLAND_SLEEPING) {
          if (colObj0->hasContactResponse()) colObj1->activate();
        }
        if (colObj1->isKinematicObject() && colObj1->getActivationState() != ISLAND_SLEEPING) {
          if (colObj1->hasContactResponse()) colObj0->activate();
        }
        if (im->getSplitIslands()) {
          if (dispatcher->needsResponse(colObj0, colObj1)) island_manifolds_.push_back(manifold);
        }
      }
    }
  }

  // btSimulationIslandManager::processIslands
  void process_islands(btDispatcher *dispatcher, btCollisionWorld *collisionWorld, btSimulationIslandManager *im) {
    btCollisionObjectArray &collisionObjects = collisionWorld->getCollisionObjectArray();
    btUnionFind &uf = im->getUnionFind();
    int endIslandIndex = 1;
    int startIslandIndex;
    int numElem = uf.getNumElements();
    if (!im->getSplitIslands()) {
      btPersistentManifold **manifold = dispatcher->getInternalManifoldPointer();
      int maxNumManifolds = dispatcher->getNumManifolds();
      process_island(&collisionObjects[0], collisionObjects.size(), manifold, maxNumManifolds, -1);
      return;
    }
    int numManifolds = int(island_manifolds_.size());
    if (collisionWorld->getDispatchInfo().m_deterministicOverlappingPairs)
      island_manifolds_.quickSort(ManifoldOnIslandDeterministic());
    else
      island_manifolds_.quickSort(ManifoldOnIsland());
    int startManifoldIndex = 0;
    int endManifoldIndex = 1;
    // the islands, each to the solver unless all its objects sleep
    for (startIslandIndex = 0; startIslandIndex < numElem; startIslandIndex = endIslandIndex) {
      int islandId = uf.getElement(startIslandIndex).m_id;
      bool islandSleeping = true;
      for (endIslandIndex = startIslandIndex; (endIslandIndex < numElem) && (uf.getElement(endIslandIndex).m_id == islandId);
           endIslandIndex++) {
        int i = uf.getElement(endIslandIndex).m_sz;
        btCollisionObject *colObj0 = collisionObjects[i];
        island_bodies_.push_back(colObj0);
        if (colObj0->isActive()) islandSleeping = false;
      }
      // the island's contact manifolds
      int numIslandManifolds = 0;
      btPersistentManifold **startManifold = 0;
      if (startManifoldIndex < numManifolds) {
        int curIslandId = manifold_island(island_manifolds_[startManifoldIndex]);
        if (curIslandId == islandId) {
          startManifold = &island_manifolds_[startManifoldIndex];
          for (endManifoldIndex = startManifoldIndex + 1;
               (endManifoldIndex < numManifolds) && (islandId == manifold_island(island_manifolds_[endManifoldIndex]));
               endManifoldIndex++) {
          }
          numIslandManifolds = endManifoldIndex - startManifoldIndex;
        }
      }
      if (!islandSleeping) process_island(&island_bodies_[0], island_bodies_.size(), startManifold, numIslandManifolds, islandId);
      if (numIslandManifolds) startManifoldIndex = endManifoldIndex;
      island_bodies_.resize(0);
    }
  }

  // InplaceSolverIslandCallback::processIsland
  void process_island(btCollisionObject **bodies, int numBodies, btPersistentManifold **manifolds, int numManifolds,
                      int islandId) {
    if (islandId < 0) {  // islands not split: everything to the solver at once
      solver_->solveGroup(bodies, numBodies, manifolds, numManifolds, sorted_, n_sorted_, *info_, debug_, dispatcher_);
      return;
    }
    // the island's constraints (the sorted list holds them together)
    btTypedConstraint **startConstraint = 0;
    int numCurConstraints = 0;
    int i;
    for (i = 0; i < n_sorted_; i++) {
      if (constraint_island(sorted_[i]) == islandId) {
        startConstraint = &sorted_[i];
        break;
      }
    }
    for (; i < n_sorted_; i++)
      if (constraint_island(sorted_[i]) == islandId) numCurConstraints++;
    if (info_->m_minimumSolverBatchSize <= 1) {
      solver_->solveGroup(bodies, numBodies, manifolds, numManifolds, startConstraint, numCurConstraints, *info_, debug_,
                          dispatcher_);
    } else {
      for (i = 0; i < numBodies; i++) batch_bodies_.push_back(bodies[i]);
      for (i = 0; i < numManifolds; i++) batch_manifolds_.push_back(manifolds[i]);
      for (i = 0; i < numCurConstraints; i++) batch_constraints_.push_back(startConstraint[i]);
      if ((batch_constraints_.size() + batch_manifolds_.size()) > info_->m_minimumSolverBatchSize) process_batch();
    }
  }

  // InplaceSolverIslandCallback::processConstraints
  void process_batch() {
    btCollisionObject **bodies = batch_bodies_.size() ? &batch_bodies_[0] : 0;
    btPersistentManifold **manifold = batch_manifolds_.size() ? &batch_manifolds_[0] : 0;
    btTypedConstraint **constraints = batch_constraints_.size() ? &batch_constraints_[0] : 0;
    solver_->solveGroup(bodies, batch_bodies_.size(), manifold, batch_manifolds_.size(), constraints, batch_constraints_.size(),
                        *info_, debug_, dispatcher_);
    batch_bodies_.resize(0);
    batch_manifolds_.resize(0);
    batch_constraints_.resize(0);
  }
};

#endif
