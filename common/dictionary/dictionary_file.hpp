// A dictionary file (formats::DictionaryFile) with its network built, for the programs that
// evaluate it (extract, svd-compress's own checks), and the file a compression run writes.
#pragma once
#include <string>

#include "common/dictionary/network.hpp"
#include "common/formats/dictionary_file.hpp"

namespace dnf::dictionary {

struct LoadedDictionary {
  formats::DictionaryFile file;
  DictionaryNetwork net{nullptr};
};

// Reads and checks the file (formats::read_dictionary_file) and loads its network.
LoadedDictionary load_dictionary(const std::string& path, const std::string& kind = "");

}  // namespace dnf::dictionary
