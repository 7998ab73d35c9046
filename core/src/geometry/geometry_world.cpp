#include "geometry/geometry_world.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cone.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/detail/gjk_solver_indep.h>
#include <vector>

#include "geometry/faces.hpp"

namespace sg {
namespace {

// A tool point is a tiny sphere for FCL.
constexpr double kPointRadius = 1e-4;
// Parked (never placed) slots sit on a line far from any cell.
constexpr double kParkingDistance = 1e7;

// An FCL object whose world box is inflated by the broadphase margin, and
// whose shape can be bound once its type is known (no allocation: a
// shared_ptr copy).
class Proxy : public fcl::CollisionObjectd {
 public:
  Proxy(const std::shared_ptr<fcl::CollisionGeometryd>& shape, std::uint32_t slot)
      : fcl::CollisionObjectd(shape), slot_(slot) {
    setUserData(&slot_);
  }
  void bind(const std::shared_ptr<fcl::CollisionGeometryd>& shape) {
    if (cgeom.get() != shape.get()) {
      cgeom = shape;
      cgeom_const = shape;
    }
  }
  void place(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, double half_margin) {
    setTransform(R, p);
    computeAABB();
    const Eigen::Vector3d m = Eigen::Vector3d::Constant(half_margin);
    aabb.min_ -= m;
    aabb.max_ += m;
  }
  [[nodiscard]] std::uint32_t slot() const { return slot_; }

 private:
  std::uint32_t slot_;
};

// Parked (never placed, or removed) slots sit on a line far from any cell,
// apart from each other.
Eigen::Vector3d parking_position(std::uint32_t slot) {
  return {kParkingDistance + 10.0 * slot, kParkingDistance, kParkingDistance};
}

}  // namespace

struct GeometryWorld::Impl {
  double half_margin = 0;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> shapes;  // per type
  std::vector<std::unique_ptr<Proxy>> proxies;                  // per slot
  std::vector<bool> placed;
  std::vector<Eigen::Vector3d> parking;                         // per slot, far from any cell
  std::vector<fcl::CollisionObjectd*> pending;                  // reserved: no growth
  fcl::DynamicAABBTreeCollisionManagerd broadphase;
};

GeometryWorld::GeometryWorld(const CellModel& model, std::uint32_t capacity, double margin)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.half_margin = margin / 2 + 1e-9;
  for (const ObjectType& t : model.types()) {
    switch (t.shape) {
      case SG_SHAPE_BOX: w.shapes.push_back(std::make_shared<fcl::Boxd>(t.dims[0], t.dims[1], t.dims[2])); break;
      case SG_SHAPE_CYLINDER: w.shapes.push_back(std::make_shared<fcl::Cylinderd>(t.dims[0], t.dims[1])); break;
      case SG_SHAPE_CONE: w.shapes.push_back(std::make_shared<fcl::Coned>(t.dims[0], t.dims[1])); break;
      case SG_SHAPE_SPHERE: w.shapes.push_back(std::make_shared<fcl::Sphered>(t.dims[0])); break;
      default: w.shapes.push_back(std::make_shared<fcl::Sphered>(kPointRadius)); break;
    }
  }
  if (w.shapes.empty()) w.shapes.push_back(std::make_shared<fcl::Sphered>(kPointRadius));
  // FCL computes a shape's local box only for the shape an object is built
  // with; the others are bound later, so compute theirs now.
  for (const auto& shape : w.shapes) shape->computeLocalAABB();
  w.proxies.reserve(capacity);
  std::vector<fcl::CollisionObjectd*> all;
  all.reserve(capacity);
  for (std::uint32_t i = 0; i < capacity; ++i) {
    auto proxy = std::make_unique<Proxy>(w.shapes.front(), i);
    proxy->place(Eigen::Matrix3d::Identity(), parking_position(i), 0);
    all.push_back(proxy.get());
    w.proxies.push_back(std::move(proxy));
  }
  w.placed.assign(capacity, false);
  w.parking.reserve(capacity);
  for (std::uint32_t i = 0; i < capacity; ++i) w.parking.push_back(parking_position(i));
  w.pending.reserve(std::size_t{capacity} * 2);  // a cycle removes and places each slot at most once
  // Never rebalance top-down on the cycle path (it allocates); incremental
  // rebalancing reuses the tree's nodes.
  w.broadphase.max_tree_nonbalanced_level = INT_MAX / 2;
  w.broadphase.registerObjects(all);
  w.broadphase.setup();
}

GeometryWorld::~GeometryWorld() = default;

void GeometryWorld::place(ObjectIndex i, TypeId type, const sg_object_view& pose) noexcept {
  Impl& w = *impl_;
  Proxy& proxy = *w.proxies[i.value()];
  proxy.bind(w.shapes[std::min<std::size_t>(type.value(), w.shapes.size() - 1)]);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(pose.rotation);
  proxy.place(R, Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]), w.half_margin);
  w.placed[i.value()] = true;
  if (w.pending.size() < w.pending.capacity()) w.pending.push_back(&proxy);
}

void GeometryWorld::remove(ObjectIndex i) noexcept {
  Impl& w = *impl_;
  if (!w.placed[i.value()]) return;
  Proxy& proxy = *w.proxies[i.value()];
  proxy.place(Eigen::Matrix3d::Identity(), w.parking[i.value()], 0);
  w.placed[i.value()] = false;
  if (w.pending.size() < w.pending.capacity()) w.pending.push_back(&proxy);
}

void GeometryWorld::commit() noexcept {
  Impl& w = *impl_;
  if (w.pending.empty()) return;
  w.broadphase.update(w.pending);
  w.pending.clear();
}

bool GeometryWorld::near(ObjectIndex a, ObjectIndex b) const noexcept {
  const Impl& w = *impl_;
  return w.placed[a.value()] && w.placed[b.value()] &&
         w.proxies[a.value()]->getAABB().overlap(w.proxies[b.value()]->getAABB());
}

namespace {

struct NearQuery {
  std::uint32_t self;
  ObjectIndex* out;
  std::uint32_t cap;
  std::uint32_t n;
  const std::vector<bool>* placed;
};

bool collect_near(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* q = static_cast<NearQuery*>(data);
  for (fcl::CollisionObjectd* o : {o1, o2}) {
    const std::uint32_t slot = *static_cast<const std::uint32_t*>(o->getUserData());
    if (slot != q->self && (*q->placed)[slot]) {
      if (q->n < q->cap) q->out[q->n++] = ObjectIndex(slot);
      break;
    }
  }
  return false;  // keep going
}

}  // namespace

std::uint32_t GeometryWorld::near_objects(ObjectIndex a, ObjectIndex* out, std::uint32_t cap) const noexcept {
  const Impl& w = *impl_;
  if (!w.placed[a.value()]) return 0;
  NearQuery q{a.value(), out, cap, 0, &w.placed};
  w.broadphase.collide(w.proxies[a.value()].get(), &q, collect_near);
  return q.n;
}

namespace {

// fcl::distance() allocates on every call in FCL 0.7 (its libccd path builds
// each shape with new); FCL's own GJK solver works on the stack. So distances
// go straight to GJKSolver_indep, with the shapes' static types.
template <typename A, typename B>
double gjk_distance(const A& a, const fcl::Transform3d& ta, const B& b, const fcl::Transform3d& tb) noexcept {
  const fcl::detail::GJKSolver_indep<double> solver;
  double d = 0;
  if (!solver.shapeDistance(a, ta, b, tb, &d, nullptr, nullptr)) return 0;  // overlapping
  return std::isfinite(d) ? std::max(0.0, d) : 0.0;
}

template <typename A>
double gjk_distance(const A& a, const fcl::Transform3d& ta, const fcl::CollisionGeometryd& b,
                    const fcl::Transform3d& tb) noexcept {
  switch (b.getNodeType()) {
    case fcl::GEOM_BOX: return gjk_distance(a, ta, static_cast<const fcl::Boxd&>(b), tb);
    case fcl::GEOM_CYLINDER: return gjk_distance(a, ta, static_cast<const fcl::Cylinderd&>(b), tb);
    case fcl::GEOM_CONE: return gjk_distance(a, ta, static_cast<const fcl::Coned&>(b), tb);
    default: return gjk_distance(a, ta, static_cast<const fcl::Sphered&>(b), tb);
  }
}

double gjk_distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) noexcept {
  const fcl::CollisionGeometryd& ga = *a.collisionGeometry();
  const fcl::CollisionGeometryd& gb = *b.collisionGeometry();
  const fcl::Transform3d& ta = a.getTransform();
  const fcl::Transform3d& tb = b.getTransform();
  switch (ga.getNodeType()) {
    case fcl::GEOM_BOX: return gjk_distance(static_cast<const fcl::Boxd&>(ga), ta, gb, tb);
    case fcl::GEOM_CYLINDER: return gjk_distance(static_cast<const fcl::Cylinderd&>(ga), ta, gb, tb);
    case fcl::GEOM_CONE: return gjk_distance(static_cast<const fcl::Coned&>(ga), ta, gb, tb);
    default: return gjk_distance(static_cast<const fcl::Sphered&>(ga), ta, gb, tb);
  }
}

}  // namespace

std::int32_t GeometryWorld::surface_distance(ObjectIndex a, ObjectIndex b, double* out) const noexcept {
  const Impl& w = *impl_;
  if (!w.placed[a.value()] || !w.placed[b.value()]) return SG_ERR_STATE;
  *out = gjk_distance(*w.proxies[a.value()], *w.proxies[b.value()]);
  return SG_OK;
}

std::int32_t GeometryWorld::support_contact(const sg_object_view& upper, const sg_object_view& lower,
                                            double max_tilt, sg_support_contact* out) const noexcept {
  geometry::Face bottom, top;
  if (!geometry::support_face(upper, geometry::FaceSide::kBottom, max_tilt, bottom) ||
      !geometry::support_face(lower, geometry::FaceSide::kTop, max_tilt, top)) {
    return SG_DOES_NOT_HOLD;
  }
  double distance = 0;
  if (const std::int32_t s = surface_distance(ObjectIndex(upper.index), ObjectIndex(lower.index), &distance);
      s < 0) {
    return s;
  }
  // The faces' height difference tells above from beside or below: a positive
  // one means the upper face is above, and the FCL distance is the clearance;
  // otherwise the faces interpenetrate (or the object is beside or under),
  // and the gap is that negative height difference.
  const double face_height = bottom.centroid.z() - top.centroid.z();
  out->gap = face_height > 0 ? distance : face_height;
  const double smaller = std::min(geometry::projected_area(bottom.polygon), geometry::projected_area(top.polygon));
  out->overlap_fraction = smaller > 0 ? geometry::projected_overlap(bottom.polygon, top.polygon) / smaller : 0;
  out->bottom_tilt = bottom.tilt;
  out->top_tilt = top.tilt;
  return SG_HOLDS;
}

}  // namespace sg
