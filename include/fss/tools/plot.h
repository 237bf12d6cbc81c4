#pragma once
// Plots of fss data through gnuplot (which must be on PATH; Debian package gnuplot-nox).
#include <filesystem>

#include "fss/fuzzy.h"

namespace fss {

// One PNG, 1400 x 900: the membership functions of every input and of the output (each term a
// labelled curve), the control surface shadow(visibility, distance) as a heat map over a
// table_size x table_size grid of the values the renderer bakes (points where no rule fires,
// which evaluate to 0, are marked), and shadow against visibility at a few distances. A
// three-input system gets three surfaces, at its third input 0, 0.5 and 1, and its slices at 0.5.
// The PNG is written atomically (fss/io.h). Throws RuntimeError with gnuplot's message when
// gnuplot is missing or fails.
void plot_fuzzy_system(const FuzzySystem& system, const std::filesystem::path& png,
                       int table_size = 128);

}  // namespace fss
