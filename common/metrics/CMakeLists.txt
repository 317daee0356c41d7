dnf_library(metrics DEPS dnf_cli dnf_formats dnf_geometry dnf_io TBB::tbb nlohmann_json::nlohmann_json)
