// Tab-separated text files with a header line (the pipeline's manifests, extract's manifest.tsv).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace dnf::io {

// The fields of one line; '\r' is dropped, so CRLF files read like LF ones.
std::vector<std::string> split_tabs(const std::string& line);

struct Table {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;  // column -> value; empty lines skipped
};
// InputError when there is no header or a row's column count differs from the header's.
Table read_tsv(const std::string& path);

}  // namespace dnf::io
