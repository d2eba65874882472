#include "occlusion_control.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "posecast/core/joints.h"
#include "posecast/scenarios/occluders.h"
#include "posecast/scenarios/occlusion.h"

namespace posecast {
namespace {

constexpr double kNearClearanceM = 0.3;   // occluder to sensor, along the line of sight
constexpr double kBodyClearanceM = 0.15;  // occluder to the nearest body point
constexpr int kScanSteps = 24;
constexpr int kBisectSteps = 16;

// The body as the rays of its pixels, and the frame's line of sight.
struct BodyView {
  std::vector<CastRay> rays;  // body pixels the fixed occluders leave visible
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> aim;                     // the point is on an aimed-at part
  int total = 0;                             // body pixels
  int fixed_hidden = 0;                      // of them hidden by the fixed occluders
  Eigen::Vector3d origin, forward, lateral;  // sensor centre; horizontal axes
  double aim_distance = 0;                   // of the aim's centroid along forward
  double near_distance = 0;                  // of the nearest body point along forward
  double aim_lateral = 0, body_lateral = 0;  // mean lateral coordinates (side of the aim)
};

// Spreads of the body and the aim on the vertical plane `distance` along forward.
struct PlaneSpread {
  double aim_lo = 0, aim_hi = 0, aim_top = 0, aim_bottom = 0;
  double body_lo = 0, body_hi = 0, body_top = 0;
};

PlaneSpread SpreadAt(const BodyView& v, double distance) {
  PlaneSpread s;
  s.aim_lo = s.body_lo = std::numeric_limits<double>::infinity();
  s.aim_hi = s.body_hi = s.aim_top = s.body_top = -std::numeric_limits<double>::infinity();
  s.aim_bottom = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < v.points.size(); ++i) {
    const Eigen::Vector3d d = v.points[i] - v.origin;
    const double along = d.dot(v.forward);
    if (along <= 1e-6) continue;
    const double k = distance / along;
    const double q = k * d.dot(v.lateral);
    const double z = v.origin.z() + k * d.z();
    s.body_lo = std::min(s.body_lo, q);
    s.body_hi = std::max(s.body_hi, q);
    s.body_top = std::max(s.body_top, z);
    if (!v.aim[i]) continue;
    s.aim_lo = std::min(s.aim_lo, q);
    s.aim_hi = std::max(s.aim_hi, q);
    s.aim_top = std::max(s.aim_top, z);
    s.aim_bottom = std::min(s.aim_bottom, z);
  }
  return s;
}

// Lateral and depth extents of a local mesh turned by yaw_deg, scaled.
Eigen::Vector2d Extents(const TriangleMesh& m, double yaw_deg, double scale) {
  if (m.vertex_count() == 0) return Eigen::Vector2d::Zero();
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(yaw_deg * M_PI / 180).toRotationMatrix();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e30), hi = -lo;
  for (int i = 0; i < m.vertex_count(); ++i) {
    const Eigen::Vector2d p = scale * (r * m.vertices.col(i).head<2>().cast<double>());
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

// Centres a mesh's footprint on the origin and stands it on z = 0.
void StandOnFloor(TriangleMesh* m) {
  if (m->vertex_count() == 0) return;
  const Eigen::Vector3f lo = m->vertices.rowwise().minCoeff();
  const Eigen::Vector3f hi = m->vertices.rowwise().maxCoeff();
  const Eigen::Vector3f shift(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, -lo.z());
  m->vertices.colwise() += shift;
}

}  // namespace

StatusOr<std::unique_ptr<OcclusionPlacer>> OcclusionPlacer::Create(
    const ScenarioOcclusion& block, std::vector<TriangleMesh> furniture, int threads) {
  std::unique_ptr<OcclusionPlacer> p(new OcclusionPlacer());
  p->threads_ = threads;
  p->block_ = block;
  // the parts (sorted) all in the legs group
  POSECAST_ASSIGN_OR_RETURN(const std::vector<uint8_t> legs, ExpandOcclusionParts({"legs"}));
  p->legs_only_ = !block.parts.empty() &&
                  std::includes(legs.begin(), legs.end(), block.parts.begin(), block.parts.end());
  for (TriangleMesh& m : furniture) {
    m.vertex_part.clear();
    StandOnFloor(&m);
  }
  p->furniture_ = std::move(furniture);
  POSECAST_ASSIGN_OR_RETURN(p->caster_, RayCaster::Create());
  return p;
}

OccluderShape OcclusionPlacer::DrawShape(OccluderKind kind, Rng& rng) const {
  OccluderShape s;
  s.kind = kind;
  s.along = rng.Uniform(block_.distance_min, block_.distance_max);
  s.side = rng.Uniform() < 0.5 ? -1 : 1;
  // only the lower body is hidden first by an occluder that grows from the floor; with no parts
  // named, half of the floor-standing occluders rise and half slide
  const bool lower = legs_only_;
  const double coin = rng.Uniform();
  const bool can_rise =
      kind == OccluderKind::kBox || kind == OccluderKind::kCylinder || kind == OccluderKind::kWall;
  s.rise = can_rise && (lower || (block_.parts.empty() && coin < 0.5));
  // aimed above the legs, boxes and pillars hang at the parts' height (carried, or on a shelf)
  s.floating = !block_.parts.empty() && !lower &&
               (kind == OccluderKind::kBox || kind == OccluderKind::kCylinder);
  s.width_factor = rng.Uniform(1.15, 1.6);
  s.depth_m = kind == OccluderKind::kWall ? rng.Uniform(0.08, 0.2) : rng.Uniform(0.25, 0.6);
  s.height_factor = rng.Uniform(1.05, 1.3);
  s.furniture = furniture_.empty() ? 0 : static_cast<int>(rng.UniformInt(furniture_.size()));
  s.scale = rng.Uniform(0.85, 1.2);
  s.yaw_deg = 90.0 * static_cast<double>(rng.UniformInt(4)) + rng.Uniform(-15, 15);
  if (kind == OccluderKind::kPerson) s.yaw_deg = (s.side > 0 ? 180 : 0) + rng.Uniform(-20, 20);
  s.door_shift = rng.Uniform(-0.15, 0.15);
  return s;
}

StatusOr<std::optional<PlacedOccluder>> OcclusionPlacer::Place(const OcclusionView& view,
                                                               double target,
                                                               const OccluderShape& shape) {
  const Camera& cam = *view.camera;
  const GeometryFrame& g = *view.amodal;
  // the body's rays, and which of them the fixed occluders hide already
  BodyView v;
  v.origin = cam.pose.centre;
  std::vector<const TriangleMesh*> fixed;
  for (const TriangleMesh& m : *view.fixed) fixed.push_back(&m);
  POSECAST_RETURN_IF_ERROR(caster_->SetStatic(fixed));
  POSECAST_RETURN_IF_ERROR(caster_->SetMovable(TriangleMesh{}));
  std::vector<CastRay> all;
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> aim;
  for (size_t i = 0; i < g.pixel_count(); ++i) {
    if (g.hit_kind[i] != static_cast<uint8_t>(HitKind::kBody)) continue;
    CastRay r;
    const Eigen::Vector3d d =
        PixelDirection(cam, static_cast<double>(i % g.width), static_cast<double>(i / g.width));
    r.origin = v.origin.cast<float>();
    r.direction = d.cast<float>();
    r.tnear = 1e-3f;
    r.tfar = g.range_m[i] - 1e-3f;
    all.push_back(r);
    points.push_back(v.origin + d * static_cast<double>(g.range_m[i]));
    aim.push_back(block_.parts.empty() ||
                  std::binary_search(block_.parts.begin(), block_.parts.end(), g.body_part[i]));
  }
  v.total = static_cast<int>(all.size());
  if (v.total == 0) return std::optional<PlacedOccluder>{};
  if (std::find(aim.begin(), aim.end(), true) == aim.end()) aim.assign(aim.size(), true);
  std::vector<uint8_t> hidden;
  if (!fixed.empty())
    caster_->Occluded(all, &hidden, threads_);
  else
    hidden.assign(all.size(), 0);
  Eigen::Vector3d aim_centre = Eigen::Vector3d::Zero();
  int aim_count = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    if (aim[i]) aim_centre += points[i], ++aim_count;
    if (hidden[i]) {
      ++v.fixed_hidden;
      continue;
    }
    v.rays.push_back(all[i]);
  }
  aim_centre /= aim_count;
  const double base = static_cast<double>(v.fixed_hidden) / v.total;
  if (target <= base + 0.5 / v.total) return std::optional<PlacedOccluder>{};
  // the horizontal line of sight to the aim, and its lateral axis
  Eigen::Vector3d f = aim_centre - v.origin;
  f.z() = 0;
  if (f.norm() < 1e-3) f = cam.pose.R.row(2).transpose(), f.z() = 0;
  if (f.norm() < 1e-6) f = Eigen::Vector3d::UnitX();
  v.forward = f.normalized();
  v.lateral = Eigen::Vector3d::UnitZ().cross(v.forward).normalized();
  v.aim_distance = (aim_centre - v.origin).dot(v.forward);
  v.near_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i)
    v.near_distance = std::min(v.near_distance, (points[i] - v.origin).dot(v.forward));
  if (view.body)  // parts outside the image or behind others are as solid
    for (int i = 0; i < view.body->vertex_count(); ++i)
      v.near_distance = std::min(
          v.near_distance, (view.body->vertices.col(i).cast<double>() - v.origin).dot(v.forward));
  // a sliding occluder comes from the side the aimed-at parts lie on (the line of sight runs
  // through them, so the body's centre is on the other side), else from the drawn side
  double body_lateral = 0;
  for (const Eigen::Vector3d& p : points) body_lateral += (p - v.origin).dot(v.lateral);
  body_lateral /= static_cast<double>(points.size());
  // (per frame only: a sequence's occluder keeps its drawn side, so that it does not jump)
  const int side = !block_.per_frame      ? shape.side
                   : body_lateral > 0.03  ? -1
                   : body_lateral < -0.03 ? 1
                                          : shape.side;
  v.points = std::move(points);
  v.aim = std::move(aim);

  // the local mesh, its control axis and extents
  const bool door = shape.kind == OccluderKind::kDoorframe;
  const bool furniture = shape.kind == OccluderKind::kFurniture;
  const bool person = shape.kind == OccluderKind::kPerson;
  if (furniture && furniture_.empty())
    return InternalError("occlusion: no furniture meshes to place");
  if (person && !view.person) return InternalError("occlusion: no second person to place");
  // along the line of sight: clear of the sensor and of the body
  // along the line of sight, clear of the sensor and of the body; NaN where there is no room (a
  // sensor above the person looks down past any floor-standing occluder's place)
  auto place_distance = [&](double along, double depth) {
    const double lo = kNearClearanceM + depth / 2;
    const double hi = v.near_distance - kBodyClearanceM - depth / 2;
    return lo <= hi ? std::clamp(along * v.aim_distance, lo, hi) : std::nan("");
  };
  const double lateral_yaw = std::atan2(v.lateral.y(), v.lateral.x());
  std::vector<uint8_t> hit;
  auto fraction_of = [&](const std::vector<Eigen::Affine3d>& t) -> StatusOr<double> {
    POSECAST_RETURN_IF_ERROR(caster_->Place(t));
    caster_->Occluded(v.rays, &hit, threads_);
    return base + static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / v.total;
  };
  auto fraction = [&](const Eigen::Affine3d& t) { return fraction_of({t}); };
  auto frame_at = [&](double distance, double lateral) {
    Eigen::Vector3d p = v.origin + distance * v.forward + lateral * v.lateral;
    p.z() = 0;
    return Eigen::Translation3d(p) * Eigen::AngleAxisd(lateral_yaw, Eigen::Vector3d::UnitZ());
  };

  std::optional<PlacedOccluder> best;
  int option_now = 0, best_option = 0;
  double best_gap = std::numeric_limits<double>::infinity();
  Eigen::Affine3d best_t = Eigen::Affine3d::Identity();
  TriangleMesh best_local;
  auto consider = [&](double got, const Eigen::Affine3d& t, const TriangleMesh* mesh) {
    const double gap = std::abs(got - target);
    if (gap >= best_gap) return;
    best_gap = gap;
    best_t = t;
    if (mesh) best_local = *mesh;
    best_option = option_now;
    if (!best) best = PlacedOccluder{};
    best->predicted = got;
  };
  // furniture: the drawn piece first, then the others while the target is out of reach
  const int options = furniture ? static_cast<int>(furniture_.size()) : 1;
  TriangleMesh local;
  double yaw = 0, scale = 1;
  for (int option = 0; option < options; ++option) {
    if (best && best_gap <= block_.tolerance / 2) break;
    const int chosen = furniture ? (shape.furniture + option) % options : 0;
    option_now = chosen;
    if (furniture) {
      local = furniture_[chosen];
      yaw = shape.yaw_deg;
      scale = shape.scale;
    } else if (person) {
      local = *view.person;
      yaw = shape.yaw_deg + (side != shape.side ? 180 : 0);  // facing the way it slides
    } else if (shape.kind == OccluderKind::kCylinder) {
      local = MakeCylinderMesh(0.5, 1.0, 24);
    } else if (!door) {
      local = MakeWallMesh(1, 1, 1);  // a unit box on the floor, scaled per candidate
    }
    const Eigen::Vector2d ext = Extents(local, yaw, scale);
    // moves towards the sensor when the kind cannot reach the target from where it was drawn
    const double alongs[] = {shape.along, shape.along * 0.7, shape.along * 0.5, 0.2};
    for (double along : alongs) {
      if (best && best_gap <= block_.tolerance / 2) break;
      if (door) {
        const double depth = 0.15;
        const double distance = place_distance(along, depth);
        const PlaneSpread s = SpreadAt(v, distance);
        const double width = s.body_hi - s.body_lo;
        const double centre = 0.5 * (s.body_lo + s.body_hi) +
                              shape.door_shift * distance / std::max(v.aim_distance, 1e-3);
        // the lintel clear of the head: the opening is 0.25 m taller than the body on this plane
        const double height = std::max(2.5, s.body_top + 0.6);
        const double total = width + 4.0;
        const Eigen::Affine3d t = frame_at(distance, centre) * Eigen::Affine3d::Identity();
        // the doorway as three boxes (two walls and the lintel) of the unit box, moved per opening
        POSECAST_RETURN_IF_ERROR(caster_->SetMovable(MakeWallMesh(1, 1, 1)));
        const double opening_height = height - 0.35;
        auto pieces = [&](double opening) {
          const double side = std::max(0.01, (total - opening) / 2);
          const double x = (opening + side) / 2;
          return std::vector<Eigen::Affine3d>{
              t * Eigen::Translation3d(-x, 0, 0) * Eigen::Scaling(side, depth, height),
              t * Eigen::Translation3d(x, 0, 0) * Eigen::Scaling(side, depth, height),
              t * Eigen::Translation3d(0, 0, opening_height) *
                  Eigen::Scaling(opening + 0.02, depth, height - opening_height)};
        };
        // the hidden share falls as the opening widens: bisect on the opening
        double lo = 0.02, hi = width + 0.4;
        for (int it = 0; it < kBisectSteps + 4; ++it) {
          const double opening = it == 0 ? lo : it == 1 ? hi : 0.5 * (lo + hi);
          POSECAST_ASSIGN_OR_RETURN(const double got, fraction_of(pieces(opening)));
          const double gap = std::abs(got - target);
          if (gap < best_gap) {
            const TriangleMesh m = MakeDoorwayMesh(total, opening, height, opening_height, depth);
            consider(got, t, &m);
          }
          if (best_gap <= block_.tolerance / 4) break;
          if (it == 0 && got < target) break;  // even the narrowest opening hides too little
          if (it >= 1) (got > target ? lo : hi) = opening;
          if (it == 1 && got > target) break;  // the door hides too much fully open
        }
        continue;
      }
      const double depth = furniture || person                     ? ext.y()
                           : shape.kind == OccluderKind::kCylinder ? 0.0
                                                                   : shape.depth_m;
      POSECAST_RETURN_IF_ERROR(caster_->SetMovable(local));
      const double distance0 = place_distance(along, depth > 0 ? depth : 0.4);
      if (std::isnan(distance0)) continue;
      const PlaneSpread s = SpreadAt(v, distance0);
      if (shape.rise) {
        const double w = (s.aim_hi - s.aim_lo) * shape.width_factor + 0.1;
        const double d = shape.kind == OccluderKind::kCylinder ? w : depth;
        const double distance = place_distance(along, d);
        const PlaneSpread sd = SpreadAt(v, distance);
        const double centre = 0.5 * (sd.aim_lo + sd.aim_hi);
        const double wd = (sd.aim_hi - sd.aim_lo) * shape.width_factor + 0.1;
        const double dd = shape.kind == OccluderKind::kCylinder ? wd : depth;
        double lo = 0, hi = sd.body_top + 0.1;
        auto at = [&](double h) {
          return frame_at(distance, centre) * Eigen::Scaling(wd, dd, std::max(h, 1e-3));
        };
        POSECAST_ASSIGN_OR_RETURN(const double top, fraction(at(hi)));
        consider(top, at(hi), nullptr);
        if (top < target) continue;
        for (int it = 0; it < kBisectSteps && best_gap > block_.tolerance / 4; ++it) {
          const double h = 0.5 * (lo + hi);
          POSECAST_ASSIGN_OR_RETURN(const double got, fraction(at(h)));
          consider(got, at(h), nullptr);
          (got < target ? lo : hi) = h;
        }
        continue;
      }
      // sliding: from beside the body on the shape's side across to the other side
      double w = 0, height = 0, d = depth, bottom = 0;
      if (furniture || person) {
        w = ext.x();
      } else {
        w = std::max(0.2, (s.aim_hi - s.aim_lo) * shape.width_factor * 0.6);
        if (shape.kind == OccluderKind::kWall) w = (s.body_hi - s.body_lo) + 2.0;
        if (shape.kind == OccluderKind::kCylinder) d = w;
        height = std::max(0.3, s.aim_top * shape.height_factor + 0.05);
        if (shape.floating) {
          bottom = std::max(0.0, s.aim_bottom - 0.05);
          height = std::max(0.1, s.aim_top + 0.05 - bottom);
        }
      }
      const double distance = place_distance(along, d > 0 ? d : 0.4);
      if (std::isnan(distance)) continue;
      const PlaneSpread sd = SpreadAt(v, distance);
      auto at = [&](double c) {
        Eigen::Affine3d t =
            frame_at(distance, c) * Eigen::AngleAxisd(yaw * M_PI / 180, Eigen::Vector3d::UnitZ());
        if (furniture) t = t * Eigen::Scaling(scale);
        if (!furniture && !person)
          t = t * Eigen::Translation3d(0, 0, bottom) * Eigen::Scaling(w, d, height);
        return t;
      };
      const double c0 = side > 0 ? sd.body_hi + w / 2 + 0.02 : sd.body_lo - w / 2 - 0.02;
      const double c1 = side > 0 ? sd.body_lo - w / 2 - 0.02 : sd.body_hi + w / 2 + 0.02;
      double prev_c = c0;
      for (int k = 1; k <= kScanSteps; ++k) {
        const double c = c0 + (c1 - c0) * k / kScanSteps;
        POSECAST_ASSIGN_OR_RETURN(const double got, fraction(at(c)));
        consider(got, at(c), nullptr);
        if (got >= target) {
          // the first crossing: bisect between the last sample below and this one
          double lo = prev_c, hi = c;
          for (int it = 0; it < kBisectSteps && best_gap > block_.tolerance / 4; ++it) {
            const double m = 0.5 * (lo + hi);
            POSECAST_ASSIGN_OR_RETURN(const double gm, fraction(at(m)));
            consider(gm, at(m), nullptr);
            (gm < target ? lo : hi) = m;
          }
          break;
        }
        prev_c = c;
      }
    }
  }
  // an occluder that hides nothing is not placed (a view with no room for it)
  if (!best || best->predicted <= base) return std::optional<PlacedOccluder>{};
  best->kind = shape.kind;
  if (furniture) local = furniture_[best_option];
  best->mesh = door ? best_local : local;
  TransformMesh(&best->mesh, best_t);
  return best;
}

}  // namespace posecast
