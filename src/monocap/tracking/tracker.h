// Markerless tracking by local search with the morphing appearance model
// (paper §5, §5.3; METHOD.md §6). docs/tracking.md explains every choice.
//
// Conventions:
// - Pixels, camera axes and scale factors as camera.h; angles and world
//   rotations as kinematics.h; joints and segments as skeleton.h.
// - Frame `init.frame` is the initialisation: its marks are the pose and the
//   appearance model is built on it (appearance_model.h). Every later frame
//   is tracked from the previous one: first the root J1 by template matching
//   of the first frame's rectangle around the pelvis, then every other joint
//   in depth-first order (DepthFirstJoints) by local search over the integer
//   grid A = {|x - x0| <= h, |y - y0| <= h} (Eq. 18) around the joint's
//   projection (x0, y0) with last frame's angles and this frame's parent
//   (the paper's), and by default also around its projection with the
//   segment's last orientation in the camera frame (SearchCentre::kBoth).
//   h = 1.5 max(|dx|, |dy|) of the joint's image motion over the last two
//   frames, clamped to [search_floor_px, search_ceiling_px].
// - Each grid point is a candidate image position of the joint; Eq. 5 gives
//   up to two depths (both are candidates; with no real root the tangent
//   solution, placed at the segment's length, is the one candidate), IK the
//   segment's angles, morphing the segment's region, and the matcher a cost.
//   The argmin (Eq. 17) fixes the joint's image position (the projection of
//   its 3D position), angles and scale factor, which feed its children.
// - Matchers: kPaper is Eq. 16-17 alone — the Bhattacharyya distance of the
//   joint's own segment. kCombined (the default) adds a pixel-wise term
//   (ZNCC of grey levels), the same against the last frame's grey levels at
//   its pose (a temporal term), a contrast term against the segment's surround,
//   the joint's child segments, a depth-continuity term and a weak motion
//   prior, extends the leaf rectangles over the hands and feet, and keeps
//   the pelvis rigid (both hips in one search, the girdle's shape that of
//   the marked frame). Options add a search centre extrapolated with the
//   angles' last change and a background term (TrackerOptions documents
//   each).
// - Search: exhaustive (every grid point, every model pixel: the paper's) or
//   two-stage (a step-2 grid scored with a few pixels per segment, then the
//   best points' neighbourhoods with many), see TrackerOptions.
// - The root keeps the first frame's scale factor (the paper, §5) unless
//   root_scale_tracking says otherwise: the template's scale search, or that
//   search where the torso's fit agrees (a root that moves in depth).
// - A joint is flagged poor when its match distance (Eq. 16 of its segment)
//   exceeds poor_distance, or poor_median_factor times its running median.
#pragma once

#include <array>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "monocap/appearance/appearance_model.h"
#include "monocap/camera/camera.h"
#include "monocap/io/init_io.h"
#include "monocap/lifting/lifter.h"
#include "monocap/render/overlay.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

namespace internal {
struct MatchFrame;  // a frame prepared for matching (tracker.cc)
}

enum class MatcherKind {
  kPaper,     // Eq. 16-17: histogram distance of the joint's segment only
  kCombined,  // histogram + pixel-wise + child segments + priors
};
std::string MatcherName(MatcherKind matcher);  // "paper" / "combined"
// InputError naming the value when unknown.
MatcherKind MatcherFromName(const std::string& name);
std::vector<std::string> MatcherNames();

enum class ChildPlacement { kRelative, kWorld, kBest };
enum class SearchCentre { kRelative, kWorld, kBoth };

// How the tracker's root scale factor follows the body in depth
// (TrackerOptions::root_scale_tracking).
enum class RootScaleTracking { kConstant, kTemplate, kTemplateAndBody };
// "constant", "per-frame", "body" (the CLI's --root values).
std::string RootScaleTrackingName(RootScaleTracking r);
RootScaleTracking RootScaleTrackingFromName(const std::string& name);  // InputError if unknown

struct TrackerOptions {
  ProjectionModel model = ProjectionModel::kPerspective;
  MatcherKind matcher = MatcherKind::kCombined;

  // Search region (Eq. 18): h = search_gain * max(|dx|, |dy|), clamped.
  double search_gain = 1.5;
  double search_floor_px = 4.0;
  double search_ceiling_px = 24.0;
  // The search radii (joints' and root's) above are for a person 400 px
  // tall; with scale_search_to_body they scale with the marked person's
  // image height (head to the lower ankle on the first frame), never below
  // the values given. With recover_poor, a joint flagged poor in the last
  // frame searches with the ceiling (combined matcher; off by default: on
  // our test sequences the wider search found wrong matches more often than
  // it recovered).
  bool scale_search_to_body = true;
  bool recover_poor = false;
  // Fast search, in two stages. Stage 1: the grid of step `coarse_step`
  // over A, each candidate scored with `pixel_budget` model pixels per
  // segment. Stage 2: around the `refine_candidates` best stage-1 points,
  // every integer grid point within coarse_step - 1 (at least 1) scored
  // with `refine_pixel_budget` pixels; the best of stage 2 wins. Budgets:
  // 0 = all the model's pixels. Exhaustive search (the paper's): coarse_step
  // 1, pixel_budget 0, refine_candidates 0.
  int coarse_step = 2;
  int pixel_budget = 64;
  int refine_candidates = 3;
  int refine_pixel_budget = 400;
  // The appearance model used in matching: the leaf segments' extension
  // beyond their end joint as a fraction of their length (the hand, the
  // foot, the head; combined matcher only — the paper's rectangles end at
  // the joints), the colour bins, a factor on the rectangles' widths.
  double hand_extension = 0.45;
  double foot_extension = 0.15;
  double head_extension = 0.0;
  ColorBinningOptions binning;
  double width_scale = 1.0;
  // Widths the initialisation leaves out measured on the first frame
  // (EstimateSegmentWidths) rather than the default proportions.
  bool estimate_missing_widths = false;
  // Sample the frame bilinearly (else the nearest pixel).
  bool bilinear = false;

  // Root (J1): template matching (TM_CCOEFF_NORMED) of the first frame's
  // rectangle around the pelvis: width root_template_width x the hip span
  // (right hip to left hip), height root_template_height x the lower
  // torso's image length (at least 9 px each), its centre raised by
  // root_template_raise x the lower torso's length above the pelvis (the
  // belly and belt move rigidly with the pelvis; the thighs below it do not).
  double root_template_width = 1.2;
  double root_template_height = 1.0;
  double root_template_raise = 0.25;
  // Adaptive template: the response is (1 - u) x that of the first frame's
  // template + u x that of the patch found in the last frame (u = 0: the
  // paper's fixed template). The first frame's term anchors the patch's
  // drift; the last patch follows turns and lighting.
  double root_template_update = 0.5;
  double root_search_floor_px = 6.0;
  double root_search_ceiling_px = 40.0;
  // Predict the root with its last velocity (else at its last position).
  bool root_velocity_prediction = true;
  // Combined matcher with rigid_pelvis (beyond the paper): the root is
  // chosen among the template's placements within root_body_radius_px of
  // its peak (for a person 400 px tall, scaled as the search radii; 0: off)
  // by the body as well: the segments that start at the pelvis (the torso
  // and both hips), translated there with last frame's orientations and
  // scored as any segment (histogram, pixel, temporal and contrast terms;
  // the hips' weighted by hip_segment_weight; their mean), plus
  // root_template_weight (1 - the template's response) / 2 and
  // root_body_motion_weight (|offset| / radius)^2; sub-pixel by a parabola
  // on each axis. Not where the template's rectangle reaches past the image
  // border. The template's adaptive half drifts as the body turns; the
  // model's pixels on the torso hold it (docs/tracking.md 4.1, item 14).
  double root_body_radius_px = 6.0;
  double root_body_motion_weight = 0.02;
  double root_template_weight = 0.25;
  // The root's scale factor (the root moving in depth):
  // - kConstant: the first frame's s (the paper, §5; TrackerOptions::Paper()).
  // - kTemplate (`--root per-frame`): the template matched at
  //   root_scale_steps of the last frame's size, a parabola through the best
  //   and its neighbours; s = first frame's s / size.
  // - kTemplateAndBody (`--root body`; combined matcher): two cues, the
  //   template's response at root_scale_steps ({q-, 1, q+}) of the last size,
  //   placed on this frame's match, and the torso's fit: the torso, neck,
  //   clavicles, hips and thighs with last frame's orientations, scored as
  //   in the root's refinement at s (1 + k root_body_scale_step) from
  //   k = -1, 0, 1, the centre walking downhill by up to 2 steps, a parabola
  //   through the last three. s moves, by the smaller change, only when both
  //   move log s the same way by more than root_body_scale_dead_zone (a still
  //   body keeps its s exactly). Each cue alone is biased: the template
  //   shrinks as the body turns or bends, the fit grows the figure (a
  //   segment tilted out of the image looks short); docs/tracking.md 4.1,
  //   item 16.
  // The default is the paper's: kTemplateAndBody follows walks toward the
  // camera on the renders but loses on the real video (docs/tracking.md 4.1,
  // item 16).
  RootScaleTracking root_scale_tracking = RootScaleTracking::kConstant;
  std::vector<double> root_scale_steps = {0.98, 1.0, 1.02};
  double root_body_scale_step = 0.01;
  double root_body_scale_dead_zone = 0.008;

  // Search centre: extrapolate last frame's angles by this fraction of their
  // last change, each change limited to angle_velocity_limit_deg (0, the
  // default: the paper's last angles; extrapolation measured worse on our
  // sequences, docs/tracking.md).
  // The search centre (x0, y0): the projection of the joint with last
  // frame's angles relative to its parent (kRelative, the paper's: the
  // segment turns with its parent), with the segment's last orientation in
  // the camera frame (kWorld: it keeps its direction while the parent
  // turns), or both (kBoth: the union of the two windows of radius h).
  SearchCentre search_centre = SearchCentre::kBoth;
  double angle_velocity_prediction = 0.0;
  double angle_velocity_limit_deg = 15.0;
  // Rigid pelvis (combined matcher; on by default): the pelvis and both hips
  // are one bone. The right hip is searched as any joint, with the left hip
  // placed with it and both hips' segments and thighs scored together; the
  // left hip keeps the marked frame's angle to the right hip at the pelvis
  // (pi for hips collinear with the pelvis, as marked on real video; about
  // 50-75 degrees for the motion capture skeletons, whose hips lie below
  // their root), and of the positions that angle allows (a circle about
  // the pelvis-to-right-hip axis) takes the nearest to its last one. A
  // search over the twist about that axis, +-girdle_twists steps of
  // girdle_twist_step_deg, scores the left hip and its thigh; the hips'
  // image evidence is weak (the belt and crotch move with the pelvis), and
  // it measured worse than none (docs/tracking.md 4.1, item 13), hence 0.
  // Off (`--pelvis free`): each hip searched on its own, as every joint.
  bool rigid_pelvis = true;
  int girdle_twists = 0;
  double girdle_twist_step_deg = 2.0;

  // Combined matcher (kCombined): cost = histogram_weight d(seg)
  //   + pixel_weight (1 - ZNCC(seg)) / 2
  //   + temporal_weight (1 - ZNCC against the last frame) / 2 (below)
  //   + child_weight mean over child segments of [d + pixel term] (children
  //     placed with last frame's angles relative to the candidate's segment)
  //   + contrast_weight max(0, BC - BC0): BC is the Bhattacharyya
  //     coefficient (1 - d^2) between the segment's histogram and what lies
  //     just outside it (flanks, and beyond the end of leaves), BC0 its
  //     value on the first frame: a region that matches well but whose
  //     surround looks more like the segment than it did (a limb collapsed
  //     onto itself, a rectangle slid along a uniform limb) is penalised
  //   + depth_weight ((dz - dz_pred) / L)^2, dz_pred = last dz + velocity
  //   + foreshortening_weight max(0, |dz| / L - foreshortening_free)^2
  //   + motion_weight (|c - c0| / h)^2.
  double contrast_weight = 0.5;
  double histogram_weight = 1.0;
  double pixel_weight = 0.5;
  double child_weight = 0.5;
  // How a candidate's child segments are placed for the child term:
  // kRelative keeps their last angles relative to the candidate's segment
  // (the child swings with its parent), kWorld keeps their last orientation
  // in the camera frame (the child stays put while its parent turns),
  // kBest scores both and keeps the better.
  ChildPlacement child_placement = ChildPlacement::kBest;
  // The hips (pelvis to hip joint) lie inside the pelvis: where the image
  // there (belt, crotch) moves with the pelvis rather than with the hip
  // bone, the hip joint is better found through its thigh: the hip
  // segment's own terms are scaled by hip_segment_weight and its child
  // (thigh) term weighs hip_child_weight instead of child_weight. Off by
  // default (1 and child_weight): 0 and 1 track the mocap renders better
  // (their hips turn from level, in the initialisation pose, to 60 degrees
  // down within the lead-in) but the real video and a spiral worse
  // (docs/tracking.md).
  double hip_segment_weight = 1.0;
  double hip_child_weight = 0.5;
  double depth_weight = 0.2;
  // A segment seldom points at the camera: beyond |dz| / L =
  // foreshortening_free (a ratio in [0, 1); 0.5: 30 degrees out of the
  // image plane) a searched joint's candidates pay foreshortening_weight
  // times the square of the excess (0 turns it off; combined matcher only,
  // Paper() sets 0). Without it a limb or torso whose rectangle matches as
  // well short as long (jeans on jeans) folds toward the camera, and the
  // depth term's velocity prediction lets it keep folding. The girdles
  // (hips, clavicles) pay it too, though a body turned 45 degrees holds
  // them near 0.7 (docs/tracking.md 4.1, item 15, measured that trade).
  double foreshortening_weight = 4.0;
  double foreshortening_free = 0.5;
  double motion_weight = 0.02;
  // Temporal pixel term (combined matcher; beyond the paper): (1 - ZNCC) / 2
  // of the grey levels against those the same model pixels had in the last
  // tracked frame at its pose, for a segment and its children: it follows
  // the appearance as it changes (shading, folds, a limb turning), where the
  // first frame's model alone does not. A pixel whose grey level moved by
  // less than temporal_static_threshold between the last frame and this one,
  // at the last frame's placement, refers to the model instead (a segment
  // partly on the static background would otherwise be held there).
  double temporal_weight = 0.5;
  double temporal_static_threshold = 2.0;

  // Background (combined matcher; beyond the paper, which uses none; off by
  // default — see docs/tracking.md for its measured effect). A static
  // camera is assumed: with online_background the tracker knows the
  // background where the first frame shows it — outside the initial
  // rectangles inflated by background_margin x their width + 4 px — or a
  // whole background can be given (SetBackground). A known pixel whose
  // largest channel difference to the background is below
  // background_threshold looks like background (soft over [threshold/2,
  // 3 threshold/2]); unknown pixels do not. cost += background_weight x the
  // fraction of a segment's samples (and its children's) on
  // background-like pixels. Optionally (background_fill) the model also
  // learns unknown pixels once they lie outside the current rectangles and
  // stay still for a frame, and known pixels follow the video at
  // background_rate; both are off, because a body part the tracker has lost
  // would be learnt as background and then avoided.
  bool online_background = false;
  double background_weight = 1.0;
  double background_threshold = 24.0;
  double background_margin = 0.5;
  bool background_fill = false;
  double background_rate = 0.0;

  // Poor matches.
  double poor_distance = 0.5;
  double poor_median_factor = 2.0;
  int poor_median_window = 30;

  std::string Check() const;
  // The paper's method (§5, §5.3): histogram matcher, exhaustive search over
  // every model pixel, fixed root template centred on the pelvis, constant
  // root scale, no prediction beyond last frame's angles.
  static TrackerOptions Paper();
  // The appearance-model options these tracker options imply.
  AppearanceModelOptions ResolvedModelOptions() const;
};

struct JointTrack {
  double match_distance = 0.0;  // Eq. 16 of the segment ending at the joint
  double cost = 0.0;            // the matcher's cost of the chosen candidate
  double search_radius = 0.0;   // h, pixels (root: its template search radius)
  bool poor = false;
  int candidates = 0;           // evaluated (grid points x roots)
};

struct TrackedFrame {
  LiftedFrame lifted;  // the lifting format: image, camera, scale, dz, sign, angles
  std::array<JointTrack, kNumJoints> tracks;
  std::vector<SegmentQuad> rectangles;  // the 15 morphed rectangles (overlay)
  std::array<Eigen::Vector2d, kNumJoints> ImagePoints() const;
  std::vector<bool> PoorFlags() const;
  // The tracked image points as lifting input (every joint, confidence 1):
  // `monocap track` lifts them again with the sequence lifter.
  KeypointFrame Keypoints() const;
};

struct TrackSummary {
  int frames = 0;
  int poor_joints = 0;          // joint-frames flagged poor
  double mean_match_distance = 0.0;
  long long candidates = 0;     // evaluated over the run
  double root_scale_first = 0.0;
  std::string BriefReport() const;
};

struct TrackResult {
  std::vector<TrackedFrame> frames;
  TrackSummary summary;
  LiftResult ToLiftResult() const;
};

// Per-frame arrays for poses.json metadata.extra["tracking"]:
// {"joints": [...names], "match_distance": [[16 per frame]...],
//  "search_radius": [...], "poor": [...], "cost": [...], "frame_index": [...]}.
nlohmann::json TrackingMetadataJson(const std::vector<TrackedFrame>& frames);

class Tracker {
 public:
  // Builds the appearance model on `first_frame` (the frame init.frame) and
  // the initial pose from the marks. InputError for inconsistent input.
  Tracker(const cv::Mat& first_frame, const InitFile& init, const Camera& camera,
          const TrackerOptions& options = {}, const InitialBodyOptions& body_options = {});

  // The initialisation frame's result (the marks themselves).
  const TrackedFrame& InitialFrame() const { return initial_; }
  // Tracks the next frame (same size as the first; `index` its number).
  TrackedFrame Track(const cv::Mat& frame, int index);

  const AppearanceModel& model() const { return model_; }
  const Skeleton& skeleton() const { return body_.skeleton; }
  const Camera& camera() const { return camera_; }
  const TrackerOptions& options() const { return options_; }
  const InitialBody& initial_body() const { return body_; }
  const TrackSummary& summary() const { return summary_; }

  // A known static background (same size as the frames, BGR), e.g.
  // MedianBackground of frames spread over a video in which the person
  // moves away from every place; it replaces the online one (all of it
  // known, never updated). An empty image returns to the online model.
  void SetBackground(const cv::Mat& background);
  // The background model: its image and which pixels are known (255).
  const cv::Mat& background() const { return background_; }
  const cv::Mat& background_known() const { return background_known_; }

 private:
  // One segment's sampled model pixels in a flat layout (fast matching).
  struct Samples {
    std::vector<float> x, y, grey;
    // The temporal term's reference: the grey levels of the last tracked
    // frame at these samples' placement there (the model's where unknown),
    // and those pixels' offsets into the frame (-1 outside).
    std::vector<float> last_grey;
    std::vector<int32_t> last_offset;
    std::array<float, 256> sqrt_h1{};  // sqrt of H1 per bin (H1 of these pixels)
    int n = 0;
    std::vector<float> sx, sy;  // surround points
    float surround0 = 0;        // their similarity to H1 on the first frame
  };
  struct State;    // per-joint history
  struct Candidate;

  void TrackRoot(const cv::Mat& frame, TrackedFrame* out);
  void RefineRootByBody(const internal::MatchFrame& view, TrackedFrame* out);
  // kTemplateAndBody: this frame's root scale factor from the template's
  // change (template_scale_step_) and the torso's fit, where they agree.
  void FitRootScaleToBody(const internal::MatchFrame& view, TrackedFrame* out);
  void UpdateRootPatch(const cv::Mat& frame, const Eigen::Vector2d& px);
  void TrackJoint(const internal::MatchFrame& view, int joint, TrackedFrame* out,
                  std::array<Eigen::Matrix3d, kNumSegments>* world);
  void Finish(TrackedFrame* out, const std::array<Eigen::Matrix3d, kNumSegments>& world);
  // The temporal term's reference from the frame just tracked, and the
  // model's grey levels where the next frame has not changed there.
  void UpdateLastGreys(const cv::Mat& img, const TrackedFrame& out,
                       const std::array<Eigen::Matrix3d, kNumSegments>& world);
  void ForgetStaticGreys(const uint8_t* data);

  TrackerOptions options_;
  Camera camera_;
  InitialBody body_;
  AppearanceModel model_;
  std::vector<Samples> coarse_samples_, fine_samples_;
  std::vector<uint8_t> visited_;  // stage-2 bookkeeping
  TrackedFrame initial_;
  // cos of the angle between the pelvis-to-hip vectors on the marked frame
  // (TrackerOptions::rigid_pelvis keeps it).
  double girdle_cos_ = -1.0;
  TrackSummary summary_;
  // History: the last two frames' results (most recent last).
  std::deque<TrackedFrame> history_;
  std::array<std::deque<double>, kNumJoints> distances_;  // running-median window
  // Root template.
  cv::Mat root_template_;   // first frame
  cv::Mat root_last_;       // the last frame's patch, resampled to the first's size
  Eigen::Vector2d root_template_offset_ = Eigen::Vector2d::Zero();  // pelvis - template corner
  double root_scale_ = 0.0;
  // The root template's change of log scale factor this frame (kTemplateAndBody).
  double template_scale_step_ = 0.0;
  bool root_matched_ = false;  // this frame's template found a match
  bool root_inside_ = false;   // ... with its rectangle wholly inside the image
  cv::Mat root_response_;      // its response (CV_32F) over the search window
  cv::Point root_peak_;        // the response's peak
  Eigen::Vector2d root_response_origin_ = Eigen::Vector2d::Zero();  // root pixel at response (0, 0)
  double search_factor_ = 1.0;  // scale_search_to_body
  void UpdateBackground(const cv::Mat& frame, const std::vector<SegmentQuad>& rectangles);
  cv::Mat BodyMask(const std::vector<SegmentQuad>& rectangles) const;
  cv::Mat background_;        // BGR
  cv::Mat background_known_;  // CV_8U, 255 where known
  bool background_given_ = false;
  cv::Mat previous_frame_;    // for the stillness test
  SegmentRotations last_world_;  // last frame's world rotations (child term)
  cv::Mat background_map_;    // per frame: 255 where the pixel looks like the background
};

// The per-pixel median of `frames` (BGR, one size; at least one): the
// static background when the frames are spread over a video in which the
// person moves. InputError for an empty list or mixed sizes.
cv::Mat MedianBackground(const std::vector<cv::Mat>& frames);

}  // namespace monocap
