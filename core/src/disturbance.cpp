#include "auvdx/core/disturbance.hpp"

namespace auvdx {

Vec5d Disturbance::eval(double t) const {
  Vec5d f;
  for (int i = 0; i < 5; ++i) f[i] = scale * channel[i].value(t);
  return f;
}

}  // namespace auvdx
