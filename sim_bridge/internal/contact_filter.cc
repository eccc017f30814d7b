#include "sim_bridge/internal/contact_filter.h"

#include <algorithm>
#include <cmath>

namespace burrow::sim::internal {
namespace {

// Kept beyond the margin before a pair is dropped, against rounding in the colliders.
constexpr double kCullSlack = 1e-3;  // m

bool Primitive(int type) {
  return type == mjGEOM_SPHERE || type == mjGEOM_CAPSULE || type == mjGEOM_ELLIPSOID ||
         type == mjGEOM_CYLINDER || type == mjGEOM_BOX;
}

// MuJoCo 2.2.2's built-in filter (mj_contactFilter, engine_collision_driver.c): 1 discards.
bool BuiltInDiscards(const mjModel* m, int g1, int g2) {
  if (!(m->geom_contype[g1] & m->geom_conaffinity[g2]) && !(m->geom_contype[g2] & m->geom_conaffinity[g1])) {
    return true;
  }
  const int weld1 = m->body_weldid[m->geom_bodyid[g1]];
  const int weld2 = m->body_weldid[m->geom_bodyid[g2]];
  if (weld1 == weld2) return true;
  const bool filter_parent = !(m->opt.disableflags & mjDSBL_FILTERPARENT) && weld1 != 0 && weld2 != 0;
  return filter_parent && (weld1 == m->body_weldid[m->body_parentid[weld2]] ||
                           weld2 == m->body_weldid[m->body_parentid[weld1]]);
}

// True when geom `other`'s bounding sphere, grown by `reach`, lies wholly outside box `box`.
bool SphereOutsideBox(const mjModel* m, const mjData* d, int box, int other, double reach) {
  const mjtNum* centre = d->geom_xpos + 3 * other;
  const mjtNum* pos = d->geom_xpos + 3 * box;
  const mjtNum* rot = d->geom_xmat + 9 * box;  // row-major; column k is the box's axis k
  const mjtNum* half = m->geom_size + 3 * box;
  const double v[3] = {centre[0] - pos[0], centre[1] - pos[1], centre[2] - pos[2]};
  const double radius = m->geom_rbound[other] + reach;
  double outside_sq = 0.0;
  // The thin axis first: a pipe stave's z is its thickness, and one axis usually decides.
  for (int k = 2; k >= 0; --k) {
    const double excess = std::fabs(rot[k] * v[0] + rot[3 + k] * v[1] + rot[6 + k] * v[2]) - half[k];
    if (excess > radius) return true;
    if (excess > 0.0) outside_sq += excess * excess;
  }
  return outside_sq > radius * radius;
}

}  // namespace

int CullingContactFilter(const mjModel* m, mjData* d, int g1, int g2) {
  if (BuiltInDiscards(m, g1, g2)) return 1;
  const int type1 = m->geom_type[g1];
  const int type2 = m->geom_type[g2];
  if ((type1 != mjGEOM_BOX && type2 != mjGEOM_BOX) || !Primitive(type1) || !Primitive(type2)) return 0;
  // The margin the narrow phase would use (mj_assignMargin).
  const double margin = (m->opt.enableflags & mjENBL_OVERRIDE)
                            ? m->opt.o_margin
                            : std::max(m->geom_margin[g1], m->geom_margin[g2]);
  const double reach = margin + kCullSlack;
  if (type2 == mjGEOM_BOX && SphereOutsideBox(m, d, g2, g1, reach)) return 1;
  if (type1 == mjGEOM_BOX && SphereOutsideBox(m, d, g1, g2, reach)) return 1;
  return 0;
}

void InstallContactFilter() { mjcb_contactfilter = CullingContactFilter; }

}  // namespace burrow::sim::internal
