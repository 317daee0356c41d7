// The normalisation of a sequence (docs/formats.md "Training samples"): normalised = (input -
// translation) * scale, stored as the root attributes normalization_translation and
// normalization_scale of samples files and normalised mesh sequences.
#pragma once
#include <array>

#include <nlohmann/json.hpp>

#include "common/io/h5.hpp"
#include "common/io/mesh.hpp"

namespace dnf::formats {

struct Normalization {
  std::array<double, 3> translation{0.0, 0.0, 0.0};
  double scale = 1.0;

  Vec3f apply(const Vec3f& p) const;
  Vec3f invert(const Vec3f& q) const;  // back to the input's space
  nlohmann::json to_json() const;      // {"translation": [...], "scale": s}
};

void write_normalization(h5::Writer& w, const Normalization& n);
// InputError naming the file when the attributes are absent or not a finite positive scale.
Normalization read_normalization(const h5::Reader& r);

}  // namespace dnf::formats
