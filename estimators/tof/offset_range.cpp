#include "estimators/tof/offset_range.h"

namespace depthsim::estimators::tof {

OffsetRange range_from_path(double l, const sim::Vec3d& u, const sim::Vec3d& e) {
    const double ue = u.dot(e);
    const double e2 = e.squaredNorm();
    const double denominator = l - ue;
    if (!(l * l > e2) || !(denominator > 0.0)) return {};
    // |d u - e|^2 = (l - d)^2  =>  d (2 l - 2 u.e) = l^2 - |e|^2.
    const double d = (l * l - e2) / (2.0 * denominator);
    // dd/dl = (l^2 - 2 l u.e + |e|^2) / (2 (l - u.e)^2), and dl/dh = 2.
    return {d, (l * l - 2.0 * l * ue + e2) / (denominator * denominator)};
}

}  // namespace depthsim::estimators::tof
