#pragma once
// gnuplot as a child process for the plots (fss fis plot, fss eval's quality-time plots).
#include <filesystem>
#include <string>

namespace fss {

// Runs `gnuplot SCRIPT` with its output discarded and its errors written to `errors`. The
// interrupt handler stops it before removing temporaries (fss/io.h). Returns an empty string
// on success, else what went wrong (exit status, signal, or the errors it printed).
std::string run_gnuplot(const std::filesystem::path& script, const std::filesystem::path& errors);

}  // namespace fss
