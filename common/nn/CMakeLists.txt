dnf_library(nn TORCH DEPS dnf_io dnf_cli)
