// compare-runs: one table of several runs on the same split (ablations: make ablation); the work
// is in common/metrics/compare.cpp.
#include <iostream>

#include "common/cli/program.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/metrics/compare.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "compare-runs", "One table (markdown and CSV) of several runs' metrics with intervals, reconstruction and motion.",
      "NAME=RUN_DIR...: run folders with metrics.json (and dict/*.h5 for the reconstruction errors)",
      "the markdown table on stdout or -o; --csv also the CSV; --json the table as JSON",
      "compare-runs latent=runs/x/ablation/latent svd=runs/x/ablation/svd dnf=runs/x -o ablation.md --csv ablation.csv");
  std::vector<std::string> specs;
  std::string csv, json_out;
  prog.app().add_option("runs", specs, "NAME=RUN_DIR, one per row")->required()->type_name("NAME=DIR...");
  prog.app().add_option("--csv", csv, "Also write the table as CSV here")->type_name("PATH");
  prog.app().add_option("--json", json_out, "Also write the table as JSON here")->type_name("PATH");
  prog.common().output = "-";
  prog.add_output("Markdown table ('-' = stdout, the default)", false);
  prog.add_force();
  return prog.run(argc, argv, [&] {
    std::vector<dnf::metrics::RunRow> runs;
    for (const auto& s : specs) {
      const auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
        throw dnf::UsageError("run '" + s + "' is not NAME=RUN_DIR");
      runs.push_back({s.substr(0, eq), s.substr(eq + 1)});
    }
    const bool force = prog.common().force;
    const std::string out = prog.common().output;
    for (const auto& p : {out, csv, json_out})
      if (!p.empty() && p != "-") dnf::io::check_output_path(p, force);
    const nlohmann::json table = dnf::metrics::compare_runs(runs);
    auto write = [&](const std::string& path, const std::string& text) {
      dnf::io::write_all(path, std::vector<char>(text.begin(), text.end()), force);
    };
    const std::string md = dnf::metrics::comparison_markdown(table);
    if (!csv.empty()) write(csv, dnf::metrics::comparison_csv(table));
    if (!json_out.empty()) write(json_out, table.dump(2) + "\n");
    if (out == "-") std::cout << md << std::flush;
    else write(out, md);
  });
}
