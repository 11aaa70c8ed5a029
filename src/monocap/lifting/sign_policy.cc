#include "monocap/lifting/sign_policy.h"

#include <cmath>

#include "monocap/util/error.h"

namespace monocap {

PaperSignPolicy::PaperSignPolicy(std::array<std::optional<int>, kNumSegments> per_segment,
                                 int default_sign)
    : per_segment_(per_segment), default_sign_(default_sign < 0 ? -1 : default_sign > 0 ? 1 : 0) {}

SignDecision PaperSignPolicy::Choose(const SignQuery& q) {
  SignDecision d;
  d.margin = 2.0 * q.roots.HalfGap();
  if (per_segment_[q.segment]) {
    d.sign = *per_segment_[q.segment];
    d.rule = "paper:given";
  } else if (default_sign_ != 0) {
    d.sign = default_sign_;
    d.rule = default_sign_ < 0 ? "paper:nearer" : "paper:farther";
  } else {
    d.sign = std::abs(q.roots.nearer) <= std::abs(q.roots.farther) ? -1 : 1;
    d.rule = "paper:most-parallel";
    d.margin = std::abs(std::abs(q.roots.nearer) - std::abs(q.roots.farther));
  }
  return d;
}

ContinuitySignPolicy::ContinuitySignPolicy(PaperSignPolicy first_frame)
    : first_frame_(std::move(first_frame)) {}

SignDecision ContinuitySignPolicy::Choose(const SignQuery& q) {
  if (!q.history || q.history->empty()) return first_frame_.Choose(q);
  const double last = q.history->back();
  const double dn = std::abs(q.roots.nearer - last);
  const double df = std::abs(q.roots.farther - last);
  SignDecision d;
  d.sign = dn <= df ? -1 : 1;
  d.rule = "continuity";
  d.margin = std::abs(dn - df);
  return d;
}

GivenSignPolicy::GivenSignPolicy(std::vector<std::array<int, kNumSegments>> signs,
                                 std::string rule)
    : signs_(std::move(signs)), rule_(std::move(rule)) {}

SignDecision GivenSignPolicy::Choose(const SignQuery& q) {
  MONOCAP_CHECK(q.frame >= 0 && q.frame < static_cast<int>(signs_.size()),
                "no given sign for frame ", q.frame);
  SignDecision d;
  d.sign = signs_[q.frame][q.segment] < 0 ? -1 : 1;
  d.rule = rule_;
  d.margin = 2.0 * q.roots.HalfGap();
  return d;
}

std::vector<std::string> SignPolicyNames() { return {"paper", "continuity"}; }

std::unique_ptr<DepthSignPolicy> MakeSignPolicy(const std::string& name) {
  if (name == "paper") return std::make_unique<PaperSignPolicy>();
  if (name == "continuity") return std::make_unique<ContinuitySignPolicy>();
  ThrowInputError("unknown depth-sign policy '", name, "'; expected one of: paper, continuity");
}

}  // namespace monocap
