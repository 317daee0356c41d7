dnf_library(io DEPS hdf5::hdf5 hdf5::hdf5_hl nlohmann_json::nlohmann_json OpenVDB::openvdb TBB::tbb)
