#pragma once
// `fss live`: the tracked AR composite in a GLFW window, frame by frame, from a camera device
// or a video file played as if live, with a Dear ImGui panel (docs/live.md). A tool beside the
// pipeline: it drives fss::Renderer, fss::VideoPoseTracker and the photo compositor exactly as
// `fss ar` does, in the window's own OpenGL context.
#include <filesystem>
#include <string>
#include <vector>

#include "fss/scene.h"

namespace fss::live {

// One scripted input event (--events FILE): delivered through the window's GLFW callbacks, as
// the window system would, just before frame `frame` is drawn (0 = the first).
struct ScriptedEvent {
  long frame = 0;
  enum class Kind { Click, Key } kind = Kind::Click;
  double x = 0, y = 0;  // Click: window coordinates, pixels from the top-left
  int key = 0;          // Key: a GLFW key code
  int line = 0;         // where in the file, for messages
};
// "FRAME click X Y" or "FRAME key NAME" per line (NAME: a digit, a letter, "minus", "plus",
// "escape", ...); '#' starts a comment. Throws InputError naming the file and line.
std::vector<ScriptedEvent> read_events(const std::filesystem::path& file);

struct LiveOptions {
  Scene scene;                      // with scene.ar filled (flags applied)
  std::string camera;               // a device index ("0") or path ("/dev/video0"); or empty
  std::filesystem::path video;      // a file played as if live; or empty
  std::filesystem::path image;      // a photo shown as every frame (a still camera); or empty
  long frames = 0;                  // > 0: draw exactly this many frames, none skipped, then stop
  std::filesystem::path screenshot; // PNG of what the window showed at the last frame
  std::vector<ScriptedEvent> events;
  bool panel = true;
};

// What the window did, printed by `fss live` at the end (tests read it).
struct LiveResult {
  long frames = 0, tracked = 0, held = 0;
  std::uint64_t shadow_passes = 0, technique_builds = 0, mesh_uploads = 0;
  std::uint64_t placements = 0;     // clicks that moved the object
  std::string technique;
};

// Throws InputError for bad input (no such device or file, a target OpenCV cannot track)
// and RuntimeError when no window can be made (no display).
LiveResult run_live(const LiveOptions& options);

}  // namespace fss::live
