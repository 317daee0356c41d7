dnf_library(geometry DEPS dnf_io dnf_cli Eigen3::Eigen CGAL::CGAL OpenVDB::openvdb TBB::tbb)
