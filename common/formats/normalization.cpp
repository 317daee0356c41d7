// Normalisation attributes (see normalization.hpp).
#include "common/formats/normalization.hpp"

#include <cmath>

#include "common/io/error.hpp"

namespace dnf::formats {

Vec3f Normalization::apply(const Vec3f& p) const {
  return {static_cast<float>((p[0] - translation[0]) * scale), static_cast<float>((p[1] - translation[1]) * scale),
          static_cast<float>((p[2] - translation[2]) * scale)};
}

Vec3f Normalization::invert(const Vec3f& q) const {
  return {static_cast<float>(q[0] / scale + translation[0]), static_cast<float>(q[1] / scale + translation[1]),
          static_cast<float>(q[2] / scale + translation[2])};
}

nlohmann::json Normalization::to_json() const { return {{"translation", translation}, {"scale", scale}}; }

void write_normalization(h5::Writer& w, const Normalization& n) {
  w.set_attr("normalization_translation", n.translation);
  w.set_attr("normalization_scale", n.scale);
}

Normalization read_normalization(const h5::Reader& r) {
  const auto bad = [&] {
    throw InputError("attributes normalization_translation (3 numbers) and normalization_scale (> 0) are required",
                     r.path());
  };
  Normalization n;
  const auto t = r.attr_or("", "normalization_translation", nullptr);
  const auto s = r.attr_or("", "normalization_scale", nullptr);
  if (!t.is_array() || t.size() != 3 || !s.is_number()) bad();
  for (int k = 0; k < 3; ++k) {
    if (!t[k].is_number() || !std::isfinite(t[k].get<double>())) bad();
    n.translation[k] = t[k].get<double>();
  }
  n.scale = s.get<double>();
  if (!(n.scale > 0) || !std::isfinite(n.scale)) bad();
  return n;
}

}  // namespace dnf::formats
