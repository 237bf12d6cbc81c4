#pragma once
// The fss command line: one function per subcommand group, registered on the CLI11 app.
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace fss::cli {

// Each registration returns nothing; the subcommand's callback does the work and throws
// fss::InputError (exit 2) or any other exception (exit 1).
void add_render_command(CLI::App& app);
void add_fis_commands(CLI::App& app);
void add_demo_command(CLI::App& app);
// Each in its own file (cmd_<name>.cpp).
void add_eval_command(CLI::App& app);       // fss eval
void add_bench_command(CLI::App& app);      // fss bench
void add_fis_fit_command(CLI::App& fis);    // fss fis fit
void add_ar_command(CLI::App& app);         // fss ar
void add_light_commands(CLI::App& app);     // fss light estimate
void add_live_command(CLI::App& app);       // fss live (src/live/)

// For floating-point options: CLI11 reads "nan" and "inf" as numbers, which no option means.
inline const CLI::Validator kFinite(
    [](std::string& text) {
      try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (!std::isfinite(v)) return std::string("expected a finite number, got ") + text;
      } catch (const std::exception&) {
        // Not a number at all: CLI11's own conversion reports it.
      }
      return std::string();
    },
    "FINITE");

// The input file an option names, or InputError "FLAG PATH: file not found".
std::filesystem::path existing_file(const std::string& path, const char* flag);

// Where the git-ignored data/ folder is: $FSS_DATA_DIR, else <source>/data.
std::string data_dir();

}  // namespace fss::cli
