#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstring>
#include <vector>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <fmt/format.h>

#include "fss/context.h"
#include "fss/error.h"

namespace fss {

void keep_heap_between_frames() {
#if defined(__GLIBC__)
  // Either call also turns off glibc's dynamic thresholds (mallopt(3)), so both are set.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

struct HeadlessContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string platform;
};

namespace {

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// Initialises `display` and makes a 4.5 core context on it; returns EGL_NO_CONTEXT on failure.
EGLContext create_on(EGLDisplay display) {
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) return EGL_NO_CONTEXT;
  if (!eglBindAPI(EGL_OPENGL_API)) return EGL_NO_CONTEXT;
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  bool no_config = has_extension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context");
  if (!eglChooseConfig(display, config_attribs, &config, 1, &count) || count < 1) {
    if (!no_config) return EGL_NO_CONTEXT;
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                EGL_NONE};
  EGLContext ctx = eglCreateContext(display, config, EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) return EGL_NO_CONTEXT;
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    eglDestroyContext(display, ctx);
    return EGL_NO_CONTEXT;
  }
  return ctx;
}

}  // namespace

HeadlessContext::HeadlessContext() : impl_(std::make_unique<Impl>()) {
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::vector<std::pair<std::string, EGLDisplay>> candidates;
  // A GPU's vendor driver: the first EGL device that is not a software renderer.
  if (has_extension(client_ext, "EGL_EXT_platform_device") &&
      has_extension(client_ext, "EGL_EXT_device_enumeration")) {
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (eglQueryDevicesEXT(16, devices, &n)) {
      for (EGLint i = 0; i < n; ++i) {
        const char* dext = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
        if (has_extension(dext, "EGL_MESA_device_software")) continue;
        candidates.emplace_back(fmt::format("EGL device {}", i),
                                eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr));
      }
    }
  }
  if (has_extension(client_ext, "EGL_MESA_platform_surfaceless"))
    candidates.emplace_back("EGL surfaceless",
                            eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr));
  candidates.emplace_back("EGL default display", eglGetDisplay(EGL_DEFAULT_DISPLAY));

  for (auto& [name, display] : candidates) {
    EGLContext ctx = create_on(display);
    if (ctx == EGL_NO_CONTEXT) continue;
    if (epoxy_gl_version() < 45) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, ctx);
      continue;
    }
    impl_->display = display;
    impl_->context = ctx;
    impl_->platform = name;
    return;
  }
  throw RuntimeError(
      "no OpenGL 4.5 core context: EGL found no usable display (install Mesa's libegl-mesa0 "
      "and libgl1-mesa-dri, or a GPU driver with EGL)");
}

HeadlessContext::~HeadlessContext() {
  if (impl_ && impl_->context != EGL_NO_CONTEXT) {
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(impl_->display, impl_->context);
    eglTerminate(impl_->display);
  }
}

void HeadlessContext::make_current() {
  eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context);
}

std::string HeadlessContext::description() const {
  return fmt::format("{} via {}", gl_renderer_string(), impl_->platform);
}

std::string gl_renderer_string() {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return fmt::format("{} / {}", str(GL_RENDERER), str(GL_VERSION));
}

}  // namespace fss
