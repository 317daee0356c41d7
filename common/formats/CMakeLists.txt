dnf_library(formats DEPS dnf_io nlohmann_json::nlohmann_json)
