#include "monocap/lifting/lifter.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "monocap/util/error.h"

namespace monocap {
namespace {
constexpr size_t kHistoryLength = 4;
}

std::string ProjectionModelName(ProjectionModel model) {
  return model == ProjectionModel::kPerspective ? "perspective" : "orthographic";
}

ProjectionModel ProjectionModelFromName(const std::string& name) {
  if (name == "perspective") return ProjectionModel::kPerspective;
  if (name == "orthographic") return ProjectionModel::kScaledOrthographic;
  ThrowInputError("expected perspective or orthographic, got '", name, "'");
}

std::string RootScaleModeName(RootScaleMode mode) {
  switch (mode) {
    case RootScaleMode::kFirstFrameReference: return "first-frame-reference";
    case RootScaleMode::kFirstFrameAllSegments: return "first-frame-all";
    case RootScaleMode::kGiven: return "given";
  }
  return "?";
}

std::string LiftOptions::Check() const {
  if (root_reference_segment < 0 || root_reference_segment >= kNumSegments)
    return "root reference segment out of range";
  if (root_scale == RootScaleMode::kGiven) {
    if (root_scales.empty()) return "root scale mode 'given' needs root_scales, one per frame";
    for (size_t i = 0; i < root_scales.size(); ++i)
      if (!(std::isfinite(root_scales[i]) && root_scales[i] > 0))
        return StrCat("given root scale of frame ", i, " is ", root_scales[i],
                                "; expected a positive number");
  }
  return {};
}

int LiftedFrame::NumClamped() const {
  int n = 0;
  for (const auto& j : joints) n += j.clamped;
  return n;
}

JointPositions LiftedFrame::Positions() const {
  JointPositions p;
  for (int j = 0; j < kNumJoints; ++j) p[j] = joints[j].camera;
  return p;
}

std::string LiftSummary::BriefReport() const {
  std::ostringstream out;
  out << frames << " frames lifted, " << clamped_joints << " joint estimates clamped (no real root), "
      << missing_joints << " missing; root scale of the first frame = " << root_scale_first;
  return out.str();
}

double RootScaleFromFrame(const KeypointFrame& frame, const Skeleton& skeleton,
                          RootScaleMode mode, int reference_segment) {
  auto image_length = [&](int seg) -> std::optional<double> {
    const auto& a = frame.joints[ParentJointOfSegment(seg)];
    const auto& b = frame.joints[ChildJoint(seg)];
    if (!a || !b) return std::nullopt;
    return (a->px - b->px).norm();
  };
  if (mode == RootScaleMode::kFirstFrameReference) {
    const auto l = image_length(reference_segment);
    if (!l)
      ThrowInputError("frame ", frame.index, ": cannot set the root scale: segment ",
                      SegmentName(reference_segment), " needs both its joints marked");
    if (!(*l > 0))
      ThrowInputError("frame ", frame.index, ": cannot set the root scale: segment ",
                      SegmentName(reference_segment), " has zero length in the image");
    return skeleton.Length(reference_segment) / *l;
  }
  MONOCAP_CHECK(mode == RootScaleMode::kFirstFrameAllSegments);
  double num = 0, den = 0;
  for (int seg = 0; seg < kNumSegments; ++seg) {
    if (const auto l = image_length(seg)) {
      num += skeleton.Length(seg) * *l;
      den += *l * *l;
    }
  }
  if (!(den > 0))
    ThrowInputError("frame ", frame.index,
                    ": cannot set the root scale: no segment has both joints marked apart");
  return num / den;
}

JointEstimate PlaceRootJoint(const Keypoint& pelvis, double root_scale, const Camera& camera) {
  JointEstimate est;
  est.valid = true;
  est.image = pelvis.px;
  est.confidence = pelvis.confidence;
  est.scale = root_scale;
  est.camera = camera.Backproject(pelvis.px, root_scale);
  est.rule = "root";
  return est;
}

DepthRoots ChildDepthRoots(const JointEstimate& parent, const Eigen::Vector2d& child_px,
                           double length, const Camera& camera, ProjectionModel model,
                           double root_scale) {
  return lifting_internal::ChildDepthRoots(parent.camera, parent.scale, child_px, length, camera,
                                           model, root_scale);
}

JointEstimate PlaceChildJoint(const JointEstimate& pe, const Keypoint& child,
                              const DepthRoots& roots, int sign, double length,
                              const Camera& camera, ProjectionModel model, double root_scale) {
  JointEstimate est;
  est.valid = true;
  est.image = child.px;
  est.confidence = child.confidence;
  est.clamped = roots.clamped;
  est.sign = roots.clamped ? 0 : (sign < 0 ? -1 : 1);
  const lifting_internal::ChildPlacement p = lifting_internal::PlaceChild(
      pe.camera, pe.scale, child.px, roots, sign, length, camera, model, root_scale);
  est.camera = p.camera;
  est.scale = p.scale;
  est.dz = p.dz;
  return est;
}

Lifter::Lifter(Skeleton skeleton, Camera camera, LiftOptions options,
               std::unique_ptr<DepthSignPolicy> sign_policy)
    : skeleton_(std::move(skeleton)),
      camera_(camera),
      options_(std::move(options)),
      policy_(std::move(sign_policy)) {
  if (const std::string e = skeleton_.Validate(); !e.empty()) ThrowInputError("skeleton: ", e);
  if (const std::string e = camera_.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  if (const std::string e = options_.Check(); !e.empty()) ThrowInputError("lift options: ", e);
  MONOCAP_CHECK(policy_ != nullptr);
}

LiftedFrame Lifter::LiftFrame(const KeypointFrame& frame, double root_scale, int position) {
  if (!(std::isfinite(root_scale) && root_scale > 0))
    ThrowInputError("frame ", frame.index, ": root scale factor is ", root_scale,
                    "; expected a positive number");
  if (position != last_position_ + 1)
    for (auto& h : history_) h.clear();
  last_position_ = position;

  LiftedFrame out;
  out.index = frame.index;
  out.root_scale = root_scale;

  for (int joint : DepthFirstJoints()) {
    const auto& kp = frame.joints[joint];
    if (!kp) continue;
    if (joint == kPelvis) {
      out.joints[joint] = PlaceRootJoint(*kp, root_scale, camera_);
      continue;
    }
    const JointEstimate& pe = out.joints[ParentJoint(joint)];
    if (!pe.valid) continue;  // an ancestor is missing: the subtree cannot be placed
    const int seg = SegmentEndingAt(joint);
    const double length = skeleton_.Length(seg);
    SignQuery q;
    q.frame = position;
    q.frame_index = frame.index;
    q.segment = seg;
    q.roots = ChildDepthRoots(pe, kp->px, length, camera_, options_.model, root_scale);
    q.history = &history_[seg];
    SignDecision d;
    if (q.roots.clamped) {
      d.sign = 0;
      d.rule = "clamped";
    } else {
      d = policy_->Choose(q);
    }
    JointEstimate& est = out.joints[joint];
    est = PlaceChildJoint(pe, *kp, q.roots, d.sign, length, camera_, options_.model, root_scale);
    est.rule = d.rule;
    est.margin = d.margin;
    auto& h = history_[seg];
    h.push_back(est.dz);
    if (h.size() > kHistoryLength) h.erase(h.begin());
  }
  // Segments whose joints are both known get angles by IK; others stay zero.
  bool complete = true;
  for (const auto& j : out.joints) complete &= j.valid;
  if (complete) {
    out.angles = InverseKinematics(out.Positions());
  } else {
    JointPositions p = out.Positions();
    out.angles = InverseKinematics(p);
    for (int seg = 0; seg < kNumSegments; ++seg)
      if (!out.joints[ChildJoint(seg)].valid) out.angles[seg] = EulerZYX{};
  }
  return out;
}

bool HasAnyJoint(const KeypointFrame& frame) {
  return std::any_of(frame.joints.begin(), frame.joints.end(),
                     [](const auto& joint) { return joint.has_value(); });
}

void RequireSomeoneToLift(const KeypointSequence& sequence) {
  RequireSomeoneToLift(sequence.source, sequence.frames.size(),
                       std::any_of(sequence.frames.begin(), sequence.frames.end(), HasAnyJoint));
}

void RequireSomeoneToLift(const std::string& source, size_t frames, bool any_joint) {
  if (frames == 0)
    ThrowInputError(source, ": nobody to lift: the input holds no frame (a detector's "
                            "output with nobody in it may hold none)");
  if (!any_joint)
    ThrowInputError(source, ": nobody to lift: none of its ", frames,
                    frames == 1 ? " frame has" : " frames has",
                    " a joint (the detector found no one, or none of the points reached the "
                    "minimum confidence)");
}

LiftResult Lifter::LiftSequence(const KeypointSequence& sequence) {
  LiftResult result;
  policy_->Reset();
  for (auto& h : history_) h.clear();
  last_position_ = -2;
  RequireSomeoneToLift(sequence);
  if (options_.root_scale == RootScaleMode::kGiven &&
      options_.root_scales.size() != sequence.frames.size())
    ThrowInputError("given root scales: ", options_.root_scales.size(), " values for ",
                    sequence.frames.size(), " frames");
  double constant_scale = 0.0;
  if (options_.root_scale != RootScaleMode::kGiven) {
    // The paper's frame 0 is the one the user marks; from a detector, the
    // first frame that can set it (someone walking in shows an arm first).
    std::optional<double> scale;
    std::string first_error;
    for (auto frame = sequence.frames.begin(); frame != sequence.frames.end() && !scale; ++frame) {
      if (!HasAnyJoint(*frame)) continue;
      try {
        scale = RootScaleFromFrame(*frame, skeleton_, options_.root_scale,
                                   options_.root_reference_segment);
      } catch (const InputError& e) {
        if (first_error.empty()) first_error = e.what();
      }
    }
    if (!scale)
      ThrowInputError(sequence.source, ": no frame can set the root scale; the first with "
                                       "someone in it: ",
                      first_error);
    constant_scale = *scale;
  }
  result.frames.reserve(sequence.frames.size());
  for (size_t i = 0; i < sequence.frames.size(); ++i) {
    const double s = options_.root_scale == RootScaleMode::kGiven ? options_.root_scales[i]
                                                                   : constant_scale;
    result.frames.push_back(LiftFrame(sequence.frames[i], s, static_cast<int>(i)));
    const LiftedFrame& f = result.frames.back();
    result.summary.clamped_joints += f.NumClamped();
    for (const auto& j : f.joints) result.summary.missing_joints += !j.valid;
  }
  result.summary.frames = static_cast<int>(result.frames.size());
  result.summary.root_scale_first = result.frames.front().root_scale;
  return result;
}

}  // namespace monocap
