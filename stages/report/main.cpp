// report: a run folder -> OUT/report/index.html, a page to look at the run: the generated and
// training animals in 3D, the metrics, the training curves, the stage times and the commands.
#include "common/cli/program.hpp"
#include "common/report/report.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "report", "A web page of a pipeline run: animals in 3D, metrics, training curves, stage times, provenance.",
      "RUN_DIR, the OUT folder of a pipeline run: generated/ (.glb), manifest.tsv (training sequences), "
      "metrics.json, fields/ dict/ priors/ (loss curves, provenance), logs/stage-times.tsv; missing pieces are "
      "noted on the page",
      "a folder (default RUN_DIR/report): index.html, viewer.js (three.js), models/*.glb and *.glb.js, copies of "
      "preview.png and metrics.json; open index.html from disk or any static server",
      "report runs/demo -o runs/demo/report --force");
  dnf::report::ReportOptions opt;
  auto& app = prog.app();
  app.add_option("run", opt.run_dir, "The run folder (OUT of make pipeline)")->required()->type_name("RUN_DIR");
  prog.add_output("Report folder (default RUN_DIR/report)", false);
  app.add_option("--train-animals", opt.train_animals,
                 "Training animals to show when metrics.json names no nearest training sequences")
      ->capture_default_str();
  app.add_option("--fps", opt.fps, "Frames per second of the training animals' animation")->capture_default_str();
  app.add_option("--data", opt.data_dir,
                 "Folder to look for training sequences (by file name) whose manifest.tsv path does not exist")
      ->type_name("DIR");
  prog.add_force();
  return prog.run(argc, argv, [&] {
    opt.output = prog.common().output.empty() ? opt.run_dir + "/report" : prog.common().output;
    opt.force = prog.common().force;
    opt.command = prog.command_line();
    const dnf::report::ReportSummary s = dnf::report::write_report(opt);
    dnf::cli::info("wrote " + opt.output + "/index.html: " + std::to_string(s.generated) + " generated and " +
                   std::to_string(s.training) + " training animal(s)" +
                   (s.notes ? ", " + std::to_string(s.notes) + " note(s) on missing inputs" : ""));
  });
}
