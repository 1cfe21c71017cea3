// SPDX-License-Identifier: Apache-2.0
#include "runtime/vk_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "runtime/error.h"

#define VKT_DEFINE_PFN(name) PFN_##name name = nullptr;
VKT_GLOBAL_FUNCTIONS(VKT_DEFINE_PFN)
VKT_INSTANCE_FUNCTIONS(VKT_DEFINE_PFN)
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
    // Core instance and device commands: the loader exports each of them (its trampolines).
#define VKT_LOAD_EXPORT(name)                             \
  name = reinterpret_cast<PFN_##name>(dlsym(lib, #name)); \
  if (!name && loader_error.empty())                      \
    loader_error = std::string("the Vulkan loader lacks ") + #name + " (libvulkan1 too old)";
    VKT_INSTANCE_FUNCTIONS(VKT_LOAD_EXPORT)
    VKT_DEVICE_FUNCTIONS(VKT_LOAD_EXPORT)
#undef VKT_LOAD_EXPORT
  });
  if (!loader_error.empty()) throw NoVulkanError(loader_error);
}

PFN_vkVoidFunction instance_proc_addr(VkInstance instance, const char* name) {
  load_vulkan_loader();
  return get_instance_proc(instance, name);
}

}  // namespace vkt
