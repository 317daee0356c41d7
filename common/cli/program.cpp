// Program conventions, messages, interrupts and progress (see program.hpp).
#include "common/cli/program.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>

#include <tbb/global_control.h>

#include "common/io/version.hpp"

namespace dnf::cli {
namespace {
std::string g_name = "dnf";
bool g_quiet = false;
std::atomic<bool> g_interrupted{false};
std::unique_ptr<tbb::global_control> g_threads;

void on_signal(int) { g_interrupted = true; }

std::string quote_arg(const std::string& a) {
  if (!a.empty() && a.find_first_of(" \t\n'\"\\$`*?;&|<>()") == std::string::npos) return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

const std::string& program_name() { return g_name; }
bool quiet() { return g_quiet; }
void set_quiet(bool q) { g_quiet = q; }
void warn(const std::string& message) { std::cerr << g_name << ": warning: " << message << std::endl; }
void info(const std::string& message) {
  if (!g_quiet) std::cerr << g_name << ": " << message << std::endl;
}

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool interrupted() { return g_interrupted.load(); }
void reset_interrupted() { g_interrupted = false; }

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Program::Program(std::string name, std::string summary, std::string reads, std::string writes, std::string example)
    : name_(std::move(name)), app_(summary, name_) {
  g_name = name_;
  app_.footer("Reads:   " + reads + "\nWrites:  " + writes + "\nExample: " + example +
              "\nExit codes: 0 ok, 1 failure, 2 usage error, 3 invalid input, 4 interrupted (resumable).");
  app_.add_flag("-q,--quiet", common_.quiet, "No progress or informational messages on stderr");
  // Machine-readable option table (docs/gen-options.py builds docs/stages.md from it).
  app_.add_flag("--describe-options", describe_, "Print every option as JSON and exit")->group("");
  app_.get_formatter()->column_width(34);
}

CLI::Option* Program::add_output(const std::string& help, bool required) {
  auto* o = app_.add_option("-o,--output", common_.output, help)->type_name("PATH");
  if (required) o->required();
  return o;
}

void Program::add_force() { app_.add_flag("--force", common_.force, "Replace outputs that already exist"); }

void Program::add_seed(uint64_t default_seed) {
  common_.seed = default_seed;
  // Checked as text: an unsigned conversion would silently wrap "-1".
  app_.add_option("--seed", common_.seed, "Random seed (same seed + inputs + threads = same output)")
      ->check(CLI::Validator(
          [](const std::string& v) {
            return !v.empty() && v.find_first_not_of("0123456789") == std::string::npos
                       ? std::string()
                       : std::string("must be an integer in [0, 2^64)");
          },
          "UINT64"))
      ->capture_default_str();
}

void Program::add_threads() {
  has_threads_ = true;
  app_.add_option("--threads", common_.threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
}

nlohmann::json Program::describe_options() const {
  nlohmann::json options = nlohmann::json::object();
  for (const CLI::Option* o : app_.get_options()) {
    if (o->get_group().empty() || o->get_lnames().empty()) continue;
    const std::string name = "--" + o->get_lnames().front();
    if (name == "--help") continue;
    options[name] = {{"help", o->get_description()}, {"flag", o->get_expected_min() == 0},
                     {"default", o->get_default_str()}, {"required", o->get_required()}};
  }
  for (const auto& d : describers_) d(options);
  return {{"program", name_}, {"options", options}};
}

h5::Provenance provenance(const nlohmann::json& config, uint64_t seed, const std::string& command) {
  h5::Provenance p;
  p.producer = io::producer(g_name);
  p.command = command;
  p.config = config;
  p.seed = seed;
  return p;
}

h5::Provenance Program::provenance(const std::string& format, const nlohmann::json& config,
                                   const std::string& version) const {
  h5::Provenance p = cli::provenance(config, common_.seed, command_line_);
  p.format = format;
  p.version = version;
  return p;
}

int Program::run(int argc, char** argv, const std::function<void()>& body) {
  for (int i = 0; i < argc; ++i) command_line_ += (i ? " " : "") + quote_arg(i == 0 ? name_ : argv[i]);
  argv_.assign(argv, argv + argc);
  if (resumable_) install_interrupt_handler();
  // Before parsing: the description needs no required option.
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--describe-options") {
      std::cout << describe_options().dump(2) << std::endl;
      return kExitOk;
    }
  // Every floating-point option refuses nan and inf: CLI11's ranges compare, and nan passes any
  // comparison ("--memory nan" was accepted). (Preset-backed options check their own values.)
  for (CLI::Option* o : app_.get_options([](CLI::Option* o) { return o->get_type_name().rfind("FLOAT", 0) == 0; }))
    o->check(CLI::Validator(
        [](std::string& v) {
          char* end = nullptr;
          const double d = std::strtod(v.c_str(), &end);
          return end != v.c_str() && *end == '\0' && !std::isfinite(d) ? std::string("must be a finite number")
                                                                         : std::string();
        },
        ""));
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    for (const auto& hook : help_hooks_) hook();
    std::cout << app_.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp& e) {
    std::cout << app_.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::cerr << name_ << ": error: " << e.what() << "\n" << "hint: see " << name_ << " --help" << std::endl;
    return kExitUsage;
  }
  g_quiet = common_.quiet;
  if (has_threads_ && common_.threads > 0)
    g_threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<size_t>(common_.threads));
  try {
    if (launcher_) {
      const int code = launcher_();
      if (code >= 0) return code;
    }
    body();
    std::cout.flush();
    if (!std::cout) throw Failure(std::string("cannot write to stdout: ") + std::strerror(errno ? errno : EIO));
  } catch (const Error& e) {
    std::cerr << name_ << ": error: " << e.what() << std::endl;
    if (!e.hint().empty()) std::cerr << "hint: " << e.hint() << std::endl;
    return e.code();
  } catch (const std::bad_alloc&) {
    std::cerr << name_ << ": error: out of memory" << std::endl;
    return kExitFailure;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    // Library exceptions (libtorch in particular) can carry long multi-line traces.
    const auto nl = msg.find('\n');
    if (nl != std::string::npos) msg = msg.substr(0, nl);
    std::cerr << name_ << ": error: " << msg << std::endl;
    return kExitFailure;
  }
  return kExitOk;
}

Progress::Progress(std::string label, int64_t total)
    : label_(std::move(label)), total_(total), tty_(isatty(STDERR_FILENO)), start_(now_seconds()) {}

Progress::~Progress() {
  if (!finished_ && tty_ && !g_quiet && last_print_ > -1e8) std::cerr << std::endl;
}

void Progress::update(int64_t done, const std::string& status) {
  done_ = done;
  if (g_quiet) return;
  const double t = now_seconds();
  const double interval = tty_ ? 0.1 : 5.0;
  if (t - last_print_ < interval && done < total_) return;
  last_print_ = t;
  const double frac = total_ > 0 ? std::min(1.0, static_cast<double>(done) / total_) : 0.0;
  const double elapsed = t - start_;
  char eta[64] = "";
  if (frac > 0 && frac < 1) std::snprintf(eta, sizeof eta, " eta %.0fs", elapsed * (1 - frac) / frac);
  if (tty_) {
    const int width = 28, filled = static_cast<int>(frac * width);
    std::string bar(filled, '=');
    if (filled < width) bar += '>' + std::string(width - filled - 1, ' ');
    std::fprintf(stderr, "\r%s: %s [%s] %3.0f%% %lld/%lld%s %s\033[K", g_name.c_str(), label_.c_str(), bar.c_str(),
                 frac * 100, static_cast<long long>(done), static_cast<long long>(total_), eta, status.c_str());
  } else {
    std::fprintf(stderr, "%s: %s %3.0f%% %lld/%lld %.1fs%s %s\n", g_name.c_str(), label_.c_str(), frac * 100,
                 static_cast<long long>(done), static_cast<long long>(total_), elapsed, eta, status.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  if (g_quiet) return;
  const double elapsed = now_seconds() - start_;
  std::fprintf(stderr, "%s%s: %s done %lld in %.1fs %s\n", tty_ ? "\r\033[K" : "", g_name.c_str(), label_.c_str(),
               static_cast<long long>(std::max(done_, total_)), elapsed, status.c_str());
  std::fflush(stderr);
}

}  // namespace dnf::cli
