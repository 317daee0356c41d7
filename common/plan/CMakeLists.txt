dnf_library(plan TORCH DEPS dnf_cli dnf_diffusion dnf_formats dnf_io dnf_nn nlohmann_json::nlohmann_json)
