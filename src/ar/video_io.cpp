#include "ar/video_io.h"

#include <fstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "fss/error.h"
#include "fss/io.h"

namespace fss {

VideoEncoder::VideoEncoder(const std::filesystem::path& output, double fps, int width, int height)
    : output_(output) {
  // FFmpeg picks the container from the extension, so the temporary name keeps ".mp4".
  tmp_ = temporary_path_for(output, ".tmp.mp4");
  for (const char* cc : {"avc1", "H264", "mp4v"}) {
    const int fourcc = cv::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3]);
    if (writer_.open(tmp_.string(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), true) &&
        writer_.isOpened()) {
      codec_ = cc;
      break;
    }
    spdlog::info("video encoder {}: not available in this FFmpeg build", cc);
  }
  if (codec_.empty()) {
    // FFmpeg says no more than "failed" for an unwritable folder too: tell the two apart.
    bool writable = false;
    {
      std::ofstream probe(tmp_, std::ios::binary | std::ios::trunc);
      probe.put('\0');
      probe.close();
      writable = static_cast<bool>(probe);
    }
    discard_temporary(tmp_);
    if (!writable)
      throw RuntimeError(fmt::format("{}: cannot write (disk full or no permission)", output.string()));
    throw RuntimeError(fmt::format("{}: cannot open an MP4 encoder (tried avc1, H264, mp4v)",
                                   output.string()));
  }
}

VideoEncoder::~VideoEncoder() {
  if (done_) return;
  writer_.release();
  discard_temporary(tmp_);
}

void VideoEncoder::write(const cv::Mat& bgr) {
  writer_.write(bgr);
  ++frames_;
}

void VideoEncoder::finish() {
  if (done_) return;
  writer_.release();
  done_ = true;
  // cv::VideoWriter reports no write errors (a full disk included), so the finished file is
  // read back: it must open and its index must hold every frame written.
  cv::VideoCapture check(tmp_.string(), cv::CAP_FFMPEG);
  const double n = check.isOpened() ? check.get(cv::CAP_PROP_FRAME_COUNT) : -1.0;
  check.release();
  if (n != static_cast<double>(frames_)) {
    discard_temporary(tmp_);
    throw RuntimeError(fmt::format("{}: cannot write the video (disk full or no permission): "
                                   "{} of {} frames readable", output_.string(),
                                   n < 0 ? 0.0 : n, frames_));
  }
  commit_file(tmp_, output_);
}

}  // namespace fss
