#pragma once
// A headless OpenGL 4.5 core context through EGL, for the command line and tests. The
// renderer itself only needs *a* current GL 4.5 context: an AR app passes its own and never
// uses this class.
#include <memory>
#include <string>

namespace fss {

class HeadlessContext {
 public:
  // Tries, in order, EGL's device platform (a GPU's vendor driver), Mesa's surfaceless
  // platform (llvmpipe without a GPU) and the default display, and makes a 4.5 core context
  // current on this thread with no surface. Throws RuntimeError with one line saying why when
  // no context can be made.
  HeadlessContext();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  void make_current();
  // "GL 4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (LLVM 15.0.6, 256 bits)" and the platform.
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// GL_RENDERER, GL_VERSION of the current context.
std::string gl_renderer_string();

// Keeps the memory a frame frees for the next frame, for a process that renders on a software
// rasteriser (Mesa's llvmpipe). llvmpipe allocates each frame's binned scene on the heap and
// frees it when the frame is done; glibc then hands the top of the heap back to the system
// (its trim threshold rises only after large mmap'd frees), and the next frame touches fresh
// pages. One page fault per 4 KiB made the Elephant's 16-part shadow pass 105 -> 224 GPU ms
// whenever the frame before drew more than its own maps (docs/rendering.md, "The heap between
// frames"). Sets glibc's trim threshold to 512 MiB and its mmap threshold to 32 MiB, the most
// its own adaptation would reach; does nothing on other C libraries. fss's executables call it
// first thing; an application may, since it changes the whole process's allocator.
void keep_heap_between_frames();

}  // namespace fss
