#include "monocap/skeleton/skeleton.h"

#include <cmath>

#include "monocap/util/error.h"

namespace monocap {
namespace {

constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "pelvis",        "chest",      "neck_base",  "right_shoulder", "right_elbow", "right_wrist",
    "left_shoulder", "left_elbow", "left_wrist", "right_hip",      "right_knee",  "right_ankle",
    "left_hip",      "left_knee",  "left_ankle", "head"};

constexpr std::array<std::string_view, kNumSegments> kSegmentNames = {
    "lower_torso",     "upper_torso",    "right_clavicle", "right_upper_arm", "right_lower_arm",
    "left_clavicle",   "left_upper_arm", "left_lower_arm", "right_hip",       "right_thigh",
    "right_leg",       "left_hip",       "left_thigh",     "left_leg",        "neck"};

constexpr std::array<int, kNumJoints> kParent = {
    -1,         kPelvis,    kChest,     kNeckBase, kRightShoulder, kRightElbow,
    kNeckBase,  kLeftShoulder, kLeftElbow, kPelvis, kRightHip,      kRightKnee,
    kPelvis,    kLeftHip,   kLeftKnee,  kNeckBase};

constexpr std::array<int, kNumJoints> kMirrorJoint = {
    kPelvis,   kChest,      kNeckBase,   kLeftShoulder, kLeftElbow, kLeftWrist,
    kRightShoulder, kRightElbow, kRightWrist, kLeftHip, kLeftKnee,  kLeftAnkle,
    kRightHip, kRightKnee,  kRightAnkle, kHead};

// Rest directions (base frame: X image-right = subject's left, Y up).
const std::array<Eigen::Vector3d, kNumSegments>& RestDirections() {
  static const std::array<Eigen::Vector3d, kNumSegments> dirs = {
      Eigen::Vector3d(0, 1, 0),  Eigen::Vector3d(0, 1, 0),                              // torso
      Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, -1, 0),  // right arm
      Eigen::Vector3d(1, 0, 0),  Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, -1, 0),  // left arm
      Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, -1, 0),  // right leg
      Eigen::Vector3d(1, 0, 0),  Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, -1, 0),  // left leg
      Eigen::Vector3d(0, 1, 0)};                                                        // neck
  return dirs;
}

}  // namespace

std::string_view JointName(int joint) {
  MONOCAP_CHECK(joint >= 0 && joint < kNumJoints);
  return kJointNames[joint];
}
std::string_view SegmentName(int segment) {
  MONOCAP_CHECK(segment >= 0 && segment < kNumSegments);
  return kSegmentNames[segment];
}
int JointSide(int joint) {
  const std::string_view n = JointName(joint);
  if (n.starts_with("right")) return 1;
  if (n.starts_with("left")) return 2;
  return 0;
}
int JointFromName(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (kJointNames[j] == name) return j;
  return -1;
}
std::string JointNameList() {
  std::string names;
  for (int j = 0; j < kNumJoints; ++j) names += (j > 0 ? ", " : "") + std::string(JointName(j));
  return names;
}
std::string SegmentNameList() {
  std::string names;
  for (int s = 0; s < kNumSegments; ++s)
    names += (s > 0 ? ", " : "") + std::string(SegmentName(s));
  return names;
}
int SegmentFromName(std::string_view name) {
  for (int s = 0; s < kNumSegments; ++s)
    if (kSegmentNames[s] == name) return s;
  return -1;
}

int ParentJoint(int joint) {
  MONOCAP_CHECK(joint >= 0 && joint < kNumJoints);
  return kParent[joint];
}

int ParentSegment(int segment) {
  const int p = ParentJointOfSegment(segment);
  return p == kPelvis ? -1 : SegmentEndingAt(p);
}

const std::array<int, kNumJoints>& DepthFirstJoints() {
  static const std::array<int, kNumJoints> order = {
      kPelvis,       kChest,      kNeckBase,  kRightShoulder, kRightElbow, kRightWrist,
      kLeftShoulder, kLeftElbow,  kLeftWrist, kHead,          kRightHip,   kRightKnee,
      kRightAnkle,   kLeftHip,    kLeftKnee,  kLeftAnkle};
  return order;
}

const std::array<int, kNumSegments>& DepthFirstSegments() {
  static const std::array<int, kNumSegments> order = [] {
    std::array<int, kNumSegments> o{};
    for (int i = 1; i < kNumJoints; ++i) o[i - 1] = SegmentEndingAt(DepthFirstJoints()[i]);
    return o;
  }();
  return order;
}

int MirrorJoint(int joint) { return kMirrorJoint[joint]; }
int MirrorSegment(int segment) { return SegmentEndingAt(MirrorJoint(ChildJoint(segment))); }

Eigen::Vector3d RestDirection(int segment) {
  MONOCAP_CHECK(segment >= 0 && segment < kNumSegments);
  return RestDirections()[segment];
}
bool IsVerticalSegment(int segment) { return RestDirection(segment).x() == 0.0; }

const std::array<double, kNumSegments>& DefaultRelativeLengths() {
  static const std::array<double, kNumSegments> lengths = {20, 34, 21, 21, 24, 21, 21, 24,
                                                           10, 30, 36, 10, 30, 36, 20};
  return lengths;
}

Skeleton::Skeleton() : lengths_(DefaultRelativeLengths()) {}

Skeleton::Skeleton(const std::array<double, kNumSegments>& lengths, bool metric)
    : lengths_(lengths), metric_(metric) {}

void Skeleton::SetLength(int segment, double length) {
  MONOCAP_CHECK(segment >= 0 && segment < kNumSegments);
  lengths_[segment] = length;
}

double Skeleton::StandingHeight() const {
  const double legs = std::max(lengths_[kRightThigh] + lengths_[kRightLeg],
                               lengths_[kLeftThigh] + lengths_[kLeftLeg]);
  return lengths_[kLowerTorso] + lengths_[kUpperTorso] + lengths_[kNeck] + legs;
}

std::string Skeleton::CheckHeightMetres(double height_m) {
  if (!(height_m >= kMinHeightM && height_m <= kMaxHeightM))
    return StrCat(height_m, "; expected the performer's standing height in metres, ", kMinHeightM,
                  " to ", kMaxHeightM);
  return {};
}

Skeleton Skeleton::WithHeightMetres(double height_m) const {
  if (const std::string e = CheckHeightMetres(height_m); !e.empty())
    ThrowInputError("performer height ", e);
  Skeleton out = *this;
  const double scale = height_m / StandingHeight();
  for (double& l : out.lengths_) l *= scale;
  out.metric_ = true;
  return out;
}

Skeleton Skeleton::WithSegmentMetres(int segment, double length_m) const {
  if (!(std::isfinite(length_m) && length_m > 0))
    ThrowInputError("length of segment ", SegmentName(segment),
                    " must be a positive number of metres, got ", length_m);
  Skeleton out = *this;
  const double scale = length_m / lengths_[segment];
  for (double& l : out.lengths_) l *= scale;
  out.metric_ = true;
  return out;
}

std::string Skeleton::Validate() const {
  for (int s = 0; s < kNumSegments; ++s) {
    if (!std::isfinite(lengths_[s]) || lengths_[s] <= 0)
      return StrCat("segment ", SegmentName(s), " has length ", lengths_[s],
                              "; expected a finite positive number");
  }
  return {};
}

std::string LengthsFromFrameOptions::Check() const {
  if (reference < 0 || reference >= kNumSegments) return "reference segment out of range";
  if (reference_length && !(std::isfinite(*reference_length) && *reference_length > 0))
    return "reference length must be positive";
  return {};
}

Skeleton EstimateLengthsFromParallelFrame(const Keypoints2D& frame,
                                          const LengthsFromFrameOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError(e);
  for (int j = 0; j < kNumJoints; ++j)
    if (!frame[j])
      ThrowInputError("cannot estimate segment lengths: joint ", JointName(j),
                      " is not marked in the initialisation frame");
  auto image_length = [&](int s) {
    return (frame[ChildJoint(s)]->px - frame[ParentJointOfSegment(s)]->px).norm();
  };
  const double ref_image = image_length(options.reference);
  if (!(ref_image > 0))
    ThrowInputError("cannot estimate segment lengths: reference segment ",
                    SegmentName(options.reference), " has zero length in the image");
  const double ref_len =
      options.reference_length.value_or(DefaultRelativeLengths()[options.reference]);
  const double s = ref_len / ref_image;
  std::array<double, kNumSegments> lengths{};
  for (int seg = 0; seg < kNumSegments; ++seg) lengths[seg] = s * image_length(seg);
  // Checked before the mirrored segments are averaged, which would halve
  // the other side's length instead.
  for (int seg = 0; seg < kNumSegments; ++seg)
    if (!(lengths[seg] > 0))
      ThrowInputError("cannot estimate segment lengths: segment ", SegmentName(seg),
                      " has zero length in the initialisation frame (its joints coincide)");
  if (options.symmetric) {
    for (int seg = 0; seg < kNumSegments; ++seg) {
      const int m = MirrorSegment(seg);
      if (m > seg) {
        const double mean = 0.5 * (lengths[seg] + lengths[m]);
        lengths[seg] = lengths[m] = mean;
      }
    }
  }
  for (int seg = 0; seg < kNumSegments; ++seg)
    if (!(lengths[seg] > 0))
      ThrowInputError("cannot estimate segment lengths: segment ", SegmentName(seg),
                      " has zero length in the initialisation frame (its joints coincide)");
  return Skeleton(lengths);
}

}  // namespace monocap
