dnf_library(cli DEPS dnf_io CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_sources(dnf_cli PRIVATE ${CMAKE_BINARY_DIR}/generated/presets.cpp)
