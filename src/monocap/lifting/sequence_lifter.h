// Lifting a whole sequence at once: depth signs decided over time, a root
// that moves in depth, optional filtering, lengths from the video
// (beyond the paper; METHOD.md §8).
//
// Conventions: as lifter.h (camera axes, skeleton units, signs -1 nearer /
// +1 farther root of Eq. 5).
// - Root: its scale factor s_t is estimated in every frame from the
//   segments of known length. Under projection a segment's image length
//   times s never exceeds its length (s |Δuv| <= L, equality when parallel
//   to the image), so each long segment gives an upper bound L / |Δuv| on
//   s_t; the bound of the most parallel segment is nearly tight. The
//   estimate is, per frame, the largest s that violates the bounds of the
//   long segments (spine, thighs, shins, upper arms, forearms) by no more
//   than their expected noise, made robust over time by a running median
//   (RootScaleOptions::window frames). Then, with a first lifting, each
//   segment's lateral extent |s d_uv + k (dz_c uv_c - dz_p uv_p)| is taken
//   with its joints at their lifted depths (perspective), and per frame the
//   largest root scale s that keeps every extent within its length (the
//   envelope; or, RootRefinement::kLikelihood, the scale that makes the
//   extents most likely under random segment directions), smoothed by the
//   running median; the sequence is lifted again
//   (RootScaleOptions::refinements times).
// - Signs: for each segment in a fixed topological order (torso, hips,
//   clavicles, neck, thighs, shins, upper arms, forearms), the two roots
//   of every frame are the states of a Viterbi path with second-order
//   (velocity) continuity of dz — so a segment crossing the image-parallel
//   plane (dz passes through 0 with steady velocity) is told from one that
//   turns back — robust (Cauchy) costs, plus unary terms: anatomical limits
//   (knees do not bend forward, elbows do not hyperextend when the arm
//   hangs, a spine and neck bent little (spine_tolerance_deg), hips and
//   clavicles collinear through their joint, shoulders not twisted far from
//   the hips, limbs not through the torso), each looking one or two segments ahead (e.g. a hip's sign
//   is scored by the best knee its thigh and shin allow), and a weak prior
//   toward the rest pose. `online_lag` > 0 gives the streaming form: the
//   decision for frame t uses frames up to t + lag only.
// - Every decision records its rule ("dp:velocity", "dp:anatomy",
//   "dp:prior", "clamped") and margin (how much worse the other root's best
//   path is, in cost units).
#pragma once

#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/camera/camera.h"
#include "monocap/lifting/lifter.h"
#include "monocap/lifting/smoothing.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

enum class RootDepthMode {
  kPerFrame,          // estimated every frame (default)
  kConstantFirstFrame,  // the paper: frame 0's estimate held
  kGiven,             // SequenceLiftOptions::given_root_scales
};
std::string RootDepthModeName(RootDepthMode m);

enum class SequenceSignMode {
  kSequence,    // Viterbi over the whole sequence (default)
  kOnline,      // fixed lag
  kContinuity,  // frame by frame, nearest to last frame (baseline)
  kGiven,       // SequenceLiftOptions::given_signs (evaluation references)
};
std::string SequenceSignModeName(SequenceSignMode m);

// How a refinement turns the bounds of a lifting into root scales.
enum class RootRefinement {
  // Per frame the tightest exact bound over the segments (the largest root
  // scale whose lateral extents, joints at their lifted depths, stay within
  // the segment lengths), then the running median over `window` frames.
  kEnvelope,
  // Each bound scored by its likelihood under random segment directions
  // (BoundLikelihood in sequence_lifter.cc), pooled over `refine_window`.
  kLikelihood,
};
std::string RootRefinementName(RootRefinement r);  // "envelope" / "likelihood"

struct RootScaleOptions {
  int window = 15;         // frames in the running median over time
  RootRefinement refinement = RootRefinement::kEnvelope;
  // kLikelihood: frames whose likelihoods a refinement pools.
  int refine_window = 1;
  // Fraction subtracted from the estimate: the envelope of noisy bounds puts
  // the root too near the camera, and a root too near costs more than one
  // too far, hence -0.01 (docs/lifting.md).
  double bias = -0.01;
  // Expected error of a segment's image length end (marking noise plus the
  // performer's segments not being exactly their nominal length), pixels:
  // the first estimate's tolerance (and kLikelihood's noise).
  double noise_px = 3.0;
  double tolerance = 1.0;  // sum of squared normalised violations allowed
  int refinements = 3;     // passes correcting the bounds by lifted depth
  // First pass: bounds not counted per frame (the most violated ones).
  int outliers = 2;
  double length_sd = 0.02;  // the performer's segments vs their nominal length, fraction
  // For lengths estimated from the video (EstimateLengthsFromSequence): the
  // envelope trusts every length and follows the one most under-estimated;
  // the likelihood (noise_px 1.5) pools them (docs/lifting.md: 90 against
  // 75-78 mm on the lifting table), and allows them 5% (length_sd 0.05;
  // 16 draws, with the lengths refined by a lifting: 53.9 / 71.1 -> 52.2 /
  // 67.9 mm at 0 / 45 deg; 0.04: 53.3 / 69.5, 0.06: 53.6 / 66.3).
  void UseEstimatedLengths() {
    refinement = RootRefinement::kLikelihood;
    noise_px = 1.5;
    length_sd = 0.05;
  }
  std::string Check() const {
    if (window < 1 || refine_window < 1) return "root windows must be >= 1 frame";
    if (window > 1'000'000 || refine_window > 1'000'000)
      return "root windows must be at most 1000000 frames";
    if (refinements > 100) return "root refinements must be at most 100 (each is a lifting)";
    if (!(bias > -0.5 && bias < 0.5)) return "root bias must be within (-0.5, 0.5)";
    if (!(noise_px > 0) || !(tolerance > 0)) return "root noise and tolerance must be positive";
    if (refinements < 0) return "root refinements must be >= 0";
    if (outliers < 0) return "root outliers must be >= 0";
    return {};
  }
};

struct SequenceLiftOptions {
  ProjectionModel model = ProjectionModel::kPerspective;
  RootDepthMode root = RootDepthMode::kPerFrame;
  std::vector<double> given_root_scales;
  SequenceSignMode signs = SequenceSignMode::kSequence;
  std::vector<std::array<int, kNumSegments>> given_signs;
  int online_lag = 16;  // frames (SequenceLiftOptions::Online)
  // Online: the lag of the liftings before the last, which only refine the
  // root (-1 = online_lag). Each lifting adds its lag times the segment
  // tree's depth to the look-ahead, so a short one here buys a longer
  // online_lag for the lifting whose signs are kept.
  int online_refinement_lag = -1;
  int RefinementLag() const { return online_refinement_lag < 0 ? online_lag : online_refinement_lag; }

  // Temporal costs: dz acceleration and velocity scales as fractions of the
  // segment length per frame^2 / per frame at 30 fps.
  double acceleration_scale = 0.03;
  // 3: an arm swinging through the image-parallel plane keeps its sign (at 1
  // the path bounced after the tangent point), and over the mocap
  // evaluation's four sequence-DP rows at 1 px the mean MPJPE is lower
  // (docs/lifting.md).
  double acceleration_weight = 3.0;
  // 2D noise, pixels, as the sign paths' temporal costs assume it: sets how
  // much each frame's dz may be trusted. 1.2 for marks with about 1 px of
  // noise: over 16 draws of the lifting table's 1 px noise it gave about 1 mm
  // lower MPJPE than 1.0 at both azimuths (with the 2D smoothing's sigma of
  // 1.3 frames; docs/lifting.md, session 8).
  double noise_px = 1.2;
  double velocity_scale = 0.5;
  double velocity_weight = 0.2;
  double anatomy_weight = 4.0;
  double rest_prior_weight = 1.0;
  // Relative weights inside the anatomy term: the hip line across the spine
  // (off by default: it follows the spine's own, often ambiguous, tilt) and
  // walking forward (the pelvis moves along the body's front).
  double hip_spine_weight = 0.0;
  double gait_weight = 1.0;
  // Upper arms preferring the body's front (the shoulder flexes forward far
  // more than it extends backward).
  double front_weight = 0.0;
  // The bend between the two torso segments (pelvis-chest, chest-neck
  // base) that costs 1 in the anatomy term (BendPenalty: the square of
  // (1 - cos bend) / (1 - cos tolerance)). A standing spine is not straight
  // (lumbar lordosis, thoracic kyphosis): 20 degrees made the true torso of
  // the motion-capture skeletons cost more than its mirror image; 30-45 are
  // within 0.5 mm of each other on the lifting table (docs/lifting.md).
  double spine_tolerance_deg = 40.0;
  // A person's spine leans toward the body's front (the hip line x the
  // spine) by about the same amount from one second to the next: from the
  // second lifting on, each torso segment's lean (the cosine between it and
  // the front) costs torso_lean_weight times its squared difference from
  // the previous lifting's median lean over the frames within
  // torso_lean_half_window (offline and online alike; the window's future
  // half adds to the online look-ahead), inside the anatomy term. With the
  // perspective model and the per-frame root only (it made the
  // scaled-orthographic rows of the lifting table worse: 85.8 -> 121.0 mm
  // at 0 deg with a +-120 window; docs/lifting.md).
  double torso_lean_weight = 7.5;
  int torso_lean_half_window = 90;  // frames (3 s at 30 fps)
  bool UsesTorsoLeanPrior() const {
    return torso_lean_weight > 0 && model == ProjectionModel::kPerspective &&
           root == RootDepthMode::kPerFrame;
  }

  RootScaleOptions root_estimate;

  // Gaussian, sigma 1.3 frames (4 frames of support each side; 1.0 until
  // session 8, see noise_px).
  SmoothingOptions smoothing_2d{SmoothingMethod::kGaussian, 1.3};
  // Smoothing of each segment's 3D direction after the signs are chosen
  // (Gaussian, frames; 0 = off). Keeps lengths; moves joints off their rays.
  double direction_smoothing_frames = 0.0;

  // LiftSequenceInChunks: frames kept per chunk (0 = the whole sequence at
  // once) and frames of context lifted on each side of a chunk and dropped.
  int chunk_frames = 1000;
  int chunk_margin_frames = 150;
  // The context lifted on each side of a chunk: chunk_margin_frames, plus
  // the reach of the torso lean prior's windows (one per refinement).
  int ChunkContextFrames() const {
    return chunk_margin_frames +
           (UsesTorsoLeanPrior() ? root_estimate.refinements * torso_lean_half_window : 0);
  }

  // Threads the per-frame work may use (-1: every core; 1: the calling
  // thread only). The result does not depend on it (frames are independent
  // in every parallel loop), so it is not part of ToJson.
  int num_threads = -1;

  // For lengths estimated from the video (EstimateLengthsFromSequence): the
  // root refined by likelihood (RootScaleOptions::UseEstimatedLengths) and
  // the anatomy terms at half weight, 2: they assume the true geometry (a
  // knee that bends in its plane, a spine bent little), which lengths a few
  // percent off break. Over 16 draws of the lifting table at 1 px, median
  // MPJPE 59.2 -> 56.7 mm at 0 deg, 75.1 -> 74.8 at 45 deg; weights 1.5-2.5
  // within 0.8 mm of each other, 1 and 3 worse (docs/lifting.md, session 9).
  void UseEstimatedLengths() {
    root_estimate.UseEstimatedLengths();
    anatomy_weight = 2.0;
  }

  std::string Check() const;
  nlohmann::json ToJson() const;
  // Frames after t that the result of frame t depends on (0 = causal; -1 =
  // the whole sequence, for the offline policy): 2D smoothing support, the
  // root window, and per lifting pass the lag of each level of the segment
  // tree (a child's decision waits for its parent's).
  int LookaheadFrames() const;
  // The online form's defaults: lag 16 (within 15% of the offline form's
  // MPJPE on the lifting table; lag 12: 17%, lag 8: 34% in session 5), three
  // root refinements as offline; look-ahead 622 frames (20.7 s at 30 fps),
  // 270 of them the torso lean prior's windows.
  static SequenceLiftOptions Online(int lag = 16);
};

struct SequenceLiftReport {
  std::vector<double> root_scales;
  int decisions = 0;          // segment-frames decided
  int decided_by_anatomy = 0;
  double path_cost = 0;       // total cost of the chosen sign paths (offline policy)
  int clamped = 0;
};

// Root scale factor per frame (see above): per frame the largest s that
// the long segments' bounds L / |Δuv| allow within the marking noise; with
// `lifted` (a previous lifting) and `camera`, the refinement of
// options.refinement over every segment but the neck, the joints at their
// lifted depths (without `camera`: the bounds moved by s_root = s_seg -
// k dz). Frames with no segment take the neighbours' value; InputError if
// no frame has any.
std::vector<double> EstimateRootScales(const KeypointSequence& keypoints, const Skeleton& skeleton,
                                       const RootScaleOptions& options,
                                       const std::vector<LiftedFrame>* lifted = nullptr,
                                       const Camera* camera = nullptr, int num_threads = 1);

// Segment lengths from the video when the performer was not measured.
// Starting from Table 2's proportions at the height of `reference`, it
// alternates a per-frame scale factor (EstimateRootScales with the current
// lengths) and each length as the `quantile` over the frames of its image
// length times that scale (a projected length only ever under-estimates),
// mirrored segments averaged, rescaled to the reference's standing height
// (Table 2 by default, or a metric skeleton giving metres). The quantile
// 0.97 (0.95 until session 8) lifted the lifting table's motions 1-3.5 mm
// better over sixteen noise draws (docs/lifting.md).
// A segment whose two joints are never seen together (or only at one
// point) is an InputError naming it, or, with kKeepProportion, keeps the
// starting proportion (Table 2 at the reference's height, then each round's).
enum class UnseenSegments { kError, kKeepProportion };
Skeleton EstimateLengthsFromSequence(const KeypointSequence& keypoints,
                                     const Skeleton& reference = Skeleton(),
                                     double quantile = 0.97,
                                     UnseenSegments unseen = UnseenSegments::kError);

// The lengths of EstimateLengthsFromSequence, corrected by lifting the
// sequence with them (LiftSequenceInChunks with `options`): each joint put
// on its own image ray at its lifted depth, each length the `quantile` over
// the frames of the segment's extent across the image plane, mirrored
// segments averaged, rescaled to the reference's standing height. The root's
// scale factor counts a forearm reaching toward the camera as longer than
// it is (its wrist is nearer than the root); the lifted depths do not.
// Over sixteen draws of the lifting table at 1 px, median MPJPE with lengths
// from the video 56.6 -> 53.9 mm at 0 deg, 74.8 -> 71.1 at 45 deg; a second
// refinement, or quantiles 0.90-0.99, no better (docs/lifting.md, session 10).
Skeleton RefineLengthsByLifting(const KeypointSequence& keypoints, const Skeleton& estimate,
                                const Skeleton& reference, const Camera& camera,
                                const SequenceLiftOptions& options, double quantile = 0.97);

// Lengths from the video, as `monocap lift --lengths-from-video` estimates
// them: EstimateLengthsFromSequence, then RefineLengthsByLifting with
// `options` after UseEstimatedLengths().
Skeleton EstimateLengthsByLifting(const KeypointSequence& keypoints, const Skeleton& reference,
                                  const Camera& camera, const SequenceLiftOptions& options);

LiftResult LiftSequenceRobust(const KeypointSequence& keypoints, const Skeleton& skeleton,
                              const Camera& camera, const SequenceLiftOptions& options,
                              SequenceLiftReport* report = nullptr);

// LiftSequenceRobust with memory bounded by the chunk, not the sequence:
// frames [a, a + chunk_frames) are lifted with ChunkContextFrames() of
// context on each side (whose results are dropped), and each kept frame is
// handed to `sink` in order, then forgotten. Every stage is local in time
// (2D smoothing, the root's window, the sign paths, which merge within a
// few frames), so the result matches the whole-sequence lifting
// (sequence_lifter_test: same signs and rules, positions within 1e-6
// skeleton units, on a 1 200-frame motion in 400-frame chunks). A constant root (kConstantFirstFrame) is the
// first chunk's frame-0 value for every chunk. Sequences of at most
// chunk_frames + 2 margins, chunk_frames 0, and the frame-by-frame
// continuity policy (whose choice carries through the whole sequence) are
// lifted at once. The report's root_scales, decisions, decided_by_anatomy
// and clamped count kept frames only; path_cost sums the chunks' paths
// (their margins included).
LiftSummary LiftSequenceInChunks(const KeypointSequence& keypoints, const Skeleton& skeleton,
                                 const Camera& camera, const SequenceLiftOptions& options,
                                 const std::function<void(LiftedFrame&&)>& sink,
                                 SequenceLiftReport* report = nullptr);

// The chunked lifting of LiftSequenceInChunks fed one frame at a time, for
// streams (a detector's live output): each chunk of options.chunk_frames is
// lifted as soon as its context of ChunkContextFrames() after it has come,
// and its frames go to `sink`, in order, then. So a frame is final, and
// handed over, at most LatencyFrames() = chunk_frames + context - 1 frames
// after it came (a chunk of 30 with the defaults' context of 420: 449
// frames, 15 s at 30 fps), and memory holds chunk_frames + 2 contexts of
// input. For a sequence of more than chunk_frames + 2 contexts the frames
// are those of LiftSequenceInChunks with the same options (which uses this
// class; a shorter one LiftSequenceInChunks lifts at once, which a stream
// cannot know to do). Frames are numbered by the order they come (their
// `index` is kept but must increase). Not for the policies that need the
// whole sequence: continuity signs, given signs or root scales, and lengths
// from the video (estimate them beforehand; Check says what is wrong).
class StreamingLifter {
 public:
  using Sink = std::function<void(LiftedFrame&&)>;
  // `source` names the stream in errors; `width` x `height` and `fps` are
  // the stream's image size and frame rate.
  StreamingLifter(const Skeleton& skeleton, const Camera& camera, const SequenceLiftOptions& options,
                  int width, int height, double fps, std::string source, Sink sink,
                  SequenceLiftReport* report = nullptr);
  StreamingLifter(const StreamingLifter&) = delete;
  StreamingLifter& operator=(const StreamingLifter&) = delete;

  // Why `options` cannot be streamed, or empty.
  static std::string Check(const SequenceLiftOptions& options);

  // The next frame of the stream; may hand earlier frames to the sink.
  void Add(KeypointFrame frame);
  // The end of the stream: the frames still held are lifted (with the
  // context there is) and handed over. InputError if no frame had anyone.
  LiftSummary Finish();

  int LatencyFrames() const { return chunk_ + margin_ - 1; }
  int frames_added() const { return added_; }
  int frames_handed_over() const { return handed_; }
  // Input frames held now (at most chunk_frames + 2 contexts).
  int frames_held() const { return static_cast<int>(frames_.size()); }

 private:
  friend LiftSummary LiftSequenceInChunks(const KeypointSequence&, const Skeleton&, const Camera&,
                                          const SequenceLiftOptions&,
                                          const std::function<void(LiftedFrame&&)>&,
                                          SequenceLiftReport*);
  struct Batch {};  // LiftSequenceInChunks: given signs and root scales allowed
  StreamingLifter(Batch, const Skeleton& skeleton, const Camera& camera,
                  const SequenceLiftOptions& options, int width, int height, double fps,
                  std::string source, Sink sink, SequenceLiftReport* report);
  // Lifts chunk [a, b) with the context up to frame hi (exclusive).
  void LiftChunk(int a, int b, int hi);
  const KeypointFrame& Frame(int t) const { return frames_[t - first_]; }
  void Hand(LiftedFrame&& f);

  Skeleton skeleton_;
  Camera camera_;
  SequenceLiftOptions options_;
  KeypointSequence part_;  // the stream's size, rate and source; frames per chunk
  Sink sink_;
  SequenceLiftReport local_report_;
  SequenceLiftReport* report_;
  LiftSummary summary_;
  int chunk_ = 0, margin_ = 0;
  std::deque<KeypointFrame> frames_;  // frames [first_, added_)
  int first_ = 0, added_ = 0, next_chunk_ = 0, handed_ = 0;
  bool finished_ = false;
  bool streaming_ = false;  // frames must come in increasing index order
  bool any_joint_ = false;
  std::vector<LiftedFrame> waiting_;  // before the first chunk that could set the root
};

}  // namespace monocap
