// phys_diag.cpp: diagnostics: the solver's convergence bins, Bullet's time, the broadphase box, and droprig bench's bare Bullet world.
#include "phys_internal.h"

#include <cstring>
#include <ctime>

btScalar DrSolver::solveGroupCacheFriendlyFinish(btCollisionObject **bodies, int nb, const btContactSolverInfo &info) {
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

double DrSolver::next_change(const btSolverConstraint &c) const {
  const btSolverBody &a = m_tmpSolverBodyPool[c.m_solverBodyIdA], &b = m_tmpSolverBodyPool[c.m_solverBodyIdB];
  double dv = double(c.m_contactNormal1.dot(a.m_deltaLinearVelocity)) + c.m_relpos1CrossNormal.dot(a.m_deltaAngularVelocity) +
              c.m_contactNormal2.dot(b.m_deltaLinearVelocity) + c.m_relpos2CrossNormal.dot(b.m_deltaAngularVelocity);
  double applied = c.m_appliedImpulse;
  double next = applied + (c.m_rhs - applied * c.m_cfm - dv * c.m_jacDiagABInv);
  next = std::min(std::max(next, double(c.m_lowerLimit)), double(c.m_upperLimit));
  return c.m_jacDiagABInv > 0 ? std::fabs(next - applied) / c.m_jacDiagABInv : 0.0;
}

extern "C" {

double dr_phys_bench_bare(const dr_phys_world_def *def, const dr_phys_body_def bodies[3],
                          const double pos_x[3], const double pos_y[3], double travel, double h,
                          double t_total) {
  dr_phys_alloc_hook();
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

void dr_phys_set_timing(dr_phys *p, int on) { p->timing = on != 0; }

void dr_phys_set_diagnostics(dr_phys *p, int on) { p->solver.diagnose = on != 0; }

long dr_phys_convergence(const dr_phys *p, int locked, long counts[3][DR_PHYS_CONV_BINS]) {
  int l = locked ? 1 : 0;
  memcpy(counts, p->solver.conv[l], sizeof p->solver.conv[l]);
  return p->solver.conv_steps[l];
}

double dr_phys_bullet_seconds(const dr_phys *p) { return p->bullet_seconds; }

}  // extern "C"
