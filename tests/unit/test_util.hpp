// Shared helpers for unit tests: temporary folders and analytic mesh fixtures.
#pragma once
#include <string>
#include <vector>

#include "common/io/h5.hpp"
#include "common/io/mesh.hpp"

namespace dnf::test {

// A fresh directory removed at the end of the test.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Closed, consistently outward-oriented analytic fixtures.
Mesh make_sphere(float radius, int subdivisions);        // icosphere
Mesh make_box(float hx, float hy, float hz);             // 12 triangles
Mesh make_torus(float major, float minor, int nu, int nv);
Mesh make_capsule(float radius, float half_length, int segments);  // along z
bool file_exists(const std::string& path);

// Provenance of a file a test writes: its format and the test as producer.
h5::Provenance provenance(const std::string& format, const std::string& producer);

// Two loss curves of one length compared as means over consecutive windows of `window` values
// (single steps are noisy): the largest |mean(b) - mean(a)| / mean(a) over the windows.
double worst_window_difference(const std::vector<float>& a, const std::vector<float>& b, size_t window);

}  // namespace dnf::test
