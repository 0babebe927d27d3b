#include "perception/perceive.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "hw/camera_model.h"
#include "io/error.h"
#include "io/stable_sort.h"

namespace bodyspace::perception {

const char* ToString(PerceptionStatus status) {
  switch (status) {
    case PerceptionStatus::kSuccess:
      return "success";
    case PerceptionStatus::kInvalidOptions:
      return "invalid-options";
  }
  return "unknown";
}

bool UncertaintyOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) *error = field + " = " + std::to_string(value) + ": " + rule;
    return false;
  };
  for (auto [name, v] : {std::pair{"cylinder_scale_low", cylinder_scale_low},
                         {"cylinder_scale_high", cylinder_scale_high},
                         {"box_scale_low", box_scale_low},
                         {"box_scale_high", box_scale_high},
                         {"yaw_scale_low", yaw_scale_low},
                         {"yaw_scale_high", yaw_scale_high}}) {
    if (!(v > 0.0 && v < 100.0)) return fail(name, v, "must be in (0, 100)");
  }
  if (!(low_noise_sigma > 0.0 && high_noise_sigma > low_noise_sigma && high_noise_sigma < 0.1))
    return fail("high_noise_sigma", high_noise_sigma, "must exceed low_noise_sigma > 0 (m)");
  if (!(min_sigma_xy >= 0.0 && min_sigma_xy < 0.01))
    return fail("min_sigma_xy", min_sigma_xy, "must be in [0, 0.01) m");
  if (!(min_sigma_yaw >= 0.0 && min_sigma_yaw < 0.1))
    return fail("min_sigma_yaw", min_sigma_yaw, "must be in [0, 0.1) rad");
  if (!(partial_top_bias >= 0.0 && partial_top_bias < 10.0))
    return fail("partial_top_bias", partial_top_bias, "must be in [0, 10)");
  if (!(full_top_share > 0.0 && full_top_share <= 1.0))
    return fail("full_top_share", full_top_share, "must be in (0, 1]");
  if (!(unknown_bound_xy > 0.0 && unknown_bound_xy <= 1.0))
    return fail("unknown_bound_xy", unknown_bound_xy, "must be in (0, 1] m");
  if (!(unknown_bound_yaw > 0.0 && unknown_bound_yaw <= M_PI))
    return fail("unknown_bound_yaw", unknown_bound_yaw, "must be in (0, pi] rad");
  return true;
}

bool PerceptionOptions::IsValid(std::string* error) const {
  std::string e;
  auto nested = [&](bool ok, const char* name) {
    if (!ok && error != nullptr) *error = std::string(name) + "." + e;
    return ok;
  };
  if (!nested(tray.IsValid(&e), "tray") || !nested(clusters.IsValid(&e), "clusters") ||
      !nested(split.IsValid(&e), "split") || !nested(classifier.IsValid(&e), "classifier") ||
      !nested(pose.IsValid(&e), "pose") || !nested(holes.IsValid(&e), "holes") ||
      !nested(uncertainty.IsValid(&e), "uncertainty")) {
    return false;
  }
  if (!(resplit_inlier_share >= 0.0 && resplit_inlier_share <= 1.0)) {
    if (error != nullptr) {
      *error =
          "resplit_inlier_share = " + std::to_string(resplit_inlier_share) + ": must be in [0, 1]";
    }
    return false;
  }
  if (max_kmeans_parts < 1 || max_kmeans_parts > 16) {
    if (error != nullptr) {
      *error = "max_kmeans_parts = " + std::to_string(max_kmeans_parts) + ": must be in 1..16";
    }
    return false;
  }
  if (!(max_separation_push >= 0.0 && max_separation_push < 0.05)) {
    if (error != nullptr) {
      *error = "max_separation_push = " + std::to_string(max_separation_push) +
               ": must be in [0, 0.05) m";
    }
    return false;
  }
  return true;
}

std::string PerceptionSummary::BriefReport() const {
  std::ostringstream s;
  if (!IsSuccess()) {
    s << "perceive: " << ToString(status) << ": " << message;
    return s.str();
  }
  s.precision(3);
  s << "perceive: " << objects << " objects (" << stands << " stands, " << parts << " parts, "
    << filled_holes << "/" << holes << " holes filled) from " << clusters << " clusters";
  if (split_clusters > 0) s << " (" << split_clusters << " split)";
  if (unexplained > 0) s << ", " << unexplained << " unexplained";
  if (frames > 1) s << ", " << frames << " frames fused";
  s << ", " << std::fixed << 1e3 * total_time << " ms";
  return s.str();
}

std::string PerceptionSummary::FullReport() const {
  std::ostringstream s;
  s << "Perception summary\n"
    << "  status          " << ToString(status) << (message.empty() ? "" : ": " + message) << "\n"
    << "  input points    " << input_points << "\n"
    << "  in tray volume  " << cropped_points << "\n"
    << "  tray plane      tilt " << plane_tilt_deg << " deg, sigma " << 1e3 * plane_sigma
    << " mm, objects above " << 1e3 * height_cut << " mm (" << tray_inliers << " inliers)\n"
    << "  object points   " << object_points << "\n"
    << "  clusters        " << clusters << " (" << split_clusters << " split, " << unexplained
    << " unexplained, " << absorbed << " absorbed into holes)\n"
    << "  objects         " << objects << " (" << stands << " stands, " << parts << " parts)\n"
    << "  holes           " << holes << " (" << filled_holes << " filled)\n";
  for (const std::string& n : notes) s << "  note            " << n << "\n";
  s << "  times           extract " << 1e3 * extract_time << " ms, cluster+classify "
    << 1e3 * cluster_time << " ms, pose+holes " << 1e3 * pose_time << " ms, total "
    << 1e3 * total_time << " ms\n";
  return s.str();
}

cv::Mat FuseDepthFrames(const std::vector<cv::Mat>& depths, double window) {
  if (depths.empty()) throw Error("fuse depth frames: no frame given");
  for (const cv::Mat& d : depths) {
    if (d.type() != CV_32FC1 || d.size() != depths[0].size())
      throw Error("fuse depth frames: frames must be CV_32FC1 of one size");
  }
  if (depths.size() == 1) return depths[0].clone();
  const std::size_t n = depths.size();
  cv::Mat out(depths[0].size(), CV_32FC1, cv::Scalar(0.0f));
  std::vector<float> v;
  v.reserve(n);
  const float w = static_cast<float>(window);
  for (int r = 0; r < out.rows; ++r) {
    float* o = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      v.clear();
      for (const cv::Mat& d : depths) {
        const float z = d.ptr<float>(r)[c];
        if (z > 0.0f && std::isfinite(z)) v.push_back(z);
      }
      if (2 * v.size() < n) continue;
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      const float median = v[v.size() / 2];
      double sum = 0.0;
      int count = 0;
      for (const float z : v) {
        if (std::abs(z - median) <= w) sum += z, ++count;
      }
      o[c] = static_cast<float>(sum / count);
    }
  }
  return out;
}

io::Points3 FramePoints(const io::Frame& frame) {
  if (frame.more_depths.empty()) {
    return hw::CameraModel(frame.camera).DepthToValidWorldPoints(frame.depth);
  }
  std::vector<cv::Mat> all{frame.depth};
  all.insert(all.end(), frame.more_depths.begin(), frame.more_depths.end());
  return hw::CameraModel(frame.camera).DepthToValidWorldPoints(FuseDepthFrames(all));
}

Perceiver::Perceiver(const io::CellDescription& cell, const PerceptionOptions& options)
    : cell_(cell), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw Error("perception options: " + error);
  const auto start = std::chrono::steady_clock::now();
  refiner_ = std::make_unique<PoseRefiner>(cell_.catalogue, options_.pose);
  setup_time_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Perceiver::~Perceiver() = default;

namespace {

struct Candidate {
  std::vector<int> indices;
  ClusterShape shape;
  Classification classification;
  PoseFit fit;
  double confidence = 0.0;
  bool keep = true;
};

double NormaliseHalfTurn(double yaw) {
  while (yaw > 0.5 * M_PI) yaw -= M_PI;
  while (yaw <= -0.5 * M_PI) yaw += M_PI;
  return yaw;
}

// One line for the summary's notes: enough to find the cluster in the debug overlay and see
// which tolerance it missed.
std::string Describe(const ClusterShape& shape, const Classification& c) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << shape.points << " points at (" << 1e3 * shape.centre.x() << ", "
    << 1e3 * shape.centre.y() << ") mm: " << 1e3 * shape.length << " x " << 1e3 * shape.width
    << " mm, top " << 1e3 * shape.top_height << " mm, upper " << 1e3 * shape.upper_height
    << " mm; nearest " << (c.nearest != nullptr ? c.nearest->name : std::string("none"));
  s.precision(2);
  s << " (cost " << c.cost << ")";
  return s.str();
}

// The id prefix of a kind: "fuse" for "fuse-14x51", "stand" for "stand-3x14".
std::string IdPrefix(const io::ObjectKind& kind) {
  const auto dash = kind.name.find('-');
  std::string p = dash == std::string::npos ? kind.name : kind.name.substr(0, dash);
  return p.empty() ? std::string(kind.IsStand() ? "stand" : "part") : p;
}

io::SceneObject TrayObject(const Candidate& c) {
  io::SceneObject o;
  o.kind = c.classification.kind->name;
  o.position = Eigen::Vector3d(c.fit.pose.xy.x(), c.fit.pose.xy.y(), 0.0);
  o.yaw = c.fit.pose.yaw;
  return o;
}

// The share of a cylinder's top disc seen: its top points over what a whole disc gives from the
// camera (a disc of area A, seen at distance d and incidence theta, covers A cos(theta) f^2 / d^2
// pixels).
double TopShare(const io::ObjectKind& kind, const PoseRefinementOptions& pose,
                const Eigen::Vector2d& centre, const io::Points3& pts,
                const std::vector<int>& indices, const Eigen::Vector3d& camera, double focal) {
  const double r = 0.5 * kind.diameter;
  const Eigen::Vector3d top(centre.x(), centre.y(), kind.height);
  const Eigen::Vector3d ray = camera - top;
  const double d = ray.norm();
  const double cos_incidence = ray.z() / std::max(d, 1e-9);
  if (!(cos_incidence > 0.05)) return 0.0;
  const double expected = M_PI * r * r * cos_incidence * focal * focal / (d * d);
  int seen = 0;
  for (const int i : indices) {
    if (pts(i, 2) < kind.height - pose.top_band) continue;
    if (std::hypot(pts(i, 0) - centre.x(), pts(i, 1) - centre.y()) <= r) ++seen;
  }
  return std::clamp(seen / std::max(expected, 1.0), 0.0, 1.0);
}

// The detection's io::PoseUncertainty in the world frame (the tray's yaw turns the covariance;
// its tilt is a fraction of a degree) and the uncalibrated bounds for the bench.
void StateUncertainty(const UncertaintyOptions& o, const PoseRefinementOptions& pose,
                      const io::ObjectKind& kind, const PoseFit& fit, const io::Points3& pts,
                      const std::vector<int>& indices, const Eigen::Vector3d& camera_in_tray,
                      double focal, double tray_yaw, double noise_sigma, Detection* d) {
  constexpr double kXy99 = 3.0349;   // sqrt of chi^2 with 2 degrees of freedom at 0.99
  constexpr double kYaw99 = 2.5758;  // two-sided normal quantile at 0.99
  const bool cylinder = kind.shape == io::ShapeKind::kCylinder;
  io::PoseUncertainty u;
  if (cylinder) {
    d->top_share = TopShare(kind, pose, fit.pose.xy, pts, indices, camera_in_tray, focal);
  }
  if (!fit.uncertainty.valid) {
    u.covariance_xy = std::pow(o.unknown_bound_xy / kXy99, 2) * Eigen::Matrix2d::Identity();
    u.bound_xy = o.unknown_bound_xy;
    if (!cylinder) {
      u.yaw_variance = std::pow(o.unknown_bound_yaw / kYaw99, 2);
      u.bound_yaw = o.unknown_bound_yaw;
    }
    d->raw_bound_xy = u.bound_xy;
    d->raw_bound_yaw = u.bound_yaw;
    d->object.uncertainty = u;
    return;
  }
  const double c = std::cos(tray_yaw), s = std::sin(tray_yaw);
  Eigen::Matrix2d rot;
  rot << c, -s, s, c;
  u.covariance_xy = rot * fit.uncertainty.covariance_xy * rot.transpose() +
                    o.min_sigma_xy * o.min_sigma_xy * Eigen::Matrix2d::Identity();
  u.covariance_xy = 0.5 * (u.covariance_xy + u.covariance_xy.transpose()).eval();
  const double worst =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(u.covariance_xy, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .maxCoeff();
  double bias = 0.0;
  if (cylinder && d->top_share < o.full_top_share) {
    bias = o.partial_top_bias * 0.5 * kind.diameter * (o.full_top_share - d->top_share) /
           o.full_top_share;
  }
  d->raw_bound_xy = kXy99 * std::sqrt(worst) + bias;
  const double at = std::clamp(
      (noise_sigma - o.low_noise_sigma) / (o.high_noise_sigma - o.low_noise_sigma), 0.0, 1.0);
  auto scale = [at](double low, double high) { return low + at * (high - low); };
  u.bound_xy = (cylinder ? scale(o.cylinder_scale_low, o.cylinder_scale_high)
                         : scale(o.box_scale_low, o.box_scale_high)) *
                   kXy99 * std::sqrt(worst) +
               bias;
  if (!cylinder) {
    u.yaw_variance = fit.uncertainty.yaw_variance + o.min_sigma_yaw * o.min_sigma_yaw;
    d->raw_bound_yaw = kYaw99 * std::sqrt(u.yaw_variance);
    u.bound_yaw = scale(o.yaw_scale_low, o.yaw_scale_high) * d->raw_bound_yaw;
  }
  d->object.uncertainty = u;
}

}  // namespace

PerceptionSummary Perceiver::Run(const io::Points3& world_points, io::Scene* scene,
                                 std::vector<Detection>* detections) const {
  const auto start = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  PerceptionSummary summary;
  const io::Catalogue& catalogue = cell_.catalogue;

  // 1. Crop, tray plane, points above it (tray frame).
  const TrayExtraction tray =
      ExtractObjectPoints(options_.tray, cell_.tray, catalogue, world_points);
  summary.input_points = tray.input_points;
  summary.cropped_points = tray.cropped_points;
  summary.tray_inliers = tray.plane.inliers;
  summary.object_points = static_cast<int>(tray.objects.rows());
  summary.plane_tilt_deg = tray.plane.TiltDegrees();
  summary.plane_sigma = tray.plane.sigma;
  summary.height_cut = tray.plane.height_cut;
  summary.extract_time = since(start);
  const io::Points3& pts = tray.objects;

  // 2. Clusters; those no kind explains are split at their footprint's necks.
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::vector<int>> clusters = ClusterObjectPoints(options_.clusters, pts);
  summary.clusters = static_cast<int>(clusters.size());
  std::vector<Candidate> candidates;
  std::vector<Candidate> unexplained;
  auto classify_all = [&](const std::vector<std::vector<int>>& pieces) {
    std::vector<Candidate> out;
    for (const std::vector<int>& piece : pieces) {
      Candidate p{piece, MeasureCluster(pts, piece), {}, {}, 0.0, true};
      p.classification = ClassifyCluster(options_.classifier, catalogue, p.shape);
      out.push_back(std::move(p));
    }
    return out;
  };
  auto all_explained = [](const std::vector<Candidate>& pieces) {
    return pieces.size() > 1 && std::all_of(pieces.begin(), pieces.end(), [](const Candidate& p) {
             return p.classification.kind != nullptr;
           });
  };
  // k-means divides anything: its parts must also lie as far apart as objects that touch
  // (centres at least 80 % of the sum of the footprint radii), or one object was halved.
  auto apart = [](const std::vector<Candidate>& pieces) {
    for (std::size_t a = 0; a < pieces.size(); ++a) {
      for (std::size_t b = a + 1; b < pieces.size(); ++b) {
        const double d = (pieces[a].shape.centre - pieces[b].shape.centre).norm();
        const double r = pieces[a].classification.kind->FootprintRadius() +
                         pieces[b].classification.kind->FootprintRadius();
        if (d < 0.8 * r) return false;
      }
    }
    return true;
  };
  // Touching objects: first where the footprint narrows (any sizes), then, for touching objects
  // of one size whose necks the outline hides, k-means of the footprint.
  auto split = [&](const std::vector<int>& cluster) {
    std::vector<Candidate> pieces = classify_all(SplitFootprint(options_.split, pts, cluster));
    for (int k = 2; k <= options_.max_kmeans_parts && !all_explained(pieces); ++k) {
      std::vector<Candidate> by_kmeans = classify_all(KMeansFootprint(pts, cluster, k));
      if (all_explained(by_kmeans) && apart(by_kmeans)) pieces = std::move(by_kmeans);
    }
    return pieces;
  };
  for (const std::vector<int>& cluster : clusters) {
    Candidate c{cluster, MeasureCluster(pts, cluster), {}, {}, 0.0, true};
    c.classification = ClassifyCluster(options_.classifier, catalogue, c.shape);
    if (c.classification.kind != nullptr) {
      candidates.push_back(std::move(c));
      continue;
    }
    std::vector<Candidate> pieces = split(cluster);
    if (pieces.size() > 1) ++summary.split_clusters;
    for (Candidate& p : pieces) {
      (p.classification.kind != nullptr ? candidates : unexplained).push_back(std::move(p));
    }
  }
  summary.cluster_time = since(t0);

  // 3. Poses: stands first, so that a part's top seen apart from its stand is recognised.
  t0 = std::chrono::steady_clock::now();
  io::StableSort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.classification.kind->IsStand() > b.classification.kind->IsStand();
  });
  auto fit = [&](Candidate* c) {
    const io::ObjectKind& kind = *c->classification.kind;
    PlanarPose initial;
    // A cylinder's top disc projects onto its footprint, its near wall only inside it, so the
    // top's centroid is an unbiased start; a box's oriented outline is.
    initial.xy = kind.shape == io::ShapeKind::kCylinder ? c->shape.top_centroid : c->shape.centre;
    initial.yaw = kind.shape == io::ShapeKind::kCylinder ? 0.0 : c->shape.yaw;
    c->fit = refiner_->Refine(kind, pts, c->indices, initial);
    // Round parts have no yaw; boxes are taken as symmetric under a half turn (the catalogue's
    // stands are, holes included).
    c->fit.pose.yaw = kind.shape == io::ShapeKind::kBox ? NormaliseHalfTurn(c->fit.pose.yaw) : 0.0;
    const Classification& cl = c->classification;
    // Confidence: how well the class fits and stands apart from the next, times the share of
    // the points the fitted model explains.
    const double class_fit = std::clamp(1.0 - 0.5 * cl.cost, 0.0, 1.0);
    const double class_gap = std::clamp(cl.runner_up - cl.cost, 0.0, 1.0);
    c->confidence = std::clamp(class_fit * class_gap * c->fit.inlier_share, 0.0, 1.0);
  };
  std::vector<Candidate> fitted;
  for (Candidate& c : candidates) {
    fit(&c);
    // A model that explains few of its cluster's points may be two touching objects that
    // passed for one (two fuses in a row look like one fuse seen at a grazing angle): split and
    // keep the pieces when each is explained and they fit clearly better.
    if (c.fit.inlier_share < options_.resplit_inlier_share) {
      std::vector<Candidate> pieces = split(c.indices);
      bool better = pieces.size() > 1;
      double share = 0.0;
      for (Candidate& p : pieces) {
        if (p.classification.kind == nullptr) {
          better = false;
          break;
        }
        fit(&p);
        share += p.fit.inlier_share * static_cast<double>(p.indices.size());
      }
      if (better && share / static_cast<double>(c.indices.size()) > c.fit.inlier_share + 0.1) {
        ++summary.split_clusters;
        for (Candidate& p : pieces) fitted.push_back(std::move(p));
        continue;
      }
    }
    fitted.push_back(std::move(c));
  }
  candidates = std::move(fitted);

  // A part's top seen as its own cluster inside a detected stand's footprint is in a hole.
  for (Candidate& part : candidates) {
    if (part.classification.kind->IsStand()) continue;
    const io::SceneObject po = TrayObject(part);
    for (const Candidate& stand : candidates) {
      if (!stand.keep || !stand.classification.kind->IsStand()) continue;
      io::ObjectKind point_kind = *part.classification.kind;
      point_kind.diameter = 1e-4;
      if (io::FootprintsOverlap(po, point_kind, TrayObject(stand), *stand.classification.kind)) {
        part.keep = false;
        ++summary.absorbed;
        break;
      }
    }
  }

  // Solid objects do not interpenetrate: push overlapping detections apart a little (the less
  // confident one moves, a part rather than a stand), drop one when that is not enough.
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    for (std::size_t j = i + 1; j < candidates.size(); ++j) {
      Candidate& a = candidates[i];
      Candidate& b = candidates[j];
      if (!a.keep || !b.keep) continue;
      const io::ObjectKind& ka = *a.classification.kind;
      const io::ObjectKind& kb = *b.classification.kind;
      if (!io::FootprintsOverlap(TrayObject(a), ka, TrayObject(b), kb)) continue;
      const bool move_b =
          ka.IsStand() != kb.IsStand() ? ka.IsStand() : a.confidence >= b.confidence;
      Candidate& mover = move_b ? b : a;
      const Candidate& fixed = move_b ? a : b;
      Eigen::Vector2d dir = mover.fit.pose.xy - fixed.fit.pose.xy;
      dir = dir.norm() > 1e-9 ? Eigen::Vector2d(dir.normalized()) : Eigen::Vector2d::UnitX();
      const Eigen::Vector2d origin = mover.fit.pose.xy;
      bool separated = false;
      for (double push = 1e-4; push <= options_.max_separation_push + 1e-12; push += 1e-4) {
        mover.fit.pose.xy = origin + push * dir;
        if (!io::FootprintsOverlap(TrayObject(a), ka, TrayObject(b), kb)) {
          separated = true;
          break;
        }
      }
      if (!separated) {
        mover.fit.pose.xy = origin;
        Candidate& dropped = a.confidence >= b.confidence ? b : a;
        dropped.keep = false;
        summary.notes.push_back("dropped (overlaps a more confident detection) " +
                                Describe(dropped.shape, dropped.classification));
        ++summary.unexplained;
      }
    }
  }

  // 4. Names in a stable order, world poses, holes.
  std::vector<Candidate*> kept;
  for (Candidate& c : candidates) {
    if (c.keep) kept.push_back(&c);
  }
  std::sort(kept.begin(), kept.end(), [](const Candidate* a, const Candidate* b) {
    const bool sa = a->classification.kind->IsStand(), sb = b->classification.kind->IsStand();
    if (sa != sb) return sa;
    if (std::abs(a->fit.pose.xy.y() - b->fit.pose.xy.y()) > 1e-6) {
      return a->fit.pose.xy.y() < b->fit.pose.xy.y();
    }
    return a->fit.pose.xy.x() < b->fit.pose.xy.x();
  });
  const Eigen::Isometry3d& world_from_tray = tray.plane.world_from_tray;
  const Eigen::Vector3d tray_x = world_from_tray.linear().col(0);
  const double tray_yaw = std::atan2(tray_x.y(), tray_x.x());
  const Eigen::Vector3d camera_in_tray =
      world_from_tray.inverse() * cell_.camera.world_from_camera.translation();
  std::map<std::string, int> counters;
  scene->frame = "world";
  scene->objects.clear();
  if (detections != nullptr) detections->clear();
  for (Candidate* c : kept) {
    const io::ObjectKind& kind = *c->classification.kind;
    Detection d;
    d.object.kind = kind.name;
    d.object.id = IdPrefix(kind) + std::to_string(++counters[IdPrefix(kind)]);
    d.object.position =
        world_from_tray * Eigen::Vector3d(c->fit.pose.xy.x(), c->fit.pose.xy.y(), 0.0);
    d.object.yaw =
        kind.shape == io::ShapeKind::kBox ? NormaliseHalfTurn(c->fit.pose.yaw + tray_yaw) : 0.0;
    d.object.confidence = std::round(1e3 * c->confidence) / 1e3;
    if (kind.IsStand()) {
      ++summary.stands;
      const io::ObjectKind* part = catalogue.Find(kind.accepts);
      if (part != nullptr) {
        d.holes =
            ObserveHoles(options_.holes, kind, *part, d.object.id, c->fit.pose, pts, c->indices);
        for (HoleObservation& h : d.holes) {
          h.top = world_from_tray * h.top;
          ++summary.holes;
          if (h.filled) {
            d.object.filled.push_back(h.name);
            ++summary.filled_holes;
          }
        }
      }
    } else {
      ++summary.parts;
    }
    StateUncertainty(options_.uncertainty, options_.pose, kind, c->fit, pts, c->indices,
                     camera_in_tray, cell_.camera.fx, tray_yaw, tray.plane.sigma, &d);
    d.points = static_cast<int>(c->indices.size());
    d.shape = c->shape;
    d.classification = c->classification;
    d.fit = c->fit;
    scene->objects.push_back(d.object);
    if (detections != nullptr) detections->push_back(std::move(d));
  }
  summary.unexplained += static_cast<int>(unexplained.size());
  for (const Candidate& u : unexplained) {
    summary.notes.push_back("unexplained " + Describe(u.shape, u.classification));
  }
  summary.objects = static_cast<int>(scene->objects.size());
  summary.pose_time = since(t0);
  summary.status = PerceptionStatus::kSuccess;
  summary.total_time = since(start);
  return summary;
}

PerceptionSummary RunPerception(const PerceptionOptions& options, const io::CellDescription& cell,
                                const io::Points3& world_points, io::Scene* scene,
                                std::vector<Detection>* detections) {
  PerceptionSummary summary;
  if (!options.IsValid(&summary.message)) return summary;
  const Perceiver perceiver(cell, options);
  return perceiver.Run(world_points, scene, detections);
}

}  // namespace bodyspace::perception
