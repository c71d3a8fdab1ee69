// phys_world.cpp: the world (Bullet 3.24, Debian, single precision) and phys.h's C API: bodies, joints, stepping.
#include "phys_internal.h"

#include "../dr_assert.h"
#include <chrono>
#include <cstring>

// Bullet's default pools hold 4096 manifolds and 4096 collision algorithms, allocated and
// threaded into free lists for every world: 8 M instructions, 2 % of a paper-table3 trial. One
// vehicle against one plane needs a manifold and an algorithm per compound child (about 20)
// plus the compound's; a pool that runs out falls back to the heap, so this is only a size.
btDefaultCollisionConstructionInfo small_pools() {
  btDefaultCollisionConstructionInfo ci;
  ci.m_defaultMaxPersistentManifoldPoolSize = 128;
  ci.m_defaultMaxCollisionAlgorithmPoolSize = 256;
  ci.m_customCollisionAlgorithmMaxElementSize = ground_pair_algorithm_size();  // phys_ground.cpp's in the pool
  return ci;
}

void dr_phys::clear() {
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

void dr_phys_set_joint_erp_scale(dr_phys *p, double scale) {
  p->world.getSolverInfo().m_erp = btScalar(0.2 * std::min(scale, 1.0));  // 0.2: btContactSolverInfo's default
}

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
  dr_phys_alloc_reserve();  // before the world's first Bullet object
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
  dr_phys_alloc_reserve();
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

void dr_phys_set_joint_iterations(dr_phys *p, int iterations) {
  for (btTypedConstraint *c : p->joints)
    if (c->getConstraintType() == SLIDER_CONSTRAINT_TYPE) c->setOverrideNumSolverIterations(iterations > 0 ? iterations : -1);
}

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

}  // extern "C"
