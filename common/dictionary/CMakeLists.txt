dnf_library(dictionary TORCH DEPS dnf_nn dnf_io dnf_cli)
