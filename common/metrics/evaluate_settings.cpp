// evaluate's preset keys (see evaluate.hpp).
#include "common/metrics/evaluate.hpp"

namespace dnf::metrics {

cli::KeyTable evaluate_keys() { return {cli::integer_key("points", 1, 1e7, "Surface points per frame")}; }

}  // namespace dnf::metrics
