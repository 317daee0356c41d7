dnf_library(geometry VDB DEPS dnf_cli dnf_formats dnf_io OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json PRIVATE_DEPS CGAL::CGAL)
