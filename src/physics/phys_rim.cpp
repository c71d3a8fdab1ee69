// phys_rim.cpp: the ground contact points of the parts (boxes; cylinders: motor bells, prop
// discs; capsules: legs), droprig's own instead of Bullet's convex-plane test.
//
// Why: Bullet's convex-plane algorithm adds the deepest support vertex of the shape (and, with
// multipoint iterations, the deepest vertices of a few perturbed copies). For a box landing flat
// that gave one corner (three with multipoint iterations, on the first sub-step: the fourth
// only on the next); for a cylinder's face lying flat every rim point is equally deep, the vertex
// Bullet returns is an arbitrary one of them, and the part's whole law then acts at that one
// rim point, up to 89 mm off the centre of a prop disc: a level inverted drop spun up and the
// four arms, equal by symmetry, took 3247 / 3249 / 2967 / 3014 N (docs/physics.md). Here each
// part gets the points of its contact patch:
//   box: its four deepest corners (a face's four; an edge's two and two clear of the ground);
//   cylinder, axis within 45 deg of vertical: four points on the lower rim, at the rim's lowest
//     point and at 90, 180 and 270 deg from it. Flat, all four are equally deep whatever the
//     cross's heading (the part law, shared by depth, then acts at the face's centre); tilted,
//     the deepest leads continuously;
//   cylinder nearer lying on its side: the lowest point of each end rim (the two ends of the
//     line it lies on);
//   capsule: the lowest point of its lower sphere, and of the upper one too when the axis is
//     nearer horizontal than vertical (lying flat: both ends equally).
// The points go into the child's manifold through btManifoldResult::addContactPoint as Bullet's
// algorithm would add its own (the same normal, point on the plane and signed distance; the
// manifold keeps its four points and their warm-start impulses), and the contact law shares
// the part's law over them by depth as for any part (phys_contact.cpp).
#include "phys_internal.h"

namespace {
// the contact point at world point p (on the vehicle) against the plane, if within the
// manifold's breaking threshold (addContactPoint drops it otherwise)
void add_point(const btVector3 &p, const btVector3 &n, const btVector3 &plane_pt, btManifoldResult *out) {
  btScalar d = n.dot(p - plane_pt);
  out->addContactPoint(n, p - n * d, d);
}
}  // namespace

bool add_rim_points(const btCollisionShape *shape, const btTransform &world, const btCollisionObjectWrapper *ground,
                    btPersistentManifold *manifold, btManifoldResult *out) {
  int type = shape->getShapeType();
  if ((type != BOX_SHAPE_PROXYTYPE && type != CYLINDER_SHAPE_PROXYTYPE && type != CAPSULE_SHAPE_PROXYTYPE) || !manifold)
    return false;
  const btStaticPlaneShape *plane = static_cast<const btStaticPlaneShape *>(ground->getCollisionShape());
  const btTransform &G = ground->getWorldTransform();
  btVector3 n = G.getBasis() * plane->getPlaneNormal();
  btVector3 plane_pt = G * (plane->getPlaneNormal() * plane->getPlaneConstant());
  const btVector3 a = world.getBasis().getColumn(2);  // the part's axis (btCylinderShapeZ / btCapsuleShapeZ)
  btScalar an = a.dot(n);
  btVector3 down = an > 0 ? -a : a;  // along the axis towards the ground side
  bool upright = btFabs(an) >= SIMDSQRT12;
  btScalar size = 0;  // m, the part's points lie at least this far apart
  // The manifold's own merging matches a new point to any kept one within the contact breaking
  // threshold (20 mm), closer than the points of a 14 mm motor bell's rim or a 5 mm arm's
  // corners are to each other: points would replace each other. So the points are made anew
  // each step, and each takes the warm-start impulses of the kept point nearest to it on the
  // body (within a quarter of their spacing), as a persistent point would.
  struct Kept {
    btVector3 local;
    btScalar imp, lat1, lat2;
    btVector3 dir1, dir2;
    int life;
  } kept[MANIFOLD_CACHE_SIZE];
  bool veh0 = manifold->getBody0() != ground->getCollisionObject();
  int nk = manifold->getNumContacts();
  for (int k = 0; k < nk; k++) {
    const btManifoldPoint &q = manifold->getContactPoint(k);
    kept[k] = {veh0 ? q.m_localPointA : q.m_localPointB, q.m_appliedImpulse, q.m_appliedImpulseLateral1,
               q.m_appliedImpulseLateral2, q.m_lateralFrictionDir1, q.m_lateralFrictionDir2, q.getLifeTime()};
  }
  manifold->clearManifold();
  out->setPersistentManifold(manifold);
  if (type == BOX_SHAPE_PROXYTYPE) {
    /* the four deepest corners (ties in corner order): a face's four, an edge's two, a corner */
    const btBoxShape *b = static_cast<const btBoxShape *>(shape);
    btVector3 he = b->getHalfExtentsWithMargin();
    size = 2 * btMin(he.x(), btMin(he.y(), he.z()));
    btVector3 p[8];
    btScalar z[8];
    int idx[8];
    for (int k = 0; k < 8; k++) {
      btVector3 l((k & 1) ? he.x() : -he.x(), (k & 2) ? he.y() : -he.y(), (k & 4) ? he.z() : -he.z());
      p[k] = world * l;
      z[k] = n.dot(p[k]);
      idx[k] = k;
    }
    for (int k = 1; k < 8; k++)  // insertion sort: stable, and allocates nothing (std::stable_sort may)
      for (int j = k; j > 0 && z[idx[j]] < z[idx[j - 1]]; j--) std::swap(idx[j], idx[j - 1]);
    for (int k = 0; k < 4; k++) add_point(p[idx[k]], n, plane_pt, out);
  } else if (type == CAPSULE_SHAPE_PROXYTYPE) {
    const btCapsuleShape *c = static_cast<const btCapsuleShape *>(shape);
    btScalar r = c->getRadius(), hh = c->getHalfHeight();
    size = r;
    add_point(world.getOrigin() + down * hh - n * r, n, plane_pt, out);
    if (!upright) add_point(world.getOrigin() - down * hh - n * r, n, plane_pt, out);
  } else {
    const btCylinderShape *c = static_cast<const btCylinderShape *>(shape);
    btVector3 he = c->getHalfExtentsWithMargin();
    btScalar r = he.x(), hh = he.z();
    size = r;  // the rim's points are r apart at least
    // in the rim's plane, the direction of its lowest point (the part's x axis where the face is level)
    // (below 1e-4 of tilt the direction is float noise, and any in the plane will do: all four
    // points are then equally deep; re-projected so that the cross stays in the rim's plane)
    btVector3 e = -n + a * an;
    if (e.length2() < btScalar(1e-8)) e = world.getBasis().getColumn(0);
    e = (e - a * a.dot(e)).normalized();
    btVector3 lo = world.getOrigin() + down * hh;
    if (upright) {
      btVector3 f = a.cross(e);
      add_point(lo + e * r, n, plane_pt, out);
      add_point(lo + f * r, n, plane_pt, out);
      add_point(lo - e * r, n, plane_pt, out);
      add_point(lo - f * r, n, plane_pt, out);
    } else {
      add_point(lo + e * r, n, plane_pt, out);
      add_point(world.getOrigin() - down * hh + e * r, n, plane_pt, out);
    }
  }
  btScalar tol = btScalar(0.25) * size;
  for (int i = 0; i < manifold->getNumContacts(); i++) {
    btManifoldPoint &q = manifold->getContactPoint(i);
    const btVector3 &l = veh0 ? q.m_localPointA : q.m_localPointB;
    int best = -1;
    btScalar bd = tol * tol;
    for (int k = 0; k < nk; k++) {
      btScalar d2 = (kept[k].local - l).length2();
      if (d2 < bd) {
        bd = d2;
        best = k;
      }
    }
    if (best < 0 || q.getDistance() > 0) continue;  // a point the solve skips reports its impulse: none
    q.m_appliedImpulse = kept[best].imp;
    q.m_appliedImpulseLateral1 = kept[best].lat1;
    q.m_appliedImpulseLateral2 = kept[best].lat2;
    q.m_lateralFrictionDir1 = kept[best].dir1;
    q.m_lateralFrictionDir2 = kept[best].dir2;
    q.m_lifeTime = kept[best].life + 1;
  }
  if (manifold->getNumContacts()) out->refreshContactPoints();
  out->setPersistentManifold(nullptr);
  return true;
}
