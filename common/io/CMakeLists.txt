dnf_library(io VDB DEPS hdf5::hdf5 nlohmann_json::nlohmann_json OpenVDB::openvdb Blosc::blosc ZLIB::ZLIB
            NOT_MINIMAL vdb.cpp MINIMAL_DEPS hdf5::hdf5 nlohmann_json::nlohmann_json)
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS DNF_VERSION="${PROJECT_VERSION}")
