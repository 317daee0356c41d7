// Loading dictionary files with their network (see dictionary_file.hpp).
#include "common/dictionary/dictionary_file.hpp"

namespace dnf::dictionary {

LoadedDictionary load_dictionary(const std::string& path, const std::string& kind) {
  LoadedDictionary d;
  d.file = formats::read_dictionary_file(path, kind);
  d.net = DictionaryNetwork(d.file.config, d.file.k, d.file.r);
  d.net->load(d.file.layers);
  d.file.layers.clear();  // the network holds them now
  return d;
}

}  // namespace dnf::dictionary
