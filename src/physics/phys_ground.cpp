// phys_ground.cpp: droprig's collision algorithm for a vehicle body (a flat compound of parts)
// against the ground plane, registered with Bullet's dispatcher (registerCollisionCreateFunc)
// for the two orders of that pair.
//
// Why: Bullet's compound algorithm computes every child's world transform and AABB twice a step
// (once to test and run the child, once more to decide which child algorithms to free) and the
// plane's AABB once per child each time. For a vehicle above a plane most children are
// certainly clear of the ground, which one dot product per child shows: this algorithm skips
// them before computing anything else. Measured (callgrind, 40 paper-table3 trials):
// docs/bullet-hooks.md.
//
// What it keeps: the contacts of each part come from Bullet's own convex-against-plane
// algorithm (one per child, made through the dispatcher's findAlgorithm), and its choices are
// the ones that decide Bullet's results, so that these stay bit-identical: every child gets its
// algorithm (and so its manifold) when the pair is made, in child order; each step the
// manifolds that hold points are refreshed first, then every child whose AABB meets the
// ground's runs (made again if it had been freed), then the algorithms of the children whose
// AABB does not are freed. A child is "clear" by the exact AABB test of Bullet's shapes
// (getAabb, TestAabbAgainstAabb2), taken only where the cheap bound below cannot already tell.
// The order of manifolds in the dispatcher (made and freed) is the order the solver takes them,
// which is why the frees come after all children ran.
//
// Only Bullet's public API: btCollisionAlgorithm's virtuals, the dispatcher's findAlgorithm,
// allocateCollisionAlgorithm and freeCollisionAlgorithm, btManifoldResult's wrapper and manifold
// setters, the shapes' getAabb.
#include "phys_internal.h"

#include <LinearMath/btAabbUtil2.h>

#include "../dr_assert.h"

namespace {
constexpr int kMaxChildren = 32;  // a rig has at most DR_MAX_PARTS (24) parts in all its bodies
// m: a child is certainly clear when the bottom of its AABB bound lies this far above the top of
// the ground's AABB (rounding in Bullet's own AABB is far below it)
constexpr btScalar kClearSpare = btScalar(0.001);
constexpr int kManifoldBuf = 4;  // a convex-plane child has one manifold

class GroundPairAlgorithm : public btCollisionAlgorithm {
 public:
  GroundPairAlgorithm(const btCollisionAlgorithmConstructionInfo &ci, const btCollisionObjectWrapper *vehicle,
                      const btCollisionObjectWrapper *ground, bool vehicle_first)
      : btCollisionAlgorithm(ci), vehicle_first_(vehicle_first) {
    const btCompoundShape *cs = static_cast<const btCompoundShape *>(vehicle->getCollisionShape());
    n_ = cs->getNumChildShapes();
    btTransform id;
    id.setIdentity();
    for (int i = 0; i < n_; i++) {
      // the half extents of the child's own AABB about its origin, margin included
      btVector3 lo, hi;
      cs->getChildShape(i)->getAabb(id, lo, hi);
      half_[i] = hi.absolute();
      half_[i].setMax(lo.absolute());
      radius_[i] = half_[i].length();
      // the child's algorithm now, as for a pair Bullet makes (the transform is not read here)
      btCollisionObjectWrapper cw(vehicle, cs->getChildShape(i), vehicle->getCollisionObject(), vehicle->getWorldTransform(), -1, i);
      algo_[i] = m_dispatcher->findAlgorithm(&cw, ground, nullptr, BT_CONTACT_POINT_ALGORITHMS);
    }
    manifolds_.initializeFromBuffer(manifold_buf_, 0, kManifoldBuf);
  }
  ~GroundPairAlgorithm() override {
    for (int i = 0; i < n_; i++) release(i);
  }

  void processCollision(const btCollisionObjectWrapper *w0, const btCollisionObjectWrapper *w1, const btDispatcherInfo &info,
                        btManifoldResult *out) override {
    const btCollisionObjectWrapper *veh = vehicle_first_ ? w0 : w1, *gnd = vehicle_first_ ? w1 : w0;
    const btCompoundShape *cs = static_cast<const btCompoundShape *>(veh->getCollisionShape());
    DR_ASSERT(cs->getNumChildShapes() == n_);
    if (n_ == 0) return;
    // 1. the points kept from earlier steps, refreshed for the bodies' new poses
    for (int i = 0; i < n_; i++) {
      if (!algo_[i]) continue;
      manifolds_.resize(0);
      algo_[i]->getAllContactManifolds(manifolds_);
      for (int k = 0; k < manifolds_.size(); k++) {
        if (manifolds_[k]->getNumContacts() == 0) continue;
        out->setPersistentManifold(manifolds_[k]);
        out->refreshContactPoints();
        out->setPersistentManifold(nullptr);
      }
    }
    manifolds_.resize(0);
    // 2. the children whose AABB meets the ground's run
    const btTransform &T = veh->getWorldTransform();
    btVector3 gmin, gmax;
    gnd->getCollisionShape()->getAabb(gnd->getWorldTransform(), gmin, gmax);
    btScalar top = gmax.z() + kClearSpare;
    const btVector3 &up = T.getBasis()[2];  // world z in the vehicle's frame
    bool meets[kMaxChildren];
    for (int i = 0; i < n_; i++) {
      const btTransform &ct = cs->getChildTransform(i);
      // the lowest z of the child's AABB is its origin's z less sum_k |z . axis_k| half_k, which
      // is at least the origin's z less the half extents' length
      btScalar z = up.dot(ct.getOrigin()) + T.getOrigin().z();
      meets[i] = false;
      if (z - radius_[i] > top) continue;
      const btMatrix3x3 &B = ct.getBasis();
      btScalar reach = 0;
      for (int k = 0; k < 3; k++) reach += btFabs(up.x() * B[0][k] + up.y() * B[1][k] + up.z() * B[2][k]) * half_[i][k];
      if (z - reach > top) continue;
      btTransform world = T * ct;
      btVector3 cmin, cmax;
      cs->getChildShape(i)->getAabb(world, cmin, cmax);
      meets[i] = TestAabbAgainstAabb2(cmin, cmax, gmin, gmax);
      if (!meets[i]) continue;
      btCollisionObjectWrapper cw(veh, cs->getChildShape(i), veh->getCollisionObject(), world, -1, i);
      if (!algo_[i]) algo_[i] = m_dispatcher->findAlgorithm(&cw, gnd, nullptr, BT_CONTACT_POINT_ALGORITHMS);
      // the points carry the child index on the vehicle's side (dr_phys_contacts reads it)
      bool veh_is_0 = out->getBody0Internal() == veh->getCollisionObject();
      const btCollisionObjectWrapper *kept = veh_is_0 ? out->getBody0Wrap() : out->getBody1Wrap();
      if (veh_is_0) {
        out->setBody0Wrap(&cw);
        out->setShapeIdentifiersA(-1, i);
      } else {
        out->setBody1Wrap(&cw);
        out->setShapeIdentifiersB(-1, i);
      }
      if (!own_points(i, cs->getChildShape(i), world, gnd, out)) algo_[i]->processCollision(&cw, gnd, info, out);
      if (veh_is_0) out->setBody0Wrap(kept);
      else out->setBody1Wrap(kept);
    }
    // 3. the algorithms (and manifolds) of the children clear of the ground go, after all ran
    for (int i = 0; i < n_; i++)
      if (!meets[i]) release(i);
  }

  btScalar calculateTimeOfImpact(btCollisionObject *, btCollisionObject *, const btDispatcherInfo &, btManifoldResult *) override {
    return 1;  // no continuous collision: no droprig body has a CCD threshold
  }
  void getAllContactManifolds(btManifoldArray &out) override {
    for (int i = 0; i < n_; i++)
      if (algo_[i]) algo_[i]->getAllContactManifolds(out);
  }

 private:
  // a part's points of our own (boxes, cylinders, capsules: phys_rim.cpp) in child i's manifold
  bool own_points(int i, const btCollisionShape *shape, const btTransform &world, const btCollisionObjectWrapper *gnd,
                  btManifoldResult *out) {
    int type = shape->getShapeType();
    if (type != BOX_SHAPE_PROXYTYPE && type != CYLINDER_SHAPE_PROXYTYPE && type != CAPSULE_SHAPE_PROXYTYPE) return false;
    manifolds_.resize(0);
    algo_[i]->getAllContactManifolds(manifolds_);
    btPersistentManifold *m = manifolds_.size() ? manifolds_[0] : nullptr;
    manifolds_.resize(0);
    return add_rim_points(shape, world, gnd, m, out);
  }
  void release(int i) {
    if (!algo_[i]) return;
    algo_[i]->~btCollisionAlgorithm();
    m_dispatcher->freeCollisionAlgorithm(algo_[i]);
    algo_[i] = nullptr;
  }
  bool vehicle_first_;
  int n_ = 0;
  btCollisionAlgorithm *algo_[kMaxChildren] = {};
  btVector3 half_[kMaxChildren];   // m, each child's AABB half extents in its own frame
  btScalar radius_[kMaxChildren];  // m, |half_|
  btPersistentManifold *manifold_buf_[kManifoldBuf];
  btManifoldArray manifolds_;      // on manifold_buf_: refreshing allocates nothing
};

// a vehicle body this algorithm takes: a compound without an AABB tree, of at most kMaxChildren
bool takes(const btCollisionObjectWrapper *w) {
  const btCompoundShape *cs = static_cast<const btCompoundShape *>(w->getCollisionShape());
  return !cs->getDynamicAabbTree() && cs->getNumChildShapes() <= kMaxChildren;
}
}  // namespace

btCollisionAlgorithm *GroundPairCreateFunc::CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo &ci,
                                                                    const btCollisionObjectWrapper *b0,
                                                                    const btCollisionObjectWrapper *b1) {
  const btCollisionObjectWrapper *veh = vehicle_first ? b0 : b1, *gnd = vehicle_first ? b1 : b0;
  if (!takes(veh)) return fallback->CreateCollisionAlgorithm(ci, b0, b1);
  void *mem = ci.m_dispatcher1->allocateCollisionAlgorithm(int(sizeof(GroundPairAlgorithm)));
  return new (mem) GroundPairAlgorithm(ci, veh, gnd, vehicle_first);
}

int ground_pair_algorithm_size() { return int(sizeof(GroundPairAlgorithm)); }

void register_ground_algorithm(dr_phys *p) {
  const int C = COMPOUND_SHAPE_PROXYTYPE, P = STATIC_PLANE_PROXYTYPE;
  p->ground_cp.vehicle_first = true;
  p->ground_cp.fallback = p->config.getCollisionAlgorithmCreateFunc(C, P);
  p->ground_pc.vehicle_first = false;
  p->ground_pc.fallback = p->config.getCollisionAlgorithmCreateFunc(P, C);
  p->dispatcher.registerCollisionCreateFunc(C, P, &p->ground_cp);
  p->dispatcher.registerCollisionCreateFunc(P, C, &p->ground_pc);
}
