dnf_library(geometry DEPS dnf_io Eigen3::Eigen CGAL::CGAL OpenVDB::openvdb TBB::tbb)
