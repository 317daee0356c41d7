// Small HTML helpers for the report page: escaping, numbers, and any JSON value as HTML (nested
// tables), so fields the page does not know yet still show.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::report {

std::string escape(const std::string& text);  // &, <, >, " and '
// Integers as they are, other numbers with 4 significant digits ("0.0123", "1.5e-05").
std::string format_number(double v);
std::string format_value(const nlohmann::json& v);  // numbers as above, strings escaped, ...

// Any JSON value: scalars inline, arrays of objects as one table, objects as key/value tables.
std::string json_html(const nlohmann::json& v);

// A table with a header row; cells are HTML already.
std::string table_html(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       const std::string& css_class = "");

}  // namespace dnf::report
