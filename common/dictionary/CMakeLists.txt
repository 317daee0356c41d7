dnf_library(dictionary TORCH DEPS dnf_cli dnf_formats dnf_geometry dnf_io dnf_meshing dnf_nn nlohmann_json::nlohmann_json
            NOT_MINIMAL extract.cpp extract_settings.cpp MINIMAL_DEPS dnf_cli dnf_formats dnf_io dnf_nn nlohmann_json::nlohmann_json)
