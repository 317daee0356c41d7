// anim-info: what is inside a mesh, mesh-sequence or any dnf4d HDF5 file (the work is in
// common/geometry/describe.cpp).
#include <iostream>

#include "common/cli/program.hpp"
#include "common/geometry/describe.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog("anim-info", "Summarise a mesh, mesh sequence or dnf4d HDF5 file.",
                         "FILE: .anime, mesh-sequence .h5, .obj/.ply/.off, or any dnf4d .h5 ('-' = stdin)",
                         "a summary on stdout (text, or JSON with --json)", "anim-info --json horse.anime");
  std::string input;
  bool as_json = false;
  prog.app().add_option("input", input, "File to describe ('-' reads stdin)")->required();
  prog.app().add_flag("--json", as_json, "Print JSON for machines");
  return prog.run(argc, argv, [&] {
    const nlohmann::json j = dnf::geometry::describe_file(input);
    // Attributes are whatever a file holds: bytes that are not UTF-8 are replaced, not fatal.
    if (as_json) std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    else dnf::geometry::print_description(j, std::cout);
  });
}
