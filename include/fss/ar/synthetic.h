#pragma once
// Test data for the AR layer (`fss ar synth-video`): no real board video ships with Debian, so
// tests and docs render one with known poses. Not part of tracking or compositing.
#include <filesystem>
#include <string>

namespace fss {

// A synthetic test video: a printed 9x6 chessboard (25 mm squares, a white border) on a grey
// table seen by the sample photos' camera (fx = fy = 536, 640x480, no distortion) moving on a
// smooth path; the board is covered in frames [hide_from, hide_to). Writes `video` (MP4,
// same codec choice as run_ar), and, when not empty, the camera as a calibration file and the
// true poses as JSON. Returns the FourCC used.
struct SyntheticVideo {
  int frames = 60;
  double fps = 30.0;
  int still_frames = 10;  // the first frames hold the camera still
  int hide_from = -1, hide_to = -1;
  // Sensor noise: Gaussian, this standard deviation in 8-bit levels, drawn afresh for every
  // frame (a fixed seed per frame index), so that still frames differ as a camera's do; 0 = none.
  double noise = 0.0;
};
std::string write_synthetic_board_video(const std::filesystem::path& video,
                                        const std::filesystem::path& intrinsics_out,
                                        const std::filesystem::path& truth_out,
                                        const SyntheticVideo& options);

}  // namespace fss
