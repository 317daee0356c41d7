// extract's preset keys (torch-free; see extract.hpp).
#include "common/dictionary/extract.hpp"

namespace dnf::dictionary {

cli::KeyTable extract_keys() {
  return {cli::integer_key("resolution", 4, 2048, "Grid points per axis over [-1, 1]^3 (paper 256)"),
          cli::real_key("min_component", 0, 1,
                        "Drop mesh pieces smaller than this fraction of the largest (0 = keep all, as the paper)"),
          cli::text_key("precision", {"fp32", "bf16", "auto"},
                        "Matrix products of the shape network on dense grids: fp32, bf16 or auto (bf16 where native); "
                        "with bf16 the values near the surface are computed again in fp32, so the meshes are the fp32 "
                        "ones (sparse grids stay fp32)")};
}

}  // namespace dnf::dictionary
