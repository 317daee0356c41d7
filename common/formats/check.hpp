// Value checks shared by the format readers.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "common/io/error.hpp"

namespace dnf::formats {

template <class T>
void check_finite(const std::vector<T>& v, const std::string& where) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw InputError("non-finite value at element " + std::to_string(i), where);
}

}  // namespace dnf::formats
