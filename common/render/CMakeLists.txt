find_package(ZLIB REQUIRED)
dnf_library(render DEPS dnf_geometry dnf_io OpenEXR::OpenEXR ZLIB::ZLIB)
