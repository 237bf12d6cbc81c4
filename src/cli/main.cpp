// fss: fuzzy soft shadows for augmented reality, command line.
// Exit codes: 0 success, 2 bad input (one message naming the file, line and key), 1 failure,
// 130/143/129 interrupted by SIGINT/SIGTERM/SIGHUP (nothing written).
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif
#include <cstdlib>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/io.h"
#include "fss/version.h"

namespace fss::cli {
std::string data_dir() {
  if (const char* d = std::getenv("FSS_DATA_DIR"); d && *d) return d;
  return std::string(FSS_SOURCE_DIR) + "/data";
}

std::filesystem::path existing_file(const std::string& path, const char* flag) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(fmt::format("{} {}: file not found", flag, path));
  return path;
}
}  // namespace fss::cli

namespace {
int run(int argc, char** argv) {
  auto logger = spdlog::stderr_color_st("fss");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("fss: %^%l%$: %v");
  spdlog::set_level(spdlog::level::warn);

  CLI::App app{"fss: fuzzy soft shadows for augmented reality"};
  app.require_subcommand(1);
  // The global flags are accepted before or after any subcommand, nested ones included: a
  // subcommand hands the options it does not know on to its parent. Subcommands inherit
  // fallthrough when they are added, so this comes before the add_*_command calls.
  app.fallthrough();
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "log what is being done");
  app.set_version_flag("--version", std::string("fss ") + FSS_VERSION_STRING, "print the version and exit");
  app.parse_complete_callback([&] {
    if (verbose) spdlog::set_level(spdlog::level::info);
  });
  fss::cli::add_render_command(app);
  fss::cli::add_fis_commands(app);
  fss::cli::add_demo_command(app);
  fss::cli::add_eval_command(app);
  fss::cli::add_bench_command(app);
  fss::cli::add_ar_command(app);
  fss::cli::add_light_commands(app);
  fss::cli::add_live_command(app);
  // Interrupts remove this command's temporaries and exit 128 + signal (fss/io.h); the
  // batch lands every output of the command together at the end, or none of them.
  fss::install_interrupt_cleanup();
  try {
    fss::OutputBatch outputs;
    app.parse(argc, argv);
    outputs.commit();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints CLI11's message
    return 2;
  } catch (const fss::InputError& e) {
    std::cerr << "fss: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fss: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  fss::keep_heap_between_frames();
  const int code = run(argc, argv);
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizer build's leak check, now rather than after the static destructors: at exit
  // TBB's and Embree's worker threads wind down while LeakSanitizer's tracer stops the world,
  // and the tracer then dies ("Tracer caught signal 11"; docs/reliability.md). Here they are
  // parked and every object still owned by a static is reachable.
  __lsan_do_leak_check();
#endif
  return code;
}
