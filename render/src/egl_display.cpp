#include "egl_display.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <string_view>
#include <vector>

#include <EGL/eglext.h>

#include "probe/elapsed.h"

namespace probe::render::detail {
namespace {

bool hasExtension(const char* list, std::string_view name) {
    if (list == nullptr) return false;
    std::string_view all(list);
    for (std::size_t start = 0; start < all.size();) {
        std::size_t end = all.find(' ', start);
        if (end == std::string_view::npos) end = all.size();
        if (all.substr(start, end - start) == name) return true;
        start = end + 1;
    }
    return false;
}

const char* clientExtensions() { return eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS); }

// Initialises `display`; on success fills `out`, else appends the reason to `why`.
bool initialise(EGLDisplay display, const char* platform, EglDisplay& out, std::string& why) {
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY) {
        why += std::string(platform) + ": no display (" + eglErrorName(eglGetError()) + "); ";
        return false;
    }
    if (!eglInitialize(display, &major, &minor)) {
        why += std::string(platform) + ": eglInitialize failed (" + eglErrorName(eglGetError()) + "); ";
        return false;
    }
    if (major < 1 || (major == 1 && minor < 4)) {
        why += std::string(platform) + ": EGL " + std::to_string(major) + "." +
               std::to_string(minor) + " is older than 1.4; ";
        eglTerminate(display);
        return false;
    }
    out.display = display;
    out.platform = platform;
    const char* vendor = eglQueryString(display, EGL_VENDOR);
    out.vendor = vendor ? vendor : "";
    out.surfacelessContext =
        hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context");
    return true;
}

// EGL_EXT_platform_device: every enumerated device in turn, the first that initialises.
bool openDevice(EglDisplay& out, std::string& why) {
    const char* client = clientExtensions();
    if (!hasExtension(client, "EGL_EXT_platform_device") ||
        !hasExtension(client, "EGL_EXT_device_enumeration")) {
        why += "device: EGL_EXT_platform_device or EGL_EXT_device_enumeration missing; ";
        return false;
    }
    auto queryDevices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto platformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (queryDevices == nullptr || platformDisplay == nullptr) {
        why += "device: eglQueryDevicesEXT or eglGetPlatformDisplayEXT missing; ";
        return false;
    }
    EGLint count = 0;
    if (!queryDevices(0, nullptr, &count) || count <= 0) {
        why += "device: no EGL devices; ";
        return false;
    }
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
    if (!queryDevices(count, devices.data(), &count)) {
        why += "device: eglQueryDevicesEXT failed; ";
        return false;
    }
    devices.resize(std::size_t(count));
    // A GPU before Mesa's software device (both are listed where glvnd has both vendors).
    auto queryString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    auto software = [&](EGLDeviceEXT device) {
        return queryString != nullptr &&
               hasExtension(queryString(device, EGL_EXTENSIONS), "EGL_MESA_device_software");
    };
    std::stable_partition(devices.begin(), devices.end(), [&](EGLDeviceEXT d) { return !software(d); });
    for (EGLDeviceEXT device : devices) {
        EGLDisplay display = platformDisplay(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
        if (initialise(display, "device", out, why)) return true;
    }
    return false;
}

// EGL_MESA_platform_surfaceless: Mesa without any window system (llvmpipe here).
bool openSurfaceless(EglDisplay& out, std::string& why) {
    if (!hasExtension(clientExtensions(), "EGL_MESA_platform_surfaceless")) {
        why += "surfaceless: EGL_MESA_platform_surfaceless missing; ";
        return false;
    }
    auto platformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (platformDisplay == nullptr) {
        why += "surfaceless: eglGetPlatformDisplayEXT missing; ";
        return false;
    }
    EGLDisplay display = platformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    return initialise(display, "surfaceless", out, why);
}

EglDisplay open(EglPlatform platform) {
    auto start = std::chrono::steady_clock::now();
    EglDisplay out;
    std::string why;
    bool ok = false;
    switch (platform) {
        case EglPlatform::Auto: ok = openDevice(out, why) || openSurfaceless(out, why); break;
        case EglPlatform::Device: ok = openDevice(out, why); break;
        case EglPlatform::Surfaceless: ok = openSurfaceless(out, why); break;
        case EglPlatform::None: why = "EGL disabled (platform none); "; break;
    }
    if (!ok) {
        out = EglDisplay{};
        out.error = "no EGL display: " + why.substr(0, why.size() - 2);
    }
    out.openMs = msSince(start);
    return out;
}

}  // namespace

const EglDisplay& sharedDisplay(EglPlatform platform) {
    static std::mutex mutex;
    static std::map<EglPlatform, EglDisplay> displays;  // node-based: references stay valid
    std::lock_guard<std::mutex> lock(mutex);
    auto found = displays.find(platform);
    if (found == displays.end()) found = displays.emplace(platform, open(platform)).first;
    return found->second;
}

std::string eglErrorName(EGLint code) {
    switch (code) {
        case EGL_SUCCESS: return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
        case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
        case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
        case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
        case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
        case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
        case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
        case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
        default: return "EGL error " + std::to_string(code);
    }
}

}  // namespace probe::render::detail
