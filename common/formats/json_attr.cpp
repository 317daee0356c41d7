// JSON attribute helpers (see json_attr.hpp).
#include "common/formats/json_attr.hpp"

namespace dnf::formats {

namespace {
nlohmann::json parsed(const nlohmann::json& raw, const std::string& what, const std::string& where) {
  if (!raw.is_string()) return raw;
  try {
    return nlohmann::json::parse(raw.get<std::string>());
  } catch (const nlohmann::json::exception&) {
    throw InputError("attribute " + what + " is not valid JSON", where);
  }
}
}  // namespace

nlohmann::json json_object(const nlohmann::json& raw, const std::string& what, const std::string& where) {
  nlohmann::json j = parsed(raw, what, where);
  if (!j.is_object()) throw InputError("attribute " + what + " is not a JSON object", where);
  return j;
}

nlohmann::json json_array(const nlohmann::json& raw, const std::string& what, const std::string& where) {
  nlohmann::json j = parsed(raw, what, where);
  if (!j.is_array()) throw InputError("attribute " + what + " is not a JSON list", where);
  return j;
}

}  // namespace dnf::formats
