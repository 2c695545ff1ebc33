#include "nmc/sim/bounds.h"

#include <cmath>
#include <sstream>

#include "nmc/core/check.h"

namespace nmc::sim {

void CheckPointInHouse(const House& house, double x, double z, const std::string& what) {
  // Every rendered frame passes here: the messages are built only on failure.
  auto at = [&] {
    std::ostringstream os;
    os << "x " << x << ", z " << z;
    return os.str();
  };
  if (!std::isfinite(x) || !std::isfinite(z)) ThrowInputError(what, at(), "is not finite");
  const Rect b = house.Bounds();
  if (x < b.x0 - kPointMarginM || x > b.x1 + kPointMarginM || z < b.z0 - kPointMarginM ||
      z > b.z1 + kPointMarginM) {
    std::ostringstream why;
    why << "is outside the house (x " << b.x0 << " to " << b.x1 << ", z " << b.z0 << " to " << b.z1
        << " m, give or take " << kPointMarginM << " m)";
    ThrowInputError(what, at(), why.str());
  }
}

}  // namespace nmc::sim
