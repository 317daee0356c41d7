// The conventions every dnf4d program follows: one CLI11 option table, --help that says what
// is read and written, -o for the output, --quiet/--seed/--threads/--force, one-line errors
// with documented exit codes (common/io/error.hpp), and the provenance of what it writes.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/io/error.hpp"
#include "common/io/h5.hpp"

namespace dnf::cli {

struct CommonOptions {
  std::string output;   // -o; "-" = stdout
  bool quiet = false;
  bool force = false;   // replace existing outputs
  uint64_t seed = 0;
  int threads = 0;      // 0 = all cores
};

class Program {
 public:
  // reads/writes/example end up in --help.
  Program(std::string name, std::string summary, std::string reads, std::string writes, std::string example);

  CLI::App& app() { return app_; }
  CommonOptions& common() { return common_; }
  const std::string& name() const { return name_; }

  // Standard options; call the ones the program supports before run().
  CLI::Option* add_output(const std::string& help, bool required = true);
  void add_force();
  void add_seed(uint64_t default_seed = 1);
  void add_threads();

  // Parses argv and runs body; maps exceptions to "name: error: ..." and exit codes. stdout is
  // flushed and checked at the end (a full disk or a closed pipe is a failure, exit 1).
  int run(int argc, char** argv, const std::function<void()>& body);

  // Called before --help is printed (after parsing, so option values such as --preset are known).
  void add_help_hook(std::function<void()> hook) { help_hooks_.push_back(std::move(hook)); }
  // Adds entries to the hidden --describe-options JSON (keyed by option name, e.g. "--epochs").
  void add_describer(std::function<void(nlohmann::json& options)> f) { describers_.push_back(std::move(f)); }
  // Training programs: SIGINT/SIGTERM are caught from the start of run() (the training loop
  // writes a checkpoint and exits 4 as soon as it starts, even when the signal came earlier).
  void set_resumable() { resumable_ = true; }
  // Called after parsing, before the body: returns an exit code to end with instead of running
  // the body, or -1 to run it (nn::add_scale_options starts local ranks this way).
  void set_launcher(std::function<int()> launcher) { launcher_ = std::move(launcher); }
  const std::vector<std::string>& argv() const { return argv_; }

  std::string command_line() const { return command_line_; }
  h5::Provenance provenance(const std::string& format, const nlohmann::json& config,
                            const std::string& version = "1.0") const;

 private:
  std::string name_;
  CLI::App app_;
  CommonOptions common_;
  std::string command_line_;
  bool has_threads_ = false;
  bool resumable_ = false;
  bool describe_ = false;  // never set: --describe-options is handled before parsing
  std::vector<std::function<void()>> help_hooks_;
  std::function<int()> launcher_;
  std::vector<std::string> argv_;
  std::vector<std::function<void(nlohmann::json&)>> describers_;
  nlohmann::json describe_options() const;
};

// Copies the common options into a job that has output, force, seed, threads and command fields
// (the fitting, compressing, training and sampling programs), and records the thread count in
// its config. --quiet needs no copy: progress and messages read cli::quiet().
template <class Job>
void take_common(Program& prog, Job& job, nlohmann::json& config) {
  const CommonOptions& c = prog.common();
  job.output = c.output;
  job.force = c.force;
  job.seed = c.seed;
  job.threads = c.threads;
  job.command = prog.command_line();
  config["threads"] = c.threads;
}

// Provenance of a file the running program writes: producer = program name and dnf4d version.
h5::Provenance provenance(const nlohmann::json& config, uint64_t seed, const std::string& command);

// Name of the running program, for messages from library code ("dnf" before run()).
const std::string& program_name();
bool quiet();
void set_quiet(bool q);  // e.g. ranks other than 0 of a data-parallel run
void warn(const std::string& message);  // stderr, always
void info(const std::string& message);  // stderr, unless --quiet

// SIGINT/SIGTERM set a flag that long loops poll (training writes a checkpoint and exits 4).
void install_interrupt_handler();
bool interrupted();
void reset_interrupted();  // for tests

// Progress on stderr: a bar on a terminal, a plain line every few seconds otherwise.
class Progress {
 public:
  Progress(std::string label, int64_t total);
  ~Progress();
  void update(int64_t done, const std::string& status = "");
  void finish(const std::string& status = "");

 private:
  std::string label_;
  int64_t total_;
  bool tty_;
  bool finished_ = false;
  double start_;
  double last_print_ = -1e9;
  int64_t done_ = 0;
};

double now_seconds();

}  // namespace dnf::cli
