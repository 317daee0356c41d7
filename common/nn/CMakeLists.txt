dnf_library(nn TORCH DEPS dnf_cli dnf_formats dnf_io nlohmann_json::nlohmann_json)
