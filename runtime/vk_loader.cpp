#include "runtime/vk_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "runtime/error.h"

#define VKT_DEFINE_PFN(name) PFN_##name name = nullptr;
VKT_GLOBAL_FUNCTIONS(VKT_DEFINE_PFN)
VKT_INSTANCE_FUNCTIONS(VKT_DEFINE_PFN)
VKT_DEBUG_FUNCTIONS(VKT_DEFINE_PFN)
VKT_DEVICE_FUNCTIONS(VKT_DEFINE_PFN)
#undef VKT_DEFINE_PFN

namespace vkt {
namespace {
PFN_vkGetInstanceProcAddr get_instance_proc = nullptr;
std::once_flag loader_once;
std::string loader_error;
}  // namespace

void load_vulkan_loader() {
  std::call_once(loader_once, [] {
    // VKTERRAIN_VULKAN_LOADER names another loader (tests use it to play a machine without one).
    const char* override_path = std::getenv("VKTERRAIN_VULKAN_LOADER");
    const char* path = override_path && *override_path ? override_path : "libvulkan.so.1";
    void* lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib && path != override_path) lib = dlopen("libvulkan.so", RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      loader_error =
          std::string("no Vulkan loader (") + path + " not found; Debian package libvulkan1)";
      return;
    }
    get_instance_proc =
        reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(lib, "vkGetInstanceProcAddr"));
    if (!get_instance_proc) {
      loader_error = "the Vulkan loader has no vkGetInstanceProcAddr (broken libvulkan1)";
      return;
    }
#define VKT_LOAD_GLOBAL(name) \
  name = reinterpret_cast<PFN_##name>(get_instance_proc(nullptr, #name));
    VKT_GLOBAL_FUNCTIONS(VKT_LOAD_GLOBAL)
#undef VKT_LOAD_GLOBAL
  });
  if (!loader_error.empty()) throw NoVulkanError(loader_error);
}

void load_instance_functions(VkInstance instance) {
#define VKT_LOAD_INSTANCE(name) \
  name = reinterpret_cast<PFN_##name>(get_instance_proc(instance, #name));
  VKT_INSTANCE_FUNCTIONS(VKT_LOAD_INSTANCE)
  VKT_DEBUG_FUNCTIONS(VKT_LOAD_INSTANCE)
  VKT_DEVICE_FUNCTIONS(VKT_LOAD_INSTANCE)
#undef VKT_LOAD_INSTANCE
#define VKT_REQUIRE(name) \
  if (!name) throw VulkanError(std::string("the Vulkan loader lacks ") + #name);
  VKT_INSTANCE_FUNCTIONS(VKT_REQUIRE)
  VKT_DEVICE_FUNCTIONS(VKT_REQUIRE)
#undef VKT_REQUIRE
}

}  // namespace vkt
