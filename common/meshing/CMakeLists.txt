dnf_library(meshing VDB DEPS dnf_cli dnf_geometry dnf_io OpenVDB::openvdb nlohmann_json::nlohmann_json)
