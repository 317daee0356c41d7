find_package(ZLIB REQUIRED)
dnf_library(render DEPS dnf_io OpenEXR::OpenEXR ZLIB::ZLIB OpenVDB::openvdb TBB::tbb)
