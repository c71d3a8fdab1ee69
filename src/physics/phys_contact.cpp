// phys_contact.cpp: the ground contact law (per part, shared by depth; compliant gear) and the slider end stops.
#include "phys_internal.h"


btVector3 EndStop::point_vel(const btRigidBody &b, const btVector3 &r, double h) {
  btVector3 v = b.getLinearVelocity() + b.getTotalForce() * (b.getInvMass() * btScalar(h));
  btVector3 w = b.getAngularVelocity() + b.getInvInertiaTensorWorld() * b.getTotalTorque() * btScalar(h);
  return v + w.cross(r);
}

void EndStop::measure() {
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

void EndStop::getInfo1(btConstraintInfo1 *info) {
  measure();
  double next = pos + *step_h * rate;
  side = (pos > def.hi || next > def.hi) ? 1 : ((pos < def.lo || next < def.lo) ? -1 : 0);
  info->m_numConstraintRows = side ? 1 : 0;
  info->nub = side ? 5 : 6;
}

void EndStop::getInfo2(btConstraintInfo2 *info) {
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

void LawWorld::share_part_law() {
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
    if (!law.nodes.empty()) leg_prepare(law, pm, veh0, veh, h);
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
        const ContactLaw::LegNode *node = law.node_of(veh, child);
        leg_point(*node, w, h, &k, &c, &xe);  // the massless node, exact (phys_leg.cpp)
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

void GroundPlaneShape::getAabb(const btTransform &t, btVector3 &aabbMin, btVector3 &aabbMax) const {
  const btMatrix3x3 &R = t.getBasis();
  bool axis_aligned = R[0][0] == 1 && R[1][1] == 1 && R[2][2] == 1;
  btStaticPlaneShape::getAabb(t, aabbMin, aabbMax);
  if (axis_aligned) aabbMax.setZ(t.getOrigin().z() + btMax(kGroundSlab, gContactBreakingThreshold));
}

// impulse of a ground contact point on the vehicle over the last step (normal and friction);
// the normal points from body1 to body0 and the impulses push body0 along it
btVector3 vehicle_impulse(const btManifoldPoint &pt, bool veh0) {
  btVector3 j = pt.m_normalWorldOnB * pt.m_appliedImpulse + pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
  return veh0 ? j : -j;
}

extern "C" {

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
  auto &nodes = p->world.law.nodes;
  if (nodes.size() < parts.size()) nodes.resize(parts.size());
  if (nodes[size_t(body)].size() <= size_t(child)) nodes[size_t(body)].resize(size_t(child) + 1);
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
