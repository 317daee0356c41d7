dnf_library(diffusion TORCH DEPS dnf_nn dnf_io dnf_cli)
