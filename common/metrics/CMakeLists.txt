dnf_library(metrics DEPS dnf_io dnf_geometry TBB::tbb nlohmann_json::nlohmann_json)
