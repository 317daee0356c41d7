// Typed reading of JSON-valued attributes: every reader of a dnf.* file turns a missing or
// mistyped key into one InputError naming the file, never a raw JSON library error.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "common/io/error.hpp"

namespace dnf::formats {

// The attribute as a JSON object (`raw` may be the object or its text); `what` names it.
nlohmann::json json_object(const nlohmann::json& raw, const std::string& what, const std::string& where);
// The same for a JSON list.
nlohmann::json json_array(const nlohmann::json& raw, const std::string& what, const std::string& where);

template <class T>
T json_get(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(std::string("no '") + key + "' entry", where);
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(std::string("entry '") + key + "' has the wrong type (" + j.at(key).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).substr(0, 40) + ")",
                     where);
  }
}

}  // namespace dnf::formats
