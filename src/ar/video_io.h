#pragma once
// MP4 output through OpenCV's FFmpeg writer: H.264 where the FFmpeg build has an encoder for
// it, else MPEG-4 part 2. Frames go to a temporary file beside the target, renamed over it
// by finish(); destroyed unfinished (an error), the temporary file is removed.
#include <filesystem>
#include <string>

#include <opencv2/videoio.hpp>

namespace fss {

class VideoEncoder {
 public:
  // Tries FourCC "avc1", then "H264", then "mp4v". Throws RuntimeError when none opens.
  VideoEncoder(const std::filesystem::path& output, double fps, int width, int height);
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  void write(const cv::Mat& bgr);
  // Closes the stream (the MP4 index is written), checks that every frame reads back, and
  // renames the file into place (with the command's other outputs, under an OutputBatch).
  void finish();
  const std::string& codec() const { return codec_; }

 private:
  std::filesystem::path output_, tmp_;
  cv::VideoWriter writer_;
  std::string codec_;
  long frames_ = 0;
  bool done_ = false;
};

}  // namespace fss
