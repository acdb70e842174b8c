#include "core/tum.h"

#include <fmt/format.h>

namespace carbench::core {

std::string formatTum(const std::vector<TumPose>& poses, const TumFormat& format) {
  const int d = format.decimals, r = format.rotation_decimals;
  std::string out = format.header ? "# t x y z qx qy qz qw\n" : "";
  for (const auto& p : poses) {
    const Eigen::Quaterniond& q = p.orientation;
    if (format.planar) {
      out += fmt::format("{:.{}f} {:.{}f} {:.{}f} 0 0 0 {:.{}f} {:.{}f}\n", p.t, d, p.position.x(), d, p.position.y(), d,
                         q.z(), r, q.w(), r);
    } else {
      out += fmt::format("{:.{}f} {:.{}f} {:.{}f} {:.{}f} {:.{}f} {:.{}f} {:.{}f} {:.{}f}\n", p.t, d, p.position.x(), d,
                         p.position.y(), d, p.position.z(), d, q.x(), r, q.y(), r, q.z(), r, q.w(), r);
    }
  }
  return out;
}

}  // namespace carbench::core
