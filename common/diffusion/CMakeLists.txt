dnf_library(diffusion TORCH DEPS dnf_cli dnf_formats dnf_io dnf_nn nlohmann_json::nlohmann_json)
