// phys_lock.cpp: the stage lock: the vehicle's bodies as one rigid body while the carriages are held.
#include "phys_internal.h"

#include "../dr_assert.h"
#include <cstring>

// body b's CoM frame and the velocity of a world point while the bodies are locked
btTransform locked_pose(const dr_phys *p, int b) { return p->lock.body->getCenterOfMassTransform() * p->lock.off[b]; }
btVector3 locked_velocity(const dr_phys *p, const btVector3 &at) {
  const btRigidBody *w = p->lock.body;
  return w->getLinearVelocity() + w->getAngularVelocity().cross(at - w->getCenterOfMassPosition());
}

namespace {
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
}  // namespace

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

extern "C" {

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

int dr_phys_locked(const dr_phys *p) { return p->lock.on; }

void dr_phys_set_lock_tolerance(dr_phys *p, double tolerance) { p->lock.tolerance = tolerance; }

void dr_phys_lock_counts(const dr_phys *p, long *steps, long *redone) {
  *steps = p->lock.steps;
  *redone = p->lock.redone;
}

}  // extern "C"
