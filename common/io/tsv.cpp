// Tab-separated files (see tsv.hpp).
#include "common/io/tsv.hpp"

#include <sstream>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"

namespace dnf::io {

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == '\t') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

Table read_tsv(const std::string& path) {
  const std::vector<char> bytes = read_all(path);
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  if (!std::getline(in, line) || split_tabs(line) == std::vector<std::string>{""})
    throw InputError("no header line", path);
  Table t;
  t.header = split_tabs(line);
  for (int lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = split_tabs(line);
    if (cells.size() != t.header.size())
      throw InputError("line " + std::to_string(lineno) + " has " + std::to_string(cells.size()) +
                           " columns, the header " + std::to_string(t.header.size()), path);
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < cells.size(); ++k) row[t.header[k]] = cells[k];
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace dnf::io
