dnf_library(synth VDB DEPS dnf_geometry dnf_io Eigen3::Eigen assimp::assimp OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)
