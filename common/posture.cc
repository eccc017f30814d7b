#include "common/posture.h"

#include <algorithm>
#include <cmath>

namespace burrow::common {

double PostureEase(double s) { return 0.5 - 0.5 * std::cos(M_PI * std::min(1.0, std::max(0.0, s))); }

bool PostureStep(const JointVector& from, const JointVector& to, double s, double max_step,
                 JointVector* target) {
  const double blend = PostureEase(s);
  bool held_back = false;
  for (int i = 0; i < kNumJoints; ++i) {
    const double wanted = from[i] + (to[i] - from[i]) * blend;
    const double step = wanted - (*target)[i];
    if (std::fabs(step) > max_step) {
      (*target)[i] += std::copysign(max_step, step);
      held_back = true;
    } else {
      (*target)[i] = wanted;
    }
  }
  return held_back;
}

double InsideLimits(const JointLimits& limits, double margin, double q) {
  return std::min(limits.position_max - margin, std::max(limits.position_min + margin, q));
}

}  // namespace burrow::common
