// Choosing between the two depth roots of Eq. 5 (which end of a segment is
// nearer the camera).
//
// Conventions: sign -1 takes the nearer root (the child nearer the camera,
// smaller dz), +1 the farther. Policies are asked once per frame and segment,
// in depth-first order, while a frame is lifted; a policy that decides over
// a whole sequence (see sequence policies) answers from decisions it made
// beforehand. Each decision names the rule that made it and a margin (how
// clearly it won, in skeleton units of dz unless the rule says otherwise), so
// that every choice can be explained in poses.json.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "monocap/lifting/depth.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct SignDecision {
  int sign = -1;       // -1 nearer, +1 farther
  std::string rule;    // e.g. "paper", "continuity", "clamped", "given"
  double margin = 0.0;
};

// What a policy may look at when choosing.
struct SignQuery {
  int frame = 0;          // position of the frame in the sequence (0-based)
  int frame_index = 0;    // the frame's number in the source
  int segment = 0;
  DepthRoots roots;
  // dz chosen for this segment in the previous lifted frames (most recent
  // last; empty at the start or after a gap).
  const std::vector<double>* history = nullptr;
};

class DepthSignPolicy {
 public:
  virtual ~DepthSignPolicy() = default;
  virtual std::string Name() const = 0;
  virtual SignDecision Choose(const SignQuery& query) = 0;
  // Forget all state (a new sequence starts).
  virtual void Reset() {}
};

// The paper's rule (§3.3.3): the user says, per segment, whether the child
// is nearer the camera than the parent; segments not named take
// `default_sign`: -1 the nearer root, +1 the farther, 0 (the default) the
// root of smaller |dz| — the segment closest to parallel with the image, as
// in the paper's initialisation pose. (Under perspective the roots are not
// symmetric about 0: a segment parallel to the image has roots 0 and 2m,
// so "nearer" would be wrong for it.)
class PaperSignPolicy : public DepthSignPolicy {
 public:
  explicit PaperSignPolicy(std::array<std::optional<int>, kNumSegments> per_segment = {},
                           int default_sign = 0);
  std::string Name() const override { return "paper"; }
  SignDecision Choose(const SignQuery& query) override;

 private:
  std::array<std::optional<int>, kNumSegments> per_segment_;
  int default_sign_;
};

// Continuity: the root nearest to the previous frame's dz of the same
// segment; the paper's rule where there is no previous frame.
class ContinuitySignPolicy : public DepthSignPolicy {
 public:
  explicit ContinuitySignPolicy(PaperSignPolicy first_frame = PaperSignPolicy());
  std::string Name() const override { return "continuity"; }
  SignDecision Choose(const SignQuery& query) override;

 private:
  PaperSignPolicy first_frame_;
};

// Signs fixed beforehand for every frame and segment (from a sequence-level
// solver, or from ground truth in evaluation, where `rule` says so).
class GivenSignPolicy : public DepthSignPolicy {
 public:
  // signs[frame][segment]: -1 or +1.
  GivenSignPolicy(std::vector<std::array<int, kNumSegments>> signs, std::string rule);
  std::string Name() const override { return rule_; }
  SignDecision Choose(const SignQuery& query) override;

 private:
  std::vector<std::array<int, kNumSegments>> signs_;
  std::string rule_;
};

// "paper" or "continuity" (the names used by `monocap lift --signs`).
std::unique_ptr<DepthSignPolicy> MakeSignPolicy(const std::string& name);
std::vector<std::string> SignPolicyNames();

}  // namespace monocap
