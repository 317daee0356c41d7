dnf_library(meshing DEPS dnf_io dnf_cli dnf_geometry OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json assimp::assimp)
