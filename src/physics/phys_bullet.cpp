// phys_bullet.cpp: implementation of phys.h on Bullet 3.24 (Debian, single precision).
#include "phys.h"

#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include "../dr_assert.h"
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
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

btVector3 V(const double a[3]) { return btVector3(btScalar(a[0]), btScalar(a[1]), btScalar(a[2])); }
btMatrix3x3 M(const double r[9]) {
  return btMatrix3x3(btScalar(r[0]), btScalar(r[1]), btScalar(r[2]), btScalar(r[3]), btScalar(r[4]),
                     btScalar(r[5]), btScalar(r[6]), btScalar(r[7]), btScalar(r[8]));
}
void out3(double o[3], const btVector3 &v) { o[0] = v.x(); o[1] = v.y(); o[2] = v.z(); }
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
  static btVector3 point_vel(const btRigidBody &b, const btVector3 &r, double h) {
    btVector3 v = b.getLinearVelocity() + b.getTotalForce() * (b.getInvMass() * btScalar(h));
    btVector3 w = b.getAngularVelocity() + b.getInvInertiaTensorWorld() * b.getTotalTorque() * btScalar(h);
    return v + w.cross(r);
  }
  double pos = 0, rate = 0;  // m, m/s: slider coordinate of B and its rate
  btVector3 P, ax;
  void measure() {
    // the frames from the bodies directly: slider->calculateTransforms() here would overwrite the
    // depth that the slider's own getInfo1 left for its getInfo2 (its lever arms then go wrong and
    // the vehicle gains angular momentum: 8 % in 2 s, test_vacuum)
    btTransform trA = m_rbA.getCenterOfMassTransform() * slider->getFrameOffsetA();
    btTransform trB = m_rbB.getCenterOfMassTransform() * slider->getFrameOffsetB();
    ax = trA.getBasis().getColumn(0);
    P = trB.getOrigin();  // on the axis: one line of action
    pos = (trB.getOrigin() - trA.getOrigin()).dot(ax);
    double h = *step_h;
    rate = (point_vel(m_rbB, P - m_rbB.getCenterOfMassPosition(), h) -
            point_vel(m_rbA, P - m_rbA.getCenterOfMassPosition(), h)).dot(ax);
  }
  void getInfo1(btConstraintInfo1 *info) override {
    measure();
    double next = pos + *step_h * rate;
    side = (pos > def.hi || next > def.hi) ? 1 : ((pos < def.lo || next < def.lo) ? -1 : 0);
    info->m_numConstraintRows = side ? 1 : 0;
    info->nub = side ? 5 : 6;
  }
  void getInfo2(btConstraintInfo2 *info) override {
    btVector3 n = ax * btScalar(side);
    btVector3 rA = P - m_rbA.getCenterOfMassPosition(), rB = P - m_rbB.getCenterOfMassPosition();
    btVector3 aA = rA.cross(n), aB = rB.cross(n);
    for (int i = 0; i < 3; i++) {
      info->m_J1linearAxis[i] = n[i];
      info->m_J1angularAxis[i] = aA[i];
      info->m_J2linearAxis[i] = -n[i];
      info->m_J2angularAxis[i] = -aB[i];
    }
    double D = def.mass > 0 ? def.mass : 1.0 / (m_rbA.getInvMass() + m_rbB.getInvMass() + (m_rbA.getInvInertiaTensorWorld() * aA).dot(aA) +
                      (m_rbB.getInvInertiaTensorWorld() * aB).dot(aB));
    double h = *step_h, k = def.stiffness, c = def.damping;
    double x = side > 0 ? pos - def.hi : def.lo - pos;  // depth (negative: short of the stop)
    double w0 = -side * rate;                           // separating speed
    double s = h * h * k + h * c;
    double lambda = (h * k * x - s * w0) / (1.0 + s / D);
    double to_stop = D * (x / h - w0);  // the impulse that ends the step exactly at the stop
    if (x - h * (w0 + lambda / D) < 0) lambda = std::min(lambda, to_stop);
    if (lambda < 0) lambda = 0;
    info->m_constraintError[0] = btScalar(lambda / D + w0);
    info->cfm[0] = 0;
    info->m_lowerLimit[0] = 0;
    info->m_upperLimit[0] = SIMD_INFINITY;
  }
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
    law.moved.reserve(kMaxContacts);
  }
  void solveConstraints(btContactSolverInfo &info) override {
    if (law.ground) share_part_law();
    btDiscreteDynamicsWorld::solveConstraints(info);
    for (auto &m : law.moved) m.first->m_distance1 = m.second;
    law.moved.clear();
  }

 private:
  void share_part_law() {
    constexpr double kEps = DR_PHYS_SHARE_EPS;
    btDispatcher *d = getDispatcher();
    int nm = d->getNumManifolds();
    double h = *law.step_h;
    for (int m = 0; m < nm; m++) {
      btPersistentManifold *pm = d->getManifoldByIndexInternal(m);
      bool veh0 = pm->getBody1() == law.ground;
      if (!veh0 && pm->getBody0() != law.ground) continue;
      const btCollisionObject *veh = veh0 ? pm->getBody0() : pm->getBody1();
      if (!law.parts.empty())
        for (int i = pm->getNumContacts() - 1; i >= 0; i--) {
          const dr_phys_part_law *pl = law.law_of(veh, veh0 ? pm->getContactPoint(i).m_index0 : pm->getContactPoint(i).m_index1);
          if (pl && pl->broken) pm->removeContactPoint(i);
        }
      int n = pm->getNumContacts();
      double xe_of[MANIFOLD_CACHE_SIZE];
      // points of one part lie in one manifold (one vehicle body against the ground); group by child
      for (int i = 0; i < n; i++) {
        btManifoldPoint &pi = pm->getContactPoint(i);
        int child = veh0 ? pi.m_index0 : pi.m_index1;
        double sum = 0;
        for (int j = 0; j < n; j++) {
          const btManifoldPoint &pj = pm->getContactPoint(j);
          if ((veh0 ? pj.m_index0 : pj.m_index1) == child) sum += std::max(-double(pj.getDistance()), kEps);
        }
        double x = std::max(-double(pi.getDistance()), 0.0);
        double w = std::max(x, kEps) / sum;
        const dr_phys_part_law *pl = law.law_of(veh, child);
        double k, c, xe = x;
        if (!pl) {
          k = law.stiffness * w;
          c = (law.hunt_crossley ? law.hc_lambda * x : law.damping) * w;
        } else {
          double ke, d, e;
          dr_phys_part_law_eval(pl, law.stiffness, x, &ke, &xe, &d, &e);
          double xg = x - d;  // the ground's own depth
          double cg = law.hunt_crossley ? law.hc_lambda * xg : law.damping;
          bool stop = d >= pl->stroke;
          // while stroking each damper sees its spring's share of the motion (the quasi-static
          // split of the massless leg): cs = cg (ks/kg)^2 + cl (ks/kl)^2, exact when cl/kl = cg/kg
          double ks = law.stiffness * pl->stiffness / (law.stiffness + pl->stiffness);
          double rg = ks / law.stiffness, rl = ks / pl->stiffness;
          double cs = stop ? cg : cg * rg * rg + pl->damping * rl * rl;
          k = ke * w;
          c = cs * w;
        }
        xe_of[i] = xe;
        double denom = h * k + c;
        if (denom < 1e-12) denom = 1e-12;
        pi.m_contactERP = btScalar(h * k / denom);
        pi.m_contactCFM = btScalar(1.0 / denom);  // the solver divides by h, as for stiffness/damping
        pi.m_contactPointFlags |= BT_CONTACT_FLAG_HAS_CONTACT_ERP | BT_CONTACT_FLAG_HAS_CONTACT_CFM;
      }
      // the depth the spring acts over, after every share of this manifold used the geometric one
      for (int i = 0; i < n; i++) {
        btManifoldPoint &pi = pm->getContactPoint(i);
        double x = std::max(-double(pi.getDistance()), 0.0);
        if (xe_of[i] == x) continue;
        law.moved.emplace_back(&pi, pi.m_distance1);
        pi.m_distance1 = btScalar(-xe_of[i]);
      }
    }
  }
};

// Bullet's default pools hold 4096 manifolds and 4096 collision algorithms, allocated and
// threaded into free lists for every world: 8 M instructions, 2 % of a paper-table3 trial. One
// vehicle against one plane needs a manifold and an algorithm per compound child (about 20)
// plus the compound's; a pool that runs out falls back to the heap, so this is only a size.
static btDefaultCollisionConstructionInfo small_pools() {
  btDefaultCollisionConstructionInfo ci;
  ci.m_defaultMaxPersistentManifoldPoolSize = 128;
  ci.m_defaultMaxCollisionAlgorithmPoolSize = 256;
  return ci;
}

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
  btScalar solveGroupCacheFriendlyFinish(btCollisionObject **bodies, int nb, const btContactSolverInfo &info) override {
    if (diagnose && m_tmpSolverContactConstraintPool.size() > 0) {
      const btConstraintArray *pools[3] = {&m_tmpSolverNonContactConstraintPool, &m_tmpSolverContactFrictionConstraintPool,
                                           &m_tmpSolverContactConstraintPool};
      int l = locked_step ? 1 : 0;
      conv_steps[l]++;
      for (int k = 0; k < 3; k++) {
        double worst = 0;
        for (int i = 0; i < pools[k]->size(); i++) worst = std::max(worst, next_change(pools[k]->at(i)));
        int bin = 0;
        for (double edge = 1e-5; bin < DR_PHYS_CONV_BINS - 1 && worst >= edge; edge *= 10) bin++;
        conv[l][k][bin]++;
      }
    }
    return btSequentialImpulseConstraintSolver::solveGroupCacheFriendlyFinish(bodies, nb, info);
  }

 private:
  double next_change(const btSolverConstraint &c) const {
    const btSolverBody &a = m_tmpSolverBodyPool[c.m_solverBodyIdA], &b = m_tmpSolverBodyPool[c.m_solverBodyIdB];
    double dv = double(c.m_contactNormal1.dot(a.m_deltaLinearVelocity)) + c.m_relpos1CrossNormal.dot(a.m_deltaAngularVelocity) +
                c.m_contactNormal2.dot(b.m_deltaLinearVelocity) + c.m_relpos2CrossNormal.dot(b.m_deltaAngularVelocity);
    double applied = c.m_appliedImpulse;
    double next = applied + (c.m_rhs - applied * c.m_cfm - dv * c.m_jacDiagABInv);
    next = std::min(std::max(next, double(c.m_lowerLimit)), double(c.m_upperLimit));
    return c.m_jacDiagABInv > 0 ? std::fabs(next - applied) / c.m_jacDiagABInv : 0.0;
  }
};

// Bullet's dispatcher with its manifold list at its size (kMaxManifolds, see the top)
struct DrDispatcher : btCollisionDispatcher {
  explicit DrDispatcher(btCollisionConfiguration *c) : btCollisionDispatcher(c) { m_manifoldsPtr.reserve(kMaxManifolds); }
};

struct dr_phys {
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
  ~dr_phys() { clear(); }
  // takes everything a trial added out of the world and frees it, leaving the world as a new
  // one (dr_phys_reset: a per-thread world reused for the next trial)
  void clear() {
    if (lock.body) { if (lock.on) world.removeRigidBody(lock.body); delete lock.body; delete lock.shape; }
    for (EndStop *e : stops) { world.removeConstraint(e); delete e; }
    for (btTypedConstraint *j : joints) { world.removeConstraint(j); delete j; }
    for (btJointFeedback *f : feedback) delete f;
    for (btRigidBody *b : bodies) { world.removeRigidBody(b); delete b; }
    if (ground) { if (ground_in_world) world.removeRigidBody(ground); delete ground; }
    for (btCollisionShape *s : shapes) delete s;
    shapes.clear();
    bodies.clear();
    joints.clear();
    stops.clear();
    stop_of.clear();
    feedback.clear();
    constraints.clear();
    joint_bodies.clear();
    lock.reset();
    ground = nullptr;
    ground_in_world = false;
    timing = false;
    step_h = 0.001;
    bullet_seconds = 0;
    std::vector<std::pair<btManifoldPoint *, btScalar>> moved = std::move(world.law.moved);  // its storage stays
    world.law = ContactLaw();
    world.law.moved = std::move(moved);
    world.law.moved.clear();
  }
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
  void getAabb(const btTransform &t, btVector3 &aabbMin, btVector3 &aabbMax) const override {
    const btMatrix3x3 &R = t.getBasis();
    bool axis_aligned = R[0][0] == 1 && R[1][1] == 1 && R[2][2] == 1;
    btStaticPlaneShape::getAabb(t, aabbMin, aabbMax);
    if (axis_aligned) aabbMax.setZ(t.getOrigin().z() + btMax(kGroundSlab, gContactBreakingThreshold));
  }
};

namespace {
// body b's CoM frame and the velocity of a world point while the bodies are locked
btTransform locked_pose(const dr_phys *p, int b) { return p->lock.body->getCenterOfMassTransform() * p->lock.off[b]; }
btVector3 locked_velocity(const dr_phys *p, const btVector3 &at) {
  const btRigidBody *w = p->lock.body;
  return w->getLinearVelocity() + w->getAngularVelocity().cross(at - w->getCenterOfMassPosition());
}

// symmetric A = Q diag(d) Q^T by cyclic Jacobi rotations (A is overwritten); Q is a rotation
void sym3_eigen(double A[3][3], double Q[3][3], double d[3]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) Q[i][j] = i == j;
  for (int sweep = 0; sweep < 50; sweep++) {
    double off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
    double on = A[0][0] * A[0][0] + A[1][1] * A[1][1] + A[2][2] * A[2][2];
    if (off <= 1e-32 * on) break;
    for (int p = 0; p < 2; p++)
      for (int q = p + 1; q < 3; q++) {
        if (A[p][q] == 0) continue;
        double theta = (A[q][q] - A[p][p]) / (2 * A[p][q]);
        double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        double apq = A[p][q];
        A[p][p] -= t * apq;
        A[q][q] += t * apq;
        A[p][q] = A[q][p] = 0;
        for (int r = 0; r < 3; r++) {
          if (r != p && r != q) {
            double arp = A[r][p], arq = A[r][q];
            A[r][p] = A[p][r] = c * arp - sn * arq;
            A[r][q] = A[q][r] = sn * arp + c * arq;
          }
          double qrp = Q[r][p], qrq = Q[r][q];
          Q[r][p] = c * qrp - sn * qrq;
          Q[r][q] = sn * qrp + c * qrq;
        }
      }
  }
  for (int i = 0; i < 3; i++) d[i] = A[i][i];
  double det = Q[0][0] * (Q[1][1] * Q[2][2] - Q[1][2] * Q[2][1]) - Q[0][1] * (Q[1][0] * Q[2][2] - Q[1][2] * Q[2][0]) +
               Q[0][2] * (Q[1][0] * Q[2][1] - Q[1][1] * Q[2][0]);
  if (det < 0)
    for (int r = 0; r < 3; r++) Q[r][2] = -Q[r][2];
}

// a vehicle body (one of the rig's, or the locked one): mass, principal inertia, its compound
btRigidBody *new_vehicle_body(double mass, const btVector3 &inertia, btCollisionShape *shape, const btTransform &start) {
  btRigidBody::btRigidBodyConstructionInfo ci(btScalar(mass), nullptr, shape, inertia);
  ci.m_startWorldTransform = start;
  ci.m_friction = 1;     // pair friction = product: the ground's value applies
  ci.m_restitution = 1;  // pair restitution = product: the ground's value applies
  ci.m_linearDamping = 0;
  ci.m_angularDamping = 0;
  btRigidBody *b = new btRigidBody(ci);
  // Bullet's gyroscopic term (flag 8, default) never reached the velocities in this build: a
  // lone tumbling body kept its world rates and lost 12% of |L| in 2 s. dr_phys_step carries the
  // spin angular momentum over the rotation itself, so Bullet's is off to avoid counting twice.
  b->setFlags(0);
  b->setActivationState(DISABLE_DEACTIVATION);
  // infinite own stiffness and zero own damping: the pair's spring-damper is the ground's
  b->setContactStiffnessAndDamping(btScalar(BT_LARGE_FLOAT), 0);
  b->setContactProcessingThreshold(0);
  return b;
}

// a body's pose and velocities (the interpolation ones too, which Bullet integrates from)
void set_motion(btRigidBody *b, const btTransform &t, const btVector3 &v, const btVector3 &w) {
  b->setCenterOfMassTransform(t);  // also the interpolation transform
  b->setLinearVelocity(v);
  b->setAngularVelocity(w);
  b->setInterpolationLinearVelocity(v);
  b->setInterpolationAngularVelocity(w);
}

// the bodies in the world: the locked one, or the rig's
btRigidBody *const *active_bodies(const dr_phys *p, size_t *n) {
  *n = p->lock.on ? 1 : p->bodies.size();
  return p->lock.on ? &p->lock.body : p->bodies.data();
}

// impulse of a ground contact point on the vehicle over the last step (normal and friction);
// the normal points from body1 to body0 and the impulses push body0 along it
btVector3 vehicle_impulse(const btManifoldPoint &pt, bool veh0) {
  btVector3 j = pt.m_normalWorldOnB * pt.m_appliedImpulse + pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
  return veh0 ? j : -j;
}

// while locked: the axial force each slider carried over the step h, from the momentum balance
// of what rides on its body B (B and the bodies on B's own joints, Locked::side): m dv =
// (m g + F) h + contact impulses + joint impulses, summed over that side and projected on the
// slider axis
void locked_joint_forces(dr_phys *p, double h) {
  Locked &L = p->lock;
  size_t nb = p->bodies.size();
  btVector3 J[kMaxBodies], g = p->world.getGravity();
  for (size_t b = 0; b < nb; b++) {
    btScalar m = 1 / p->bodies[b]->getInvMass();
    btVector3 v = locked_velocity(p, locked_pose(p, int(b)).getOrigin());
    J[b] = m * (v - L.v_before[b]) - (m * g + L.F[b]) * btScalar(h);
    L.F[b].setZero();
    L.T[b].setZero();
  }
  int nm = p->dispatcher.getNumManifolds();
  for (int k = 0; k < nm; k++) {
    btPersistentManifold *pm = p->dispatcher.getManifoldByIndexInternal(k);
    bool veh0 = pm->getBody0() == L.body;
    if (!veh0 && pm->getBody1() != L.body) continue;
    for (int c = 0; c < pm->getNumContacts(); c++) {
      const btManifoldPoint &pt = pm->getContactPoint(c);
      J[size_t(L.map[size_t(veh0 ? pt.m_index0 : pt.m_index1)].first)] -= vehicle_impulse(pt, veh0);
    }
  }
  for (size_t j = 0; j < p->joints.size(); j++) {
    L.joint_force[j] = 0;
    if (p->joints[j]->getConstraintType() != SLIDER_CONSTRAINT_TYPE) continue;
    const btSliderConstraint *sl = static_cast<const btSliderConstraint *>(p->joints[j]);
    btVector3 sum(0, 0, 0);
    for (size_t b = 0; b < nb; b++)
      if (L.side[j][b]) sum += J[b];
    // the impulse is the step's average: project it on the axis at mid-step (the mean of the
    // axes before and after; at the end alone a turning vehicle's radial load leaks in at w h / 2)
    int a = p->joint_bodies[j].first;
    btVector3 ax = sl->getFrameOffsetA().getBasis().getColumn(0);
    btVector3 axis = (locked_pose(p, a).getBasis() * ax + (L.t_before * L.off[a]).getBasis() * ax).normalized();
    L.joint_force[j] = sum.dot(axis) / h;
  }
}
}  // namespace

static void step_once(dr_phys *p, double h);

extern "C" {

// the world as def says, on an empty dr_phys (new, or cleared by dr_phys_reset)
static void setup_world(dr_phys *p, const dr_phys_world_def *def) {
  p->world.getSolverInfo() = btContactSolverInfo();
  p->world.setGravity(btVector3(0, 0, btScalar(-def->gravity)));
  btContactSolverInfo &si = p->world.getSolverInfo();
  si.m_numIterations = def->solver_iterations;
  si.m_splitImpulse = 0;  // the contact spring must act on velocities (no position-only push-out)
  si.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  if (def->ground) {
    // a plane, not a box: plane-vs-convex finds the exact support point at any depth, where
    // box-vs-capsule (GJK/EPA) returns noisy witness points once a foot sinks deeper than its
    // radius and the manifold then collects extra points, each with its own spring. The plane's
    // infinite AABB would be tested against every child all the way down, so it joins the world
    // only near the ground (dr_phys_ground_active).
    btStaticPlaneShape *plane = new GroundPlaneShape();
    p->shapes.push_back(plane);
    btTransform t;
    t.setIdentity();
    t.setOrigin(btVector3(0, 0, btScalar(def->ground_z)));
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, plane);
    ci.m_startWorldTransform = t;
    p->ground = new btRigidBody(ci);
    p->ground->setFriction(btScalar(def->friction));
    p->ground->setRestitution(btScalar(def->restitution));
    p->ground->setContactStiffnessAndDamping(btScalar(def->stiffness), btScalar(def->damping));
    p->world.law.ground = p->ground;
    p->world.law.hunt_crossley = def->hunt_crossley != 0;
    p->world.law.stiffness = def->stiffness;
    p->world.law.damping = def->damping;
    p->world.law.hc_lambda = def->hc_lambda;
    p->world.law.step_h = &p->step_h;
  }
}

dr_phys *dr_phys_create(const dr_phys_world_def *def) {
  dr_phys *p = new dr_phys();
  setup_world(p, def);
  return p;
}

void dr_phys_destroy(dr_phys *p) { delete p; }

// A reused world must step exactly as a new one. With every body and constraint gone the
// dispatcher holds no manifold and the broadphase no proxy; resetPool then returns the
// broadphase to its constructed state (tree, stage counters, proxy ids, which order the two
// bodies of a pair) and reset() the solver (its random seed); everything of ours is cleared
// (clear(): the part laws, the lock, the ground). What stays is memory: the pools, the pair
// cache and the solver's arrays keep their capacity, and the dispatcher's pools hand out their
// blocks in another order, which changes addresses only (the broadphase's go back to their
// first order). test_reuse checks the result bit for bit over
// nine kinds of trial in both orders; it fails (11 of 18 trials move) when the part laws are
// left over, and still passes without resetPool (one static plane: the broadphase's history
// does not reach the pairs' order here), which is kept so that no such history can.
void dr_phys_reset(dr_phys *p, const dr_phys_world_def *def) {
  p->clear();
  DR_ASSERT(p->world.getNumCollisionObjects() == 0 && p->world.getNumConstraints() == 0);
  DR_ASSERT(p->dispatcher.getNumManifolds() == 0);
  DR_ASSERT(p->broadphase.getOverlappingPairCache()->getNumOverlappingPairs() == 0);
  p->broadphase.resetPool(&p->dispatcher);
  p->solver.reset();
  setup_world(p, def);
}

int dr_phys_add_body(dr_phys *p, const dr_phys_body_def *def) {
  DR_ASSERT(p->bodies.size() < kMaxBodies);
  btCompoundShape *cs = new btCompoundShape(false, def->n_shapes);  // flat compound: reliable child indices
  p->shapes.push_back(cs);
  for (int i = 0; i < def->n_shapes; i++) {
    const dr_phys_shape &s = def->shapes[i];
    btCollisionShape *c = nullptr;
    if (s.shape == 0) c = new btBoxShape(V(s.half));
    else if (s.shape == 1) c = new btCylinderShapeZ(btVector3(btScalar(s.half[0]), btScalar(s.half[1]), btScalar(s.half[2])));
    else c = new btCapsuleShapeZ(btScalar(s.half[0]), btScalar(2 * s.half[2]));
    if (s.shape != 2) c->setMargin(kMargin);
    p->shapes.push_back(c);
    btTransform t(M(s.rot), V(s.pos));
    cs->addChildShape(t, c);
  }
  cs->setMargin(kMargin);
  btTransform start;
  start.setIdentity();
  start.setOrigin(V(def->pos));
  start.setRotation(btQuaternion(btScalar(def->quat[0]), btScalar(def->quat[1]), btScalar(def->quat[2]),
                                 btScalar(def->quat[3])));
  // the inertia comes from the parts, not from btCompoundShape::calculateLocalInertia (a bounding-box guess)
  btRigidBody *b = new_vehicle_body(def->mass, V(def->inertia), cs, start);
  b->setLinearVelocity(V(def->vel));
  b->setAngularVelocity(V(def->omega));
  b->setUserIndex(int(p->bodies.size()));  // the contact law's per-part table is indexed by it
  p->world.addRigidBody(b, kGroupVehicle, kGroupGround);
  p->bodies.push_back(b);
  return int(p->bodies.size()) - 1;
}

int dr_phys_add_slider(dr_phys *p, int a, int b, const double pos_a[3], const double rot_a[9],
                       const double pos_b[3], const double rot_b[9], const dr_phys_stop_def *stop) {
  btTransform fa(M(rot_a), V(pos_a)), fb(M(rot_b), V(pos_b));
  btSliderConstraint *s = new btSliderConstraint(*p->bodies[a], *p->bodies[b], fa, fb, true);
  // Bullet's own linear limit shares one solver row with the motor: at a stop the row takes the
  // motor's target velocity with unbounded impulse and adds an ERP position correction, which
  // launched carriages off their stops and raised the vehicle's energy 5.8 -> 13 J in a bounce.
  // Lower > upper switches it off; the stops are EndStop rows (below) and the motor row stays
  // a pure, force-limited motor.
  s->setLowerLinLimit(1);
  s->setUpperLinLimit(-1);
  s->setLowerAngLimit(0);
  s->setUpperAngLimit(0);
  s->setPoweredLinMotor(true);
  s->setTargetLinMotorVelocity(0);
  s->setMaxLinMotorForce(0);
  btJointFeedback *feedback = new btJointFeedback();
  p->feedback.push_back(feedback);
  s->setJointFeedback(feedback);
  s->enableFeedback(true);
  p->world.addConstraint(s, true);
  p->constraints.push_back(s);
  p->joints.push_back(s);
  p->joint_bodies.emplace_back(a, b);
  EndStop *e = new EndStop(*p->bodies[a], *p->bodies[b], s, *stop, &p->step_h);
  btJointFeedback *efb = new btJointFeedback();
  p->feedback.push_back(efb);
  e->setJointFeedback(efb);
  e->enableFeedback(true);
  p->world.addConstraint(e, true);
  p->constraints.push_back(e);
  p->stops.push_back(e);
  p->stop_of.resize(p->joints.size(), nullptr);
  p->stop_of.back() = e;
  return int(p->joints.size()) - 1;
}

double dr_phys_slider_stop_force(dr_phys *p, int joint) {
  if (p->lock.on) return 0;  // locked only away from the stops
  const EndStop *e = p->stop_of[size_t(joint)];
  if (!e) return 0;
  const btSliderConstraint *s = e->slider;
  btVector3 axis = s->getRigidBodyA().getCenterOfMassTransform().getBasis() * s->getFrameOffsetA().getBasis().getColumn(0);
  return e->getJointFeedback()->m_appliedForceBodyB.dot(axis);
}

int dr_phys_add_world_hinge(dr_phys *p, int body, const double pivot[3], const double axis[3], int locked) {
  btHingeConstraint *h = new btHingeConstraint(*p->bodies[body], V(pivot), V(axis));
  if (locked) h->enableAngularMotor(true, 0, btScalar(1e3));
  btJointFeedback *fb = new btJointFeedback();
  p->feedback.push_back(fb);
  h->setJointFeedback(fb);
  h->enableFeedback(true);
  p->world.addConstraint(h, true);
  p->constraints.push_back(h);
  p->joints.push_back(h);
  p->joint_bodies.emplace_back(body, -1);
  p->stop_of.resize(p->joints.size(), nullptr);
  return int(p->joints.size()) - 1;
}

void dr_phys_slider_drive(dr_phys *p, int joint, double velocity, double max_force) {
  btSliderConstraint *s = static_cast<btSliderConstraint *>(p->joints[size_t(joint)]);
  s->setTargetLinMotorVelocity(btScalar(velocity));
  s->setMaxLinMotorForce(btScalar(max_force));
}

double dr_phys_slider_force(dr_phys *p, int joint) {
  if (p->lock.on) return p->lock.joint_force[joint];
  btSliderConstraint *s = static_cast<btSliderConstraint *>(p->joints[size_t(joint)]);
  btVector3 axis = s->getRigidBodyA().getCenterOfMassTransform().getBasis() * s->getFrameOffsetA().getBasis().getColumn(0);
  return s->getJointFeedback()->m_appliedForceBodyB.dot(axis);
}

double dr_phys_hinge_torque(dr_phys *p, int joint, const double pivot_world[3], const double axis_world[3]) {
  btTypedConstraint *c = p->joints[size_t(joint)];
  const btJointFeedback *fb = c->getJointFeedback();
  // feedback torque is about body A's CoM; move it to the pivot: tau_P = tau_com - (P - com) x F
  btVector3 r = V(pivot_world) - c->getRigidBodyA().getCenterOfMassPosition();
  btVector3 tau = fb->m_appliedTorqueBodyA - r.cross(fb->m_appliedForceBodyA);
  return tau.dot(V(axis_world));
}

void dr_phys_set_solver_iterations(dr_phys *p, int iterations) {
  p->world.getSolverInfo().m_numIterations = iterations;
}

double dr_phys_bench_bare(const dr_phys_world_def *def, const dr_phys_body_def bodies[3],
                          const double pos_x[3], const double pos_y[3], double travel, double h,
                          double t_total) {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, btScalar(-def->gravity)));
  world.getSolverInfo().m_numIterations = def->solver_iterations;
  std::vector<btCollisionShape *> shapes;
  std::vector<btRigidBody *> rb;
  btStaticPlaneShape plane(btVector3(0, 0, 1), btScalar(def->ground_z));
  btRigidBody::btRigidBodyConstructionInfo gci(0, nullptr, &plane);
  btRigidBody ground(gci);
  ground.setFriction(btScalar(def->friction));
  world.addRigidBody(&ground);
  for (int b = 0; b < 3; b++) {
    const dr_phys_body_def *d = &bodies[b];
    btCompoundShape *cs = new btCompoundShape(false, d->n_shapes);
    shapes.push_back(cs);
    for (int i = 0; i < d->n_shapes; i++) {
      const dr_phys_shape &s = d->shapes[i];
      btCollisionShape *c = nullptr;
      if (s.shape == 0) c = new btBoxShape(V(s.half));
      else if (s.shape == 1) c = new btCylinderShapeZ(V(s.half));
      else c = new btCapsuleShapeZ(btScalar(s.half[0]), btScalar(2 * s.half[2]));
      shapes.push_back(c);
      cs->addChildShape(btTransform(M(s.rot), V(s.pos)), c);
    }
    btTransform start(btQuaternion(btScalar(d->quat[0]), btScalar(d->quat[1]), btScalar(d->quat[2]), btScalar(d->quat[3])),
                      V(d->pos));
    btRigidBody::btRigidBodyConstructionInfo ci(btScalar(d->mass), nullptr, cs, V(d->inertia));
    ci.m_startWorldTransform = start;
    btRigidBody *r = new btRigidBody(ci);
    r->setActivationState(DISABLE_DEACTIVATION);
    r->setLinearVelocity(V(d->vel));
    r->setAngularVelocity(V(d->omega));
    world.addRigidBody(r);
    rb.push_back(r);
  }
  const double zero[3] = {0, 0, 0};
  btMatrix3x3 rz(0, -1, 0, 1, 0, 0, 0, 0, 1);
  btSliderConstraint sx(*rb[0], *rb[1], btTransform(btMatrix3x3::getIdentity(), V(pos_x)),
                        btTransform(btMatrix3x3::getIdentity(), V(zero)), true);
  btSliderConstraint sy(*rb[1], *rb[2], btTransform(rz, V(pos_y)), btTransform(rz, V(zero)), true);
  for (btSliderConstraint *s : {&sx, &sy}) {
    s->setLowerLinLimit(btScalar(-travel));
    s->setUpperLinLimit(btScalar(travel));
    s->setLowerAngLimit(0);
    s->setUpperAngLimit(0);
    world.addConstraint(s, true);
  }
  long n = std::lround(t_total / h);
  timespec t0, t1;  // thread CPU time: robust against other load on a shared machine
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  for (long i = 0; i < n; i++) world.stepSimulation(btScalar(h), 0, btScalar(h));
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  double secs = double(t1.tv_sec - t0.tv_sec) + 1e-9 * double(t1.tv_nsec - t0.tv_nsec);
  world.removeConstraint(&sy);
  world.removeConstraint(&sx);
  for (btRigidBody *r : rb) { world.removeRigidBody(r); delete r; }
  world.removeRigidBody(&ground);
  for (btCollisionShape *s : shapes) delete s;
  return secs;
}

void dr_phys_set_joint_iterations(dr_phys *p, int iterations) {
  for (btTypedConstraint *c : p->joints)
    if (c->getConstraintType() == SLIDER_CONSTRAINT_TYPE) c->setOverrideNumSolverIterations(iterations > 0 ? iterations : -1);
}

void dr_phys_set_timing(dr_phys *p, int on) { p->timing = on != 0; }
void dr_phys_set_diagnostics(dr_phys *p, int on) { p->solver.diagnose = on != 0; }
long dr_phys_convergence(const dr_phys *p, int locked, long counts[3][DR_PHYS_CONV_BINS]) {
  int l = locked ? 1 : 0;
  memcpy(counts, p->solver.conv[l], sizeof p->solver.conv[l]);
  return p->solver.conv_steps[l];
}
double dr_phys_bullet_seconds(const dr_phys *p) { return p->bullet_seconds; }

void dr_phys_apply_force_torque(dr_phys *p, int body, const double f[3], const double torque[3]) {
  if (p->lock.on) {
    Locked &L = p->lock;
    btVector3 F = V(f), T = V(torque);
    L.F[body] += F;
    L.T[body] += T;
    btVector3 r = locked_pose(p, body).getOrigin() - L.body->getCenterOfMassPosition();
    L.body->applyCentralForce(F);
    L.body->applyTorque(T + r.cross(F));
    return;
  }
  btRigidBody *b = p->bodies[size_t(body)];
  b->applyCentralForce(V(f));
  b->applyTorque(V(torque));
}

void dr_phys_step(dr_phys *p, double h) {
  Locked &L = p->lock;
  if (L.on) {
    // a locked step stands only if every slider motor could hold what it carried; else the
    // step is taken again from the same state with the bodies and joints back (the unlock
    // makes the ground contacts anew either way)
    btRigidBody *w = L.body;
    btTransform t0 = w->getCenterOfMassTransform();
    btVector3 v0 = w->getLinearVelocity(), w0 = w->getAngularVelocity();
    btVector3 F[kMaxBodies], T[kMaxBodies];
    for (size_t b = 0; b < p->bodies.size(); b++) F[b] = L.F[b], T[b] = L.T[b];
    step_once(p, h);
    L.steps++;
    bool held = true;
    for (size_t j = 0; j < p->joints.size(); j++)
      if (p->joints[j]->getConstraintType() == SLIDER_CONSTRAINT_TYPE &&
          std::fabs(L.joint_force[j]) > static_cast<btSliderConstraint *>(p->joints[j])->getMaxLinMotorForce())
        held = false;
    if (held) return;
    L.redone++;
    set_motion(w, t0, v0, w0);
    dr_phys_lock_bodies(p, 0);
    for (size_t b = 0; b < p->bodies.size(); b++) {
      p->bodies[b]->applyCentralForce(F[b]);
      p->bodies[b]->applyTorque(T[b]);
    }
  }
  step_once(p, h);
}

int dr_phys_locked(const dr_phys *p) { return p->lock.on; }
void dr_phys_set_lock_tolerance(dr_phys *p, double tolerance) { p->lock.tolerance = tolerance; }
void dr_phys_lock_counts(const dr_phys *p, long *steps, long *redone) {
  *steps = p->lock.steps;
  *redone = p->lock.redone;
}
}  // extern "C"

static void step_once(dr_phys *p, double h) {
  p->step_h = h;
  Locked &L = p->lock;
  // Bullet's residual is the largest squared velocity correction of any row in an iteration
  p->world.getSolverInfo().m_leastSquaresResidualThreshold = btScalar(L.on ? L.tolerance * L.tolerance : 0.0);
  p->solver.locked_step = L.on;
  size_t n_active;
  btRigidBody *const *active = active_bodies(p, &n_active);
  if (L.on) {
    L.t_before = L.body->getCenterOfMassTransform();
    for (size_t b = 0; b < p->bodies.size(); b++) L.v_before[b] = locked_velocity(p, locked_pose(p, int(b)).getOrigin());
  }
  // world inertia of each body before the step (Bullet solves with it)
  btMatrix3x3 I_old[kMaxBodies];
  for (size_t i = 0; i < n_active; i++) {
    const btRigidBody *b = active[i];
    const btMatrix3x3 &R = b->getCenterOfMassTransform().getBasis();
    btVector3 inv = b->getInvInertiaDiagLocal();
    btMatrix3x3 D(1 / inv.x(), 0, 0, 0, 1 / inv.y(), 0, 0, 0, 1 / inv.z());
    I_old[i] = R * D * R.transpose();
  }
  // maxSubSteps = 0: exactly one step of h, no interpolation
  if (p->timing) {
    auto t0 = std::chrono::steady_clock::now();
    p->world.stepSimulation(btScalar(h), 0, btScalar(h));
    p->bullet_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    p->world.stepSimulation(btScalar(h), 0, btScalar(h));
  }
  // torque-free rotation keeps L = I_world w: re-express it with the rotated inertia
  // (the gyroscopic effect, exact for the spin part whatever the step)
  for (size_t i = 0; i < n_active; i++) {
    btRigidBody *b = active[i];
    btVector3 Lw = I_old[i] * b->getAngularVelocity();
    b->setAngularVelocity(b->getInvInertiaTensorWorld() * Lw);
  }
  if (L.on) locked_joint_forces(p, h);
}

extern "C" {

void dr_phys_get_body(dr_phys *p, int body, double pos[3], double quat[4], double vel[3], double omega[3]) {
  if (p->lock.on) {
    btTransform t = locked_pose(p, body);
    if (pos) out3(pos, t.getOrigin());
    if (quat) {
      btQuaternion q = t.getRotation();
      quat[0] = q.x(); quat[1] = q.y(); quat[2] = q.z(); quat[3] = q.w();
    }
    if (vel) out3(vel, locked_velocity(p, t.getOrigin()));
    if (omega) out3(omega, p->lock.body->getAngularVelocity());
    return;
  }
  const btRigidBody *b = p->bodies[size_t(body)];
  const btTransform &t = b->getCenterOfMassTransform();
  if (pos) out3(pos, t.getOrigin());
  if (quat) {
    btQuaternion q = t.getRotation();
    quat[0] = q.x(); quat[1] = q.y(); quat[2] = q.z(); quat[3] = q.w();
  }
  if (vel) out3(vel, b->getLinearVelocity());
  if (omega) out3(omega, b->getAngularVelocity());
}

void dr_phys_set_body(dr_phys *p, int body, const double pos[3], const double quat[4], const double vel[3],
                      const double omega[3]) {
  DR_ASSERT(!p->lock.on);
  btRigidBody *b = p->bodies[size_t(body)];
  btQuaternion qr{static_cast<btScalar>(quat[0]), static_cast<btScalar>(quat[1]), static_cast<btScalar>(quat[2]), static_cast<btScalar>(quat[3])};
  set_motion(b, btTransform(qr, V(pos)), V(vel), V(omega));
}

void dr_phys_lock_prepare(dr_phys *p) {
  Locked &L = p->lock;
  if (L.body) return;
  DR_ASSERT(p->joints.size() <= size_t(kMaxBodies));
  for (size_t j = 0; j < p->joints.size(); j++) {
    // B, then whatever hangs on a body already in the set
    for (int b = 0; b < kMaxBodies; b++) L.side[j][b] = false;
    if (p->joint_bodies[j].second < 0) continue;
    L.side[j][p->joint_bodies[j].second] = true;
    for (size_t pass = 0; pass < p->joints.size(); pass++)
      for (const auto &ab : p->joint_bodies)
        if (ab.first >= 0 && ab.second >= 0 && L.side[j][ab.first]) L.side[j][ab.second] = true;
  }
  L.shape = new btCompoundShape(false);
  for (size_t b = 0; b < p->bodies.size(); b++) {
    const btCompoundShape *cs = static_cast<const btCompoundShape *>(p->bodies[b]->getCollisionShape());
    for (int i = 0; i < cs->getNumChildShapes(); i++) {
      L.shape->addChildShape(cs->getChildTransform(i), const_cast<btCollisionShape *>(cs->getChildShape(i)));
      L.map.emplace_back(int(b), i);
    }
  }
  L.shape->setMargin(kMargin);
  L.body = new_vehicle_body(1, btVector3(1, 1, 1), L.shape, btTransform::getIdentity());  // mass, inertia: at each lock
  L.body->setUserIndex(-1);
}

int dr_phys_lock_bodies(dr_phys *p, int on) {
  Locked &L = p->lock;
  if (bool(on) == L.on) return 0;
  size_t nb = p->bodies.size();
  if (on) {
    if (nb < 2) return -1;
    // totals in double: mass, CoM, momentum, inertia and angular momentum about the CoM
    double mass = 0, c[3] = {0, 0, 0}, P[3] = {0, 0, 0}, I[3][3] = {{0}}, Lc[3] = {0, 0, 0};
    for (btRigidBody *b : p->bodies) {
      double m = 1.0 / b->getInvMass();
      const btVector3 &x = b->getCenterOfMassPosition(), &v = b->getLinearVelocity();
      for (int i = 0; i < 3; i++) c[i] += m * x[i], P[i] += m * v[i];
      mass += m;
    }
    for (int i = 0; i < 3; i++) c[i] /= mass;
    for (btRigidBody *b : p->bodies) {
      double m = 1.0 / b->getInvMass();
      const btMatrix3x3 &R = b->getCenterOfMassTransform().getBasis();
      btVector3 inv = b->getInvInertiaDiagLocal();
      double Id[3] = {1.0 / inv.x(), 1.0 / inv.y(), 1.0 / inv.z()};
      const btVector3 &x = b->getCenterOfMassPosition(), &v = b->getLinearVelocity(), &w = b->getAngularVelocity();
      double r[3] = {x.x() - c[0], x.y() - c[1], x.z() - c[2]}, rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      double Iw[3][3];
      for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
          double s = 0;
          for (int k = 0; k < 3; k++) s += double(R[i][k]) * Id[k] * double(R[j][k]);
          Iw[i][j] = s;
          I[i][j] += s + m * ((i == j) * rr - r[i] * r[j]);
        }
      double mv[3] = {m * v.x(), m * v.y(), m * v.z()};
      for (int i = 0; i < 3; i++) Lc[i] += Iw[i][0] * w.x() + Iw[i][1] * w.y() + Iw[i][2] * w.z();
      Lc[0] += r[1] * mv[2] - r[2] * mv[1];
      Lc[1] += r[2] * mv[0] - r[0] * mv[2];
      Lc[2] += r[0] * mv[1] - r[1] * mv[0];
    }
    double A[3][3], Q[3][3], d[3];
    memcpy(A, I, sizeof A);
    sym3_eigen(A, Q, d);
    double w[3] = {0, 0, 0};  // I^-1 L = Q diag(1/d) Q^T L
    for (int k = 0; k < 3; k++) {
      double qL = Q[0][k] * Lc[0] + Q[1][k] * Lc[1] + Q[2][k] * Lc[2];
      for (int i = 0; i < 3; i++) w[i] += Q[i][k] * qL / d[k];
    }
    double Qr[9] = {Q[0][0], Q[0][1], Q[0][2], Q[1][0], Q[1][1], Q[1][2], Q[2][0], Q[2][1], Q[2][2]};
    btTransform tw(M(Qr), V(c));
    btTransform inv_tw = tw.inverse();
    dr_phys_lock_prepare(p);
    for (size_t b = 0; b < nb; b++) L.off[b] = inv_tw * p->bodies[b]->getCenterOfMassTransform();
    for (size_t i = 0; i < L.map.size(); i++) {
      int b = L.map[i].first;
      const btCompoundShape *cs = static_cast<const btCompoundShape *>(p->bodies[size_t(b)]->getCollisionShape());
      L.shape->updateChildTransform(int(i), L.off[b] * cs->getChildTransform(L.map[i].second), false);
    }
    L.shape->recalculateLocalAabb();
    L.body->setMassProps(btScalar(mass), V(d));
    double v0[3] = {P[0] / mass, P[1] / mass, P[2] / mass};
    set_motion(L.body, tw, V(v0), V(w));
    L.body->updateInertiaTensor();
    for (size_t i = p->constraints.size(); i-- > 0;) p->world.removeConstraint(p->constraints[i]);
    for (btRigidBody *b : p->bodies) p->world.removeRigidBody(b);
    p->world.addRigidBody(L.body, kGroupVehicle, kGroupGround);
    for (size_t b = 0; b < nb; b++) L.F[b].setZero(), L.T[b].setZero();
    for (size_t j = 0; j < p->joints.size(); j++) L.joint_force[j] = 0;
    p->world.law.locked = L.body;
    p->world.law.locked_map = &L.map;
  } else {
    for (size_t b = 0; b < nb; b++) {
      btTransform t = locked_pose(p, int(b));
      set_motion(p->bodies[b], t, locked_velocity(p, t.getOrigin()), L.body->getAngularVelocity());
    }
    p->world.removeRigidBody(L.body);
    for (btRigidBody *b : p->bodies) p->world.addRigidBody(b, kGroupVehicle, kGroupGround);
    for (btTypedConstraint *c : p->constraints) p->world.addConstraint(c, true);
    p->world.law.locked = nullptr;
    p->world.law.locked_map = nullptr;
  }
  L.on = bool(on);
  return 0;
}

void dr_phys_shift(dr_phys *p, const double d[3]) {
  btVector3 s = V(d);
  for (btRigidBody *b : p->bodies) {
    btTransform t = b->getCenterOfMassTransform();
    t.setOrigin(t.getOrigin() - s);
    b->setCenterOfMassTransform(t);
  }
  if (p->lock.on) {
    btTransform t = p->lock.body->getCenterOfMassTransform();
    t.setOrigin(t.getOrigin() - s);
    p->lock.body->setCenterOfMassTransform(t);
  }
  if (p->ground) {
    btTransform t = p->ground->getWorldTransform();
    t.setOrigin(t.getOrigin() - s);
    p->ground->setWorldTransform(t);
    p->ground->setInterpolationWorldTransform(t);
    if (p->ground_in_world) p->world.updateSingleAabb(p->ground);  // the slab AABB moved
  }
}

double dr_phys_ground_z(const dr_phys *p) {
  if (!p->ground) return -1e30;
  return p->ground->getWorldTransform().getOrigin().z();
}

void dr_phys_ground_active(dr_phys *p, int on) {
  if (!p->ground || bool(on) == p->ground_in_world) return;
  if (on) p->world.addRigidBody(p->ground, kGroupGround, kGroupVehicle);
  else p->world.removeRigidBody(p->ground);
  p->ground_in_world = bool(on);
}

int dr_phys_broadphase_box(const dr_phys *p, int body, double lo[3], double hi[3]) {
  const btBroadphaseProxy *bp = p->bodies[size_t(body)]->getBroadphaseHandle();
  if (!bp) return -1;
  out3(lo, bp->m_aabbMin);
  out3(hi, bp->m_aabbMax);
  return 0;
}

void dr_phys_body_box(const dr_phys *p, int body, double center[3], double half[3]) {
  const btCollisionShape *cs = p->bodies[size_t(body)]->getCollisionShape();
  btTransform id;
  id.setIdentity();
  btVector3 lo, hi;
  cs->getAabb(id, lo, hi);  // btCompoundShape: its local box plus the margin
  out3(center, btScalar(0.5) * (hi + lo));
  out3(half, btScalar(0.5) * (hi - lo));
}

double dr_phys_min_z(dr_phys *p) {
  double z = 1e30;
  size_t n_active;
  btRigidBody *const *active = active_bodies(p, &n_active);
  for (size_t i = 0; i < n_active; i++) {
    const btRigidBody *b = active[i];
    btVector3 lo, hi;
    b->getCollisionShape()->getAabb(b->getCenterOfMassTransform(), lo, hi);
    if (lo.z() < z) z = lo.z();
  }
  return z;
}

void dr_phys_part_law_eval(const dr_phys_part_law *law, double kg, double x, double *k, double *xe, double *d,
                           double *energy) {
  x = std::max(x, 0.0);
  double kl = law->stiffness, s = law->stroke;
  if (kl <= 0) {
    *k = kg, *xe = x, *d = 0, *energy = 0.5 * kg * x * x;
    return;
  }
  double ks = kg * kl / (kg + kl), xs = s * (1 + kl / kg);
  if (x <= xs) {
    *k = ks, *xe = x, *d = std::min(ks * x / kl, s), *energy = 0.5 * ks * x * x;
  } else {
    *k = kg, *xe = x - s, *d = s, *energy = 0.5 * kl * s * s + 0.5 * kg * (x - s) * (x - s);
  }
}

void dr_phys_set_part_law(dr_phys *p, int body, int child, const dr_phys_part_law *law) {
  auto &parts = p->world.law.parts;
  if (body < 0 || child < 0) return;
  if (parts.size() <= size_t(body)) parts.resize(size_t(body) + 1);
  if (parts[size_t(body)].size() <= size_t(child)) parts[size_t(body)].resize(size_t(child) + 1, dr_phys_part_law{0, 0, 0, 0});
  parts[size_t(body)][size_t(child)] = *law;
}

int dr_phys_contacts(dr_phys *p, dr_phys_contact *out, int max) {
  int n = 0;
  int nm = p->dispatcher.getNumManifolds();
  for (int m = 0; m < nm; m++) {
    btPersistentManifold *pm = p->dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject *b0 = pm->getBody0(), *b1 = pm->getBody1();
    bool veh0 = (b1 == p->ground);
    if (!veh0 && b0 != p->ground) continue;
    const btCollisionObject *veh = veh0 ? b0 : b1;
    int body = -1;
    for (size_t i = 0; i < p->bodies.size(); i++)
      if (p->bodies[i] == veh) body = int(i);
    bool locked = p->lock.on && veh == p->lock.body;
    if (body < 0 && !locked) continue;
    for (int c = 0; c < pm->getNumContacts(); c++) {
      const btManifoldPoint &pt = pm->getContactPoint(c);
      if (n < max) {
        dr_phys_contact &o = out[n];
        // the child index sits on the side of the compound: check which body is body0
        int child = veh0 ? pt.m_index0 : pt.m_index1;
        o.body = body;
        o.child = child;
        if (locked) {
          o.body = p->lock.map[size_t(child)].first;
          o.child = p->lock.map[size_t(child)].second;
        }
        out3(o.impulse, vehicle_impulse(pt, veh0));
        out3(o.point, veh0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        o.normal_impulse = pt.m_appliedImpulse;
        o.distance = pt.getDistance();
      }
      n++;
    }
  }
  return n;
}

}  // extern "C"
