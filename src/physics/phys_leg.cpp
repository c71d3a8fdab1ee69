// phys_leg.cpp: a stroking part (a compliant landing-gear leg, phys.h's dr_phys_part_law) as a
// massless node between two spring-dampers, solved exactly each step, stroking along its axis.
//
// The leg (spring kl, damper cl) and the ground under its foot (kg, cg; Hunt-Crossley: cg =
// lambda times the ground's own depth) act in series along the contact normal. The node
// between them has no mass, so their forces are equal: with the part's depth x (the rigid
// shape's penetration, its points' depth-weighted mean) and the leg's compression d,
//     kl d + cl d' = kg (x - d) + cg (x' - d')
// a first-order equation for d that both dampers enter with any values. The scaled rule it
// replaces (cs = cg (ks/kg)^2 + cl (ks/kl)^2 on the quasi-static split) is exact only when
// cl / kl = cg / kg: a 1.5 m level drop stroked 11.42 mm against 12.33 mm (docs/physics.md).
// Over a step h the body's contact is implicit (Bullet's soft contact: the force acts with the
// depth and speed at the end of the step), so the node is taken the same way: with v the
// approach speed at the end of the step and x1 = x0 + h v,
//     (cl + cg) (d1 - d0) / h = kg x1 + cg v - (kl + kg) d1
// gives d1 and the force F = kl d1 + cl (d1 - d0) / h = A + B v, affine in v. Each point i of
// the part (depth share w_i, as every part law) gets w_i of it as Bullet's spring-damper: k_i =
// w_i B / (2h), c_i = w_i B / 2 over the depth xe = 2 h A / B. After the solve the node takes
// its step with the solved v. A foot above the ground (x - d <= 0 at the end of the step) carries
// nothing. On the hard stop (d1 would pass the stroke s) the leg is rigid
// and the ground's law acts alone over x - s; while the foot carries nothing the leg extends on
// its own damper, (cl + h kl) d1 = cl d0 (at once without one).
#include "phys_internal.h"

namespace {
// the smallest |cos| of a leg's axis to the normal the node takes (a leg lying flat: 84 deg)
constexpr double kMinCos = 0.1;
// N s/m: the ground's damping under the foot (the ground's own depth xg)
double ground_damping(const ContactLaw &law, double xg) {
  return law.hunt_crossley ? law.hc_lambda * std::max(xg, 0.0) : law.damping;
}
}  // namespace

void leg_prepare(ContactLaw &law, btPersistentManifold *pm, bool veh0, const btCollisionObject *veh, double h) {
  constexpr double kEps = DR_PHYS_SHARE_EPS;
  int n = pm->getNumContacts();
  for (int i = 0; i < n; i++) {
    btManifoldPoint &pi = pm->getContactPoint(i);
    int child = veh0 ? pi.m_index0 : pi.m_index1;
    const dr_phys_part_law *pl = law.law_of(veh, child);
    ContactLaw::LegNode *node = pl ? law.node_of(veh, child) : nullptr;
    if (!node || pl->stiffness <= 0 || pl->broken) continue;
    if (node->n == 0) {  // the part's first point: its points, depth and force law for this step
      double sum = 0;
      for (int j = 0; j < n; j++) {
        const btManifoldPoint &pj = pm->getContactPoint(j);
        if ((veh0 ? pj.m_index0 : pj.m_index1) == child) sum += std::max(-double(pj.getDistance()), kEps);
      }
      double X0 = 0;
      for (int j = 0; j < n; j++) {
        btManifoldPoint &pj = pm->getContactPoint(j);
        if ((veh0 ? pj.m_index0 : pj.m_index1) != child || node->n >= MANIFOLD_CACHE_SIZE) continue;
        double x = std::max(-double(pj.getDistance()), 0.0), w = std::max(-double(pj.getDistance()), kEps) / sum;
        node->pt[node->n] = &pj;
        node->w[node->n++] = w;
        X0 += w * x;
      }
      node->veh = veh;
      node->veh0 = veh0;
      node->X0 = X0;
      // the leg strokes along its axis (the part's z, btCapsuleShapeZ) at angle theta to the
      // normal: its compression is d cos(theta) for the node's travel d along the normal, so
      // along the normal it is a spring kl cos^2, a damper cl cos^2 and a stroke s / cos (the
      // lateral part of its force is the foot's friction's)
      const btCompoundShape *cs = static_cast<const btCompoundShape *>(veh->getCollisionShape());
      btVector3 axis = veh->getWorldTransform().getBasis() * cs->getChildTransform(child).getBasis().getColumn(2);
      btVector3 up = veh0 ? pi.m_normalWorldOnB : -pi.m_normalWorldOnB;
      double cth = std::max(double(btFabs(axis.dot(up))), kMinCos);
      node->c = cth;
      double kg = law.stiffness, kl = pl->stiffness * cth * cth, cl = pl->damping * cth * cth, s = pl->stroke / cth;
      double d0 = node->d;
      double cg = ground_damping(law, X0 - d0);
      node->cg = cg;
      double D = cl + cg + h * (kl + kg);
      double Ad = ((cl + cg) * d0 + h * kg * X0) / D, Bd = h * (h * kg + cg) / D;  // d1 = Ad + Bd v
      // the approach speed now decides stroke or stop (the foot's speed changes little in a step)
      const btManifoldPoint &p0 = *node->pt[0];
      const btRigidBody *body = btRigidBody::upcast(veh);
      btVector3 at = veh0 ? p0.getPositionWorldOnA() : p0.getPositionWorldOnB();
      double v0 = -up.dot(body->getVelocityInLocalPoint(at - body->getCenterOfMassPosition()));
      node->stop = Ad + Bd * v0 >= s;
      if (!node->stop && X0 + h * v0 - (Ad + Bd * v0) <= 0) {
        // the foot stays above the ground (its depth x - d): slack, the leg extends on its own;
        // a negative depth makes Bullet skip the point
        node->A = -1.0;
        node->B = h * kg + cg;
      } else if (node->stop) {
        node->A = kg * (X0 - s);
        node->B = h * kg + cg;
      } else {
        node->A = (kl + cl / h) * Ad - cl * d0 / h;
        node->B = (kl + cl / h) * Bd;
      }
    }
  }
}

void leg_point(const ContactLaw::LegNode &node, double w, double h, double *k, double *c, double *xe) {
  double B = std::max(node.B, 1e-12);
  *k = w * B / (2 * h);
  *c = w * B / 2;
  *xe = 2 * h * node.A / B;
}

void leg_nodes_update(ContactLaw &law, double h) {
  for (size_t b = 0; b < law.nodes.size(); b++)
    for (size_t ch = 0; ch < law.nodes[b].size(); ch++) {
      ContactLaw::LegNode &node = law.nodes[b][ch];
      if (ch >= law.parts[b].size()) continue;
      const dr_phys_part_law &pl = law.parts[b][ch];
      if (pl.stiffness <= 0) continue;
      double cth = node.c;  // this step's axis angle (the last one's while the foot is off)
      double kg = law.stiffness, kl = pl.stiffness * cth * cth, cl = pl.damping * cth * cth, s = pl.stroke / cth;
      double d0 = node.d;
      double lambda = 0, v = 0, d1;
      for (int i = 0; i < node.n; i++) {
        const btManifoldPoint &p = *node.pt[i];
        lambda += p.m_appliedImpulse;
        const btRigidBody *body = btRigidBody::upcast(node.veh);
        btVector3 up = node.veh0 ? p.m_normalWorldOnB : -p.m_normalWorldOnB;
        btVector3 at = node.veh0 ? p.getPositionWorldOnA() : p.getPositionWorldOnB();
        v += node.w[i] * -up.dot(body->getVelocityInLocalPoint(at - body->getCenterOfMassPosition()));
      }
      if (node.n > 0 && lambda > 0 && !pl.broken) {
        if (node.stop) {
          d1 = s;
        } else {
          double D = cl + node.cg + h * (kl + kg);
          d1 = ((cl + node.cg) * d0 + h * kg * node.X0 + h * (h * kg + node.cg) * v) / D;
        }
      } else {
        d1 = cl > 0 ? cl * d0 / (cl + h * kl) : 0.0;  // the foot carries nothing: the leg extends
      }
      node.d_before = d0;
      node.c_before = node.c;
      node.d = std::min(std::max(d1, 0.0), s);
      node.n = 0;
    }
}

extern "C" void dr_phys_part_stroke(const dr_phys *p, int body, int child, double *now, double *before,
                                    double *normal_before) {
  *now = *before = *normal_before = 0;
  const auto &nodes = p->world.law.nodes;
  if (body < 0 || size_t(body) >= nodes.size() || child < 0 || size_t(child) >= nodes[size_t(body)].size()) return;
  const ContactLaw::LegNode &n = nodes[size_t(body)][size_t(child)];
  *now = n.d * n.c;
  *before = n.d_before * n.c_before;
  *normal_before = n.d_before;
}

extern "C" void dr_phys_part_relax(dr_phys *p, double t) {
  auto &law = p->world.law;
  for (size_t b = 0; b < law.nodes.size(); b++)
    for (size_t ch = 0; ch < law.nodes[b].size() && ch < law.parts[b].size(); ch++) {
      const dr_phys_part_law &pl = law.parts[b][ch];
      ContactLaw::LegNode &node = law.nodes[b][ch];
      if (pl.stiffness <= 0) continue;
      node.d_before = node.d;
      node.c_before = node.c;
      node.d = pl.damping > 0 ? node.d * std::exp(-pl.stiffness * t / pl.damping) : 0.0;
    }
}
