// dlopen + dlsym of every ABI entry point, with messages a user can act on.
#include "plugin_loader.hpp"

#include <dlfcn.h>

#include <system_error>
#include <utility>

namespace pa::host {

std::filesystem::path default_plugin_path() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    // Without /proc the loader's search path is the only option left.
    return "libpointanim.so";
  }
  return exe.parent_path() / "libpointanim.so";
}

Plugin Plugin::open(const std::filesystem::path& path) {
  const std::string name = path.string();
  // RTLD_LOCAL: the plugin's symbols (and its copies of Embree/TBB users) stay private to it.
  void* handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    throw PluginError(name + ": cannot load the Point Animation plugin: " +
                      (why != nullptr ? why : "unknown dlopen error") +
                      " (build target pointanim_plugin, or pass --plugin PATH)");
  }
  auto close_on_error = [&](const std::string& message) {
    ::dlclose(handle);
    throw PluginError(name + ": " + message);
  };
  auto lookup = [&](const char* symbol) -> void* {
    ::dlerror();
    void* address = ::dlsym(handle, symbol);
    if (address == nullptr) {
      close_on_error(std::string("not a Point Animation plugin: symbol ") + symbol + " is missing");
    }
    return address;
  };

  PluginApi api;
  // The version comes first: an older or newer library may lack or reshape other functions.
  api.pa_abi_version = reinterpret_cast<decltype(api.pa_abi_version)>(lookup("pa_abi_version"));
  const uint32_t version = api.pa_abi_version();
  if (version != PA_ABI_VERSION) {
    close_on_error("plugin ABI version " + std::to_string(version) + ", this host needs " +
                   std::to_string(PA_ABI_VERSION));
  }
#define PA_HOST_LOOKUP(function) \
  api.function = reinterpret_cast<decltype(api.function)>(lookup(#function));
  PA_HOST_PLUGIN_FUNCTIONS(PA_HOST_LOOKUP)
#undef PA_HOST_LOOKUP
  return Plugin(handle, api, path);
}

Plugin::Plugin(Plugin&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)),
      api_(other.api_),
      path_(std::move(other.path_)) {}

Plugin& Plugin::operator=(Plugin&& other) noexcept {
  if (this != &other) {
    if (handle_ != nullptr)
      ::dlclose(handle_);
    handle_ = std::exchange(other.handle_, nullptr);
    api_ = other.api_;
    path_ = std::move(other.path_);
  }
  return *this;
}

Plugin::~Plugin() {
  if (handle_ != nullptr)
    ::dlclose(handle_);
}

std::string Plugin::version() const {
  const char* text = api_.pa_version_string();
  return text != nullptr ? text : "";
}

}  // namespace pa::host
