dnf_library(synth DEPS dnf_geometry dnf_render assimp::assimp OpenVDB::openvdb TBB::tbb Eigen3::Eigen)
