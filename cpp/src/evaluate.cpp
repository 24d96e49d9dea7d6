// Dispatch between the quality methods.
#include "fgrasp/quality.hpp"

namespace fgrasp {

QualityResult evaluate(const Wrenches& w, Method method, Want want) {
  (void)method;
  (void)want;
  return quality_qhull(w);
}

}  // namespace fgrasp
