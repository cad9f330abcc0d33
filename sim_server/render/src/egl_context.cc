#include "egl_context.h"

#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace reach::render {
namespace {

struct DisplayChoice {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
};

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + n, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

bool initialize(EGLDisplay display) {
  if (display == EGL_NO_DISPLAY) return false;
  EGLint major = 0, minor = 0;
  return eglInitialize(display, &major, &minor) == EGL_TRUE;
}

// Hardware devices only: Mesa also lists a software device, which the surfaceless platform
// below reaches as well.
EGLDisplay hardwareDeviceDisplay(const char* client_ext) {
  if (!hasExtension(client_ext, "EGL_EXT_platform_device")) return EGL_NO_DISPLAY;
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (query_devices == nullptr || device_string == nullptr || get_display == nullptr) {
    return EGL_NO_DISPLAY;
  }
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count) || count <= 0) return EGL_NO_DISPLAY;
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
  if (!query_devices(count, devices.data(), &count)) return EGL_NO_DISPLAY;
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = device_string(devices[i], EGL_EXTENSIONS);
    if (hasExtension(ext, "EGL_MESA_device_software")) continue;
    EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (initialize(d)) return d;
  }
  return EGL_NO_DISPLAY;
}

EGLDisplay surfacelessDisplay(const char* client_ext) {
  if (!hasExtension(client_ext, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_display == nullptr) return EGL_NO_DISPLAY;
  EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  return initialize(d) ? d : EGL_NO_DISPLAY;
}

DisplayChoice chooseDisplay() {
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (EGLDisplay d = hardwareDeviceDisplay(client_ext); d != EGL_NO_DISPLAY) {
    return {d, "device"};
  }
  if (EGLDisplay d = surfacelessDisplay(client_ext); d != EGL_NO_DISPLAY) {
    return {d, "surfaceless"};
  }
  if (EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY); initialize(d)) return {d, "default"};
  return {};
}

// One display per process, never terminated: eglTerminate would invalidate the display for
// every other Renderer that shares it (EGL hands out the same handle), and the cost of
// leaving it initialised until exit is nil.
const DisplayChoice& sharedDisplay() {
  static std::once_flag once;
  static DisplayChoice choice;
  std::call_once(once, [] { choice = chooseDisplay(); });
  return choice;
}

// The default EGL_SURFACE_TYPE is EGL_WINDOW_BIT, which a surfaceless display never offers;
// pbuffer configs exist on every platform, and without one a config-less context still works.
EGLConfig chooseConfig(EGLDisplay display) {
  const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                            EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (eglChooseConfig(display, attribs, &config, 1, &n) && n >= 1) return config;
  if (hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context")) {
    return EGL_NO_CONFIG_KHR;
  }
  throw std::runtime_error("EGL: no config supports desktop OpenGL");
}

}  // namespace

EglContext::EglContext() {
  const DisplayChoice& choice = sharedDisplay();
  if (choice.display == EGL_NO_DISPLAY) {
    throw std::runtime_error(
        "EGL: no display could be initialised (tried device, surfaceless Mesa and default "
        "platforms); install libegl-mesa0 and libgl1-mesa-dri or a GPU driver");
  }
  display_ = choice.display;
  platform_ = choice.platform;
  if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("EGL: cannot bind the OpenGL API");
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            3,
                            EGL_CONTEXT_MINOR_VERSION,
                            3,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
  context_ = eglCreateContext(display_, chooseConfig(display_), EGL_NO_CONTEXT, attribs);
  if (context_ == EGL_NO_CONTEXT) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
    throw std::runtime_error(std::string("EGL: cannot create an OpenGL 3.3 core context (error ") +
                             code + ")");
  }
}

EglContext::~EglContext() {
  if (context_ != EGL_NO_CONTEXT) {
    release();
    eglDestroyContext(display_, context_);
  }
}

void EglContext::makeCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    throw std::runtime_error("EGL: cannot make the context current without a surface");
  }
}

void EglContext::release() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace reach::render
