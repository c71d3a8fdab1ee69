// phys_internal.h: the Bullet shim's own types, shared by src/physics/*.cpp (C++ only; the rest
// of droprig sees phys.h alone). phys_world.cpp: the world and the C API; phys_contact.cpp: the
// ground contact law and the slider end stops; phys_lock.cpp: the rigid stage lock;
// phys_diag.cpp: the solver diagnostic, timing and the bench's bare world.
#ifndef DR_PHYS_INTERNAL_H
#define DR_PHYS_INTERNAL_H
#include "phys.h"

#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace {
constexpr int kMaxBodies = 8;
// Bullet's arrays that a step fills (solver rows, manifolds, pairs) start at one or two
// elements and double when full. A new world reserves them at its creation for what a rig can
// need, so that its first trial does not grow them inside dr_step: every part (at most
// DR_MAX_PARTS, 24, in all bodies) touching the ground at once with a manifold's four points,
// two friction rows a point (SOLVER_USE_2_FRICTION_DIRECTIONS), and per joint a slider's or
// hinge's at most 6 rows plus its two end stops. These are sizes, not limits: an array that
// runs out grows as Bullet's does.
constexpr int kMaxManifolds = 32;
constexpr int kMaxContacts = 4 * kMaxManifolds;
constexpr int kMaxConstraints = 3 * kMaxBodies;  // a joint and its two end stops per joint
constexpr int kMaxJointRows = 8 * kMaxBodies;
constexpr int kGroupGround = 1, kGroupVehicle = 2;
// vehicle shapes are small (5 mm arms): a tiny margin keeps their geometry exact
constexpr btScalar kMargin = btScalar(0.0005);

inline btVector3 V(const double a[3]) { return btVector3(btScalar(a[0]), btScalar(a[1]), btScalar(a[2])); }
inline btMatrix3x3 M(const double r[9]) {
  return btMatrix3x3(btScalar(r[0]), btScalar(r[1]), btScalar(r[2]), btScalar(r[3]), btScalar(r[4]),
                     btScalar(r[5]), btScalar(r[6]), btScalar(r[7]), btScalar(r[8]));
}
inline void out3(double o[3], const btVector3 &v) { o[0] = v.x(); o[1] = v.y(); o[2] = v.z(); }
}  // namespace

// A compliant end stop of a slider: one unilateral row along the slider axis. Law: a
// Kelvin-Voigt stop, F = k x + c dx/dt for depth x > 0 beyond lo or hi, pushing only, integrated
// by backward Euler over the step h: with D the effective mass of the relative motion (the
// caller's reduced mass of everything on either side of the joint; the row's own mass would
// leave out what rides on the carriage through the other joint) and w0 the separating speed
// before the step, the end-of-step values x' = x - h w', w' = w0 + lambda / D satisfy
//   lambda = h (k x' - c w')  =>  lambda = (h k x - (h^2 k + h c) w0) / (1 + (h^2 k + h c) / D),
// and where that would leave x' < 0 (the damper pulling the carriage short of the stop) the
// impulse only brings it to the stop (x' = 0). Backward Euler and an inelastic arrival cannot
// create energy. Bullet folds a joint row's cfm into its iteration without the effective mass
// (its Gauss-Seidel diverges for cfm >= 1), so the row carries cfm = 0 and the law as its velocity
// target: w' = lambda / D + w0. The force acts on both bodies through one point of the axis, so
// it exerts no couple. The row joins the solve when the carriage would pass a stop within the
// step (predicted from the current rate), so a fast carriage cannot skip the first step of
// contact.
struct EndStop : public btTypedConstraint {
  btSliderConstraint *slider;
  dr_phys_stop_def def;
  const double *step_h;  // the step being taken (owned by dr_phys)
  int side = 0;          // +1 at hi, -1 at lo, 0 free
  EndStop(btRigidBody &a, btRigidBody &b, btSliderConstraint *s, const dr_phys_stop_def &d, const double *h)
      : btTypedConstraint(CONTACT_CONSTRAINT_TYPE, a, b), slider(s), def(d), step_h(h) {}
  // velocity of body b's material point at r (from its CoM), with this step's external impulses,
  // as the solver sees it
  static btVector3 point_vel(const btRigidBody &b, const btVector3 &r, double h);
  double pos = 0, rate = 0;  // m, m/s: slider coordinate of B and its rate
  btVector3 P, ax;
  void measure();
  void getInfo1(btConstraintInfo1 *info) override;
  void getInfo2(btConstraintInfo2 *info) override;
  void setParam(int, btScalar, int) override {}
  btScalar getParam(int, int) const override { return 0; }
};

// The ground contact law belongs to a part, not to Bullet's manifold points: a flat face (a
// motor bell, a box) gets up to 4 points and an edge 1-2, and a spring per point made the same
// part twice as stiff on its face. After collision detection, before the solve, every ground
// point of a part (same body, same compound child) gets the share w_i = max(x_i, eps) / sum_j
// max(x_j, eps) of the part's stiffness k and damping c (x_i its depth), so the part feels
// F = k sum w_i x_i + c sum w_i v_i: k x + c v when its points are equally deep, whatever their
// number, and continuous when a point joins at zero depth. Hunt-Crossley: point i's damping is
// lambda x_i w_i. Each point is solved as Bullet's implicit spring-damper, ERP = h k_i / (h k_i
// + c_i), CFM = 1 / (h k_i + c_i).
//
// A part may carry its own spring in series with the ground's (a landing-gear leg, phys.h's
// dr_phys_part_law): point i's depth x_i gives, through dr_phys_part_law_eval, the equivalent
// spring k (series while the leg strokes, the ground's alone on the hard stop) and the depth xe
// it acts over (x_i, or x_i - stroke on the stop). The solver reads a point's depth from its
// distance, so a point on the stop has its distance set to -xe for the solve and restored after
// it (contacts, loads and the energy audit see the geometric depth). A broken part's points are
// removed from the manifold before the solve: the part carries nothing.
struct ContactLaw {
  const btCollisionObject *ground = nullptr;
  bool hunt_crossley = false;
  double stiffness = 0, damping = 0, hc_lambda = 0;  // per part
  const double *step_h = nullptr;
  std::vector<std::vector<dr_phys_part_law>> parts;  // per body (user index), per child; empty: rigid
  // a stroking part's massless node (phys_leg.cpp), per body, per child as parts
  struct LegNode {
    double d = 0, d_before = 0;  // m, the node's travel along the contact normal after the last step and before it
    double c = 1, c_before = 1;  // |cos| of the leg's axis to the normal for them
    // this step's solve: the part's points and their depth shares, its depth and affine force
    int n = 0;
    btManifoldPoint *pt[MANIFOLD_CACHE_SIZE];
    double w[MANIFOLD_CACHE_SIZE];
    const btCollisionObject *veh = nullptr;
    bool veh0 = false, stop = false;
    double X0 = 0, A = 0, B = 0, cg = 0;
  };
  std::vector<std::vector<LegNode>> nodes;
  LegNode *node_of(const btCollisionObject *veh, int child) {
    int b = veh->getUserIndex();
    if (veh == locked) {
      if (child < 0 || size_t(child) >= locked_map->size()) return nullptr;
      b = (*locked_map)[size_t(child)].first;
      child = (*locked_map)[size_t(child)].second;
    }
    if (b < 0 || size_t(b) >= nodes.size() || child < 0 || size_t(child) >= nodes[size_t(b)].size()) return nullptr;
    return &nodes[size_t(b)][size_t(child)];
  }
  std::vector<std::pair<btManifoldPoint *, btScalar>> moved;  // distances changed for the solve
  // the locked body (dr_phys_lock_bodies): its child i is child map[i].second of body map[i].first
  const btCollisionObject *locked = nullptr;
  const std::vector<std::pair<int, int>> *locked_map = nullptr;
  const dr_phys_part_law *law_of(const btCollisionObject *veh, int child) const {
    if (veh == locked) {
      if (child < 0 || size_t(child) >= locked_map->size()) return nullptr;
      const std::pair<int, int> &bc = (*locked_map)[size_t(child)];
      return law_at(bc.first, bc.second);
    }
    return law_at(veh->getUserIndex(), child);
  }
  const dr_phys_part_law *law_at(int b, int child) const {
    if (b < 0 || size_t(b) >= parts.size() || child < 0 || size_t(child) >= parts[size_t(b)].size()) return nullptr;
    const dr_phys_part_law *l = &parts[size_t(b)][size_t(child)];
    return l->stiffness > 0 || l->broken ? l : nullptr;
  }
};

// the massless leg nodes (phys_leg.cpp): before the solve, the affine force F = A + B v of a
// stroking part's points (v: approach speed at the end of the step); after it, the nodes' step
void leg_prepare(ContactLaw &law, btPersistentManifold *pm, bool veh0, const btCollisionObject *veh, double h);
void leg_point(const ContactLaw::LegNode &node, double w, double h, double *k, double *c, double *xe);
void leg_nodes_update(ContactLaw &law, double h);

class LawWorld : public btDiscreteDynamicsWorld {
 public:
  ContactLaw law;
  LawWorld(btDispatcher *d, btBroadphaseInterface *bp, btConstraintSolver *s, btCollisionConfiguration *c)
      : btDiscreteDynamicsWorld(d, bp, s, c) {  // the step's arrays at their size (kMaxManifolds above)
    m_sortedConstraints.reserve(kMaxConstraints);
    m_constraints.reserve(kMaxConstraints);
    m_collisionObjects.reserve(kMaxBodies + 2);  // the bodies, the locked body, the ground
    m_nonStaticRigidBodies.reserve(kMaxBodies + 1);
    getSimulationIslandManager()->getUnionFind().allocate(kMaxBodies + 2);
    // only moving bodies' AABBs are updated each step: the static ground's changes only when
    // dr_phys_shift moves it, which updates it there (else Bullet recomputes it and hands it to
    // the broadphase every step: -0.36 M instructions a trial, bit-identical)
    setForceUpdateAllAabbs(false);
    law.moved.reserve(kMaxContacts);
  }
  void solveConstraints(btContactSolverInfo &info) override {
    if (law.ground) share_part_law();
    btDiscreteDynamicsWorld::solveConstraints(info);
    if (law.ground && !law.nodes.empty()) leg_nodes_update(law, *law.step_h);  // no ground: nothing strokes
    for (auto &m : law.moved) m.first->m_distance1 = m.second;
    law.moved.clear();
  }

 private:
  void share_part_law();
};

// The vehicle's bodies as one rigid body (dr_phys_lock_bodies): one compound of every body's
// shapes in its principal axes, the total mass and inertia about the common CoM.
struct Locked {
  btCompoundShape *shape = nullptr;                 // children shared with the bodies' compounds
  btRigidBody *body = nullptr;
  std::vector<std::pair<int, int>> map;             // child -> (body, child of that body)
  btTransform off[kMaxBodies];                      // each body's CoM frame in the locked body's frame
  btVector3 F[kMaxBodies], T[kMaxBodies];           // N, N m applied per body this step
  btVector3 v_before[kMaxBodies];                   // m/s, each body's CoM velocity before the step
  btTransform t_before;                             // the locked body's pose before the step
  double joint_force[kMaxBodies];                   // N, per joint: axial force it carried in the last step
  bool side[kMaxBodies][kMaxBodies];                // per slider: the bodies on its B side (B and what rides on it)
  bool on = false;
  long steps = 0, redone = 0;                       // locked steps taken; of them redone unlocked
  double tolerance = 0;                             // m/s, the solver's stopping tolerance while locked
  // as constructed; the arrays need nothing: lock_prepare writes side, each lock off, F, T and
  // joint_force, each locked step t_before and v_before, before any of them is read
  void reset() {
    shape = nullptr;
    body = nullptr;
    map.clear();
    on = false;
    steps = redone = 0;
    tolerance = 0;
  }
};

// Bullet's solver with a read-only convergence diagnostic (dr_phys_set_diagnostics, droprig
// bench): after the last iteration of a step with contacts, how far one more iteration would
// still move each row, as a velocity (m/s): the row's next update, clamped to its limits as the
// solver would, over its jacobian diagonal. The largest per kind of row goes into decade bins.
// It only reads the solver's rows and bodies, so a diagnosed run is bit-identical to one
// without (test_lock checks it).
class DrSolver : public btSequentialImpulseConstraintSolver {
 public:
  DrSolver() {  // the step's arrays at their size (kMaxManifolds above)
    m_tmpSolverBodyPool.reserve(kMaxBodies + 2);  // the bodies, the ground's fixed body
    m_tmpSolverContactConstraintPool.reserve(kMaxContacts);
    m_orderTmpConstraintPool.reserve(kMaxContacts);
    m_tmpSolverContactFrictionConstraintPool.reserve(2 * kMaxContacts);
    m_orderFrictionConstraintPool.reserve(2 * kMaxContacts);
    m_tmpSolverNonContactConstraintPool.reserve(kMaxJointRows);
    m_orderNonContactConstraintPool.reserve(kMaxJointRows);
    m_tmpConstraintSizesPool.reserve(kMaxConstraints);
  }
  bool diagnose = false;
  bool locked_step = false;  // set by step_once: which counts the step goes to
  long conv[2][3][DR_PHYS_CONV_BINS] = {};
  long conv_steps[2] = {0, 0};
  btScalar solveGroupCacheFriendlyFinish(btCollisionObject **bodies, int nb, const btContactSolverInfo &info) override;

 private:
  double next_change(const btSolverConstraint &c) const;
};

// Bullet's dispatcher with its manifold list at its size (kMaxManifolds, see the top)
struct DrDispatcher : btCollisionDispatcher {
  explicit DrDispatcher(btCollisionConfiguration *c) : btCollisionDispatcher(c) { m_manifoldsPtr.reserve(kMaxManifolds); }
};

// The ground plane with a finite AABB: the half-space below a slab top kGroundSlab above the
// surface. Bullet gives a plane an infinite AABB, so the compound-vs-plane algorithm ran the
// convex-plane test on every child of the frame on every step near the ground; with this AABB
// a child whose AABB lies above the slab top is skipped (ProcessChildShape's AABB test) and its
// child algorithm freed. No force changes: such a child is further from
// the surface than any manifold's contact breaking threshold (gContactBreakingThreshold times
// the child's bounding radius, < kGroundSlab for parts under 1 m), so the convex-plane test
// adds no point and the refresh drops the ones it had. The manifolds' order in the solve does
// change (freed and re-made), so a trial moves at rounding level and, in a chaotic rocking,
// sometimes further (freefall-15m: same impulse and tip-over, 3537 vs 3546 steps). Transforms with a rotation (Bullet's
// tree query in a compound's frame; not taken for the flat compound) get the infinite AABB.
constexpr btScalar kGroundSlab = btScalar(0.05);  // m
class GroundPlaneShape : public btStaticPlaneShape {
 public:
  GroundPlaneShape() : btStaticPlaneShape(btVector3(0, 0, 1), 0) {}
  void getAabb(const btTransform &t, btVector3 &aabbMin, btVector3 &aabbMax) const override;
};

// body b's CoM frame and the velocity of a world point while the bodies are locked (phys_lock.cpp)
btTransform locked_pose(const dr_phys *p, int b);
btVector3 locked_velocity(const dr_phys *p, const btVector3 &at);
// while locked: the axial force each slider carried over the step h (phys_lock.cpp)
void locked_joint_forces(dr_phys *p, double h);
// a vehicle body (one of the rig's, or the locked one): mass, principal inertia, its compound (phys_world.cpp)
btRigidBody *new_vehicle_body(double mass, const btVector3 &inertia, btCollisionShape *shape, const btTransform &start);
// a body's pose and velocities, the interpolation ones too (phys_world.cpp)
void set_motion(btRigidBody *b, const btTransform &t, const btVector3 &v, const btVector3 &w);
// the bodies in the world: the locked one, or the rig's (phys_world.cpp)
btRigidBody *const *active_bodies(const dr_phys *p, size_t *n);
// impulse of a ground contact point on the vehicle over the last step (phys_contact.cpp)
btVector3 vehicle_impulse(const btManifoldPoint &pt, bool veh0);
// Bullet's allocator hook, installed once (phys_alloc.cpp); _reserve also gives the calling
// thread its arena with room for a world (at a world's creation or reset, never in a step)
void dr_phys_alloc_hook();
void dr_phys_alloc_reserve();
// Bullet's collision pools sized for one vehicle (phys_world.cpp)
btDefaultCollisionConstructionInfo small_pools();

// droprig's algorithm for a vehicle body (flat compound) against the ground plane, for the pair
// in either order (phys_ground.cpp); a compound it does not take goes to Bullet's (fallback)
struct GroundPairCreateFunc : btCollisionAlgorithmCreateFunc {
  btCollisionAlgorithmCreateFunc *fallback = nullptr;
  bool vehicle_first = true;
  btCollisionAlgorithm *CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo &ci, const btCollisionObjectWrapper *b0,
                                                 const btCollisionObjectWrapper *b1) override;
};
int ground_pair_algorithm_size();  // bytes, for the dispatcher's algorithm pool
// registers p's ground algorithms with its dispatcher (at creation)
void register_ground_algorithm(dr_phys *p);
// the ground points of a round part (cylinder, capsule; phys_rim.cpp) at pose `world` into its
// manifold through out; false (nothing done) for other shapes
bool add_rim_points(const btCollisionShape *shape, const btTransform &world, const btCollisionObjectWrapper *ground,
                    btPersistentManifold *manifold, btManifoldResult *out);

struct dr_phys {
  GroundPairCreateFunc ground_cp, ground_pc;  // before the dispatcher: they outlive it
  btDefaultCollisionConfiguration config{small_pools()};
  DrDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  DrSolver solver;
  LawWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<btCollisionShape *> shapes;
  std::vector<btRigidBody *> bodies;        // vehicle bodies, in insertion order
  std::vector<btTypedConstraint *> joints;
  std::vector<EndStop *> stops;           // compliant end stops, owned here
  std::vector<EndStop *> stop_of;         // per joint: its stops (nullptr: none)
  std::vector<btJointFeedback *> feedback;
  std::vector<btTypedConstraint *> constraints;  // joints and stops, in the order they joined the world
  std::vector<std::pair<int, int>> joint_bodies;  // per joint: body A, body B (-1: the world)
  Locked lock;
  btRigidBody *ground = nullptr;
  bool ground_in_world = false;
  bool timing = false;
  double step_h = 0.001;  // the step being taken (the callback needs it for ERP/CFM)
  double bullet_seconds = 0;
  dr_phys() { register_ground_algorithm(this); }
  ~dr_phys() { clear(); }
  // takes everything a trial added out of the world and frees it, leaving the world as a new
  // one (dr_phys_reset: a per-thread world reused for the next trial)
  void clear();
};

#endif
