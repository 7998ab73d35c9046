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
#include "geometry/support.hpp"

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
struct Nearest {
  bool separated = false;  // false: touching or overlapping (no points)
  double distance = 0;
  Eigen::Vector3d on_a{0, 0, 0}, on_b{0, 0, 0};  // world
};

template <typename A, typename B>
Nearest gjk_nearest(const A& a, const fcl::Transform3d& ta, const B& b, const fcl::Transform3d& tb) noexcept {
  const fcl::detail::GJKSolver_indep<double> solver;
  Nearest n;
  double d = 0;
  if (!solver.shapeDistance(a, ta, b, tb, &d, &n.on_a, &n.on_b) || !std::isfinite(d) || d <= 0) return n;
  n.separated = true;
  n.distance = d;
  return n;
}

template <typename A>
Nearest gjk_nearest(const A& a, const fcl::Transform3d& ta, const fcl::CollisionGeometryd& b,
                    const fcl::Transform3d& tb) noexcept {
  switch (b.getNodeType()) {
    case fcl::GEOM_BOX: return gjk_nearest(a, ta, static_cast<const fcl::Boxd&>(b), tb);
    case fcl::GEOM_CYLINDER: return gjk_nearest(a, ta, static_cast<const fcl::Cylinderd&>(b), tb);
    case fcl::GEOM_CONE: return gjk_nearest(a, ta, static_cast<const fcl::Coned&>(b), tb);
    default: return gjk_nearest(a, ta, static_cast<const fcl::Sphered&>(b), tb);
  }
}

Nearest gjk_nearest(const fcl::CollisionGeometryd& ga, const fcl::Transform3d& ta, const fcl::CollisionGeometryd& gb,
                    const fcl::Transform3d& tb) noexcept {
  switch (ga.getNodeType()) {
    case fcl::GEOM_BOX: return gjk_nearest(static_cast<const fcl::Boxd&>(ga), ta, gb, tb);
    case fcl::GEOM_CYLINDER: return gjk_nearest(static_cast<const fcl::Cylinderd&>(ga), ta, gb, tb);
    case fcl::GEOM_CONE: return gjk_nearest(static_cast<const fcl::Coned&>(ga), ta, gb, tb);
    default: return gjk_nearest(static_cast<const fcl::Sphered&>(ga), ta, gb, tb);
  }
}

double gjk_distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) noexcept {
  const Nearest n = gjk_nearest(*a.collisionGeometry(), a.getTransform(), *b.collisionGeometry(), b.getTransform());
  return n.separated ? n.distance : 0.0;
}

// Two curved surfaces (a ball on a lying can, crossed rods...): the vertical
// drop distance of `upper` onto `lower` by Newton's method on their FCL
// distance as upper is lowered by t. That distance is convex in t, so from
// above the touch each step lands at or above it, never inside; from an
// overlap, upper is first lifted clear. False when lowering does not bring
// them together, or the touch is deeper than the lift or farther than it.
constexpr double kCurvedLift = 0.2;       // metres: beyond any contact range (at most 0.1)
constexpr double kCurvedTouch = 1e-7;     // metres: touching
constexpr int kCurvedSteps = 40;

bool curved_on_curved(const fcl::CollisionObjectd& upper, const fcl::CollisionObjectd& lower, double max_tilt,
                      geometry::SurfaceContact& out) noexcept {
  const fcl::CollisionGeometryd& ga = *upper.collisionGeometry();
  const fcl::CollisionGeometryd& gb = *lower.collisionGeometry();
  fcl::Transform3d ta = upper.getTransform();
  const fcl::Transform3d& tb = lower.getTransform();
  const Eigen::Vector3d origin = ta.translation();
  auto lowered = [&](double t) {
    ta.translation() = origin - t * Eigen::Vector3d::UnitZ();
    return gjk_nearest(ga, ta, gb, tb);
  };
  double t = 0;
  Nearest n = lowered(t);
  if (!n.separated) {
    t = -kCurvedLift;
    n = lowered(t);
    if (!n.separated) return false;
  }
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d touch = n.on_b;
  for (int step = 0; step < kCurvedSteps && n.separated && n.distance > kCurvedTouch; ++step) {
    normal = (n.on_a - n.on_b) / n.distance;
    touch = n.on_b;
    if (normal.z() < 1e-3) return false;  // lowering does not close the distance
    t += n.distance / normal.z();
    if (t > kCurvedLift) return false;
    n = lowered(t);
  }
  if (n.separated) touch = n.on_b;
  // Where they meet, both surfaces face the vertical within the tilt.
  if (std::acos(std::clamp(normal.z(), -1.0, 1.0)) > max_tilt) return false;
  out.gap = t;
  out.overlap_fraction = 1;
  out.at = touch.head<2>();
  return true;
}

}  // namespace

std::int32_t GeometryWorld::surface_distance(ObjectIndex a, ObjectIndex b, double* out) const noexcept {
  const Impl& w = *impl_;
  if (!w.placed[a.value()] || !w.placed[b.value()]) return SG_ERR_STATE;
  *out = gjk_distance(*w.proxies[a.value()], *w.proxies[b.value()]);
  return SG_OK;
}

sg_contact_status GeometryWorld::support_contact(const sg_object_view& upper, const sg_object_view& lower,
                                                 double max_tilt, sg_support_contact* out) const noexcept {
  using geometry::SurfaceKind;
  const Impl& w = *impl_;
  if (!w.placed[upper.index] || !w.placed[lower.index]) return SG_CONTACT_ERROR;
  const geometry::SupportSurface bottom = geometry::support_surface(upper, geometry::FaceSide::kBottom, max_tilt);
  const geometry::SupportSurface top = geometry::support_surface(lower, geometry::FaceSide::kTop, max_tilt);
  if (bottom.kind == SurfaceKind::kNone || top.kind == SurfaceKind::kNone) return SG_CONTACT_NOT_APPLICABLE;
  geometry::SurfaceContact contact;
  bool facing = false;
  if (bottom.kind == SurfaceKind::kFace && top.kind == SurfaceKind::kFace) {
    facing = geometry::face_on_face(bottom.face, top.face, contact);
  } else if (top.kind == SurfaceKind::kFace) {
    facing = geometry::curved_on_face(upper, top.face, contact);
  } else if (bottom.kind == SurfaceKind::kFace) {
    facing = geometry::face_on_curved(bottom.face, lower, contact);
  } else {
    facing = curved_on_curved(*w.proxies[upper.index], *w.proxies[lower.index], max_tilt, contact);
  }
  if (!facing) return SG_CONTACT_NONE;
  // Upper rests on lower, not lower on upper: along the vertical through the
  // contact, upper's middle is above lower's. (A gap alone cannot tell two
  // thin plates apart, nor the object centres a plank on a block's edge.)
  double a_low = 0, a_high = 0, b_low = 0, b_high = 0;
  const bool through_a = geometry::vertical_extent(upper, contact.at.x(), contact.at.y(), a_low, a_high);
  const bool through_b = geometry::vertical_extent(lower, contact.at.x(), contact.at.y(), b_low, b_high);
  const bool above = through_a && through_b ? a_low + a_high > b_low + b_high : upper.position[2] > lower.position[2];
  if (!above) return SG_CONTACT_NONE;
  out->gap = contact.gap;
  out->overlap_fraction = contact.overlap_fraction;
  out->bottom_tilt = bottom.tilt;
  out->top_tilt = top.tilt;
  return SG_CONTACT_FOUND;
}

}  // namespace sg
