// SPDX-License-Identifier: Apache-2.0
#include "runtime/context.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "runtime/staging_buffer.h"
#include "runtime/error.h"
#include "runtime/vk_loader.h"

namespace vkt {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
std::atomic<uint64_t> g_validation_messages{0};

bool env_flag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    ++g_validation_messages;
    std::fprintf(stderr, "vkterrain: validation: %s\n", data->pMessage);
  }
  return VK_FALSE;
}

const char* type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

int type_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

std::string version_string(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

uint32_t compute_queue_family(VkPhysicalDevice pd, uint32_t* timestamp_bits) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  for (uint32_t i = 0; i < n; ++i) {
    if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
      if (timestamp_bits) *timestamp_bits = families[i].timestampValidBits;
      return i;
    }
  }
  throw VulkanError("the device has no compute queue");
}

// VKTERRAIN_PATHS: "gpu" or "cpu" forces those code paths on any device; unset, empty or
// "device": none forced ("").
std::string forced_paths() {
  const char* v = std::getenv("VKTERRAIN_PATHS");
  std::string s = v ? v : "";
  if (s == "gpu" || s == "cpu") return s;
  if (s.empty() || s == "device") return "";
  throw VulkanError("VKTERRAIN_PATHS=" + s + " is not gpu, cpu or device");
}

DeviceInfo describe(VkPhysicalDevice pd, int index) {
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(pd, &props);
  VkPhysicalDeviceSubgroupProperties subgroup{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props2.pNext = &subgroup;
  if (props.apiVersion >= VK_API_VERSION_1_2) subgroup.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props2);

  DeviceInfo info;
  info.index = index;
  info.name = props.deviceName;
  info.type = type_name(props.deviceType);
  info.api_version = version_string(props.apiVersion);
  info.driver = props.apiVersion >= VK_API_VERSION_1_2
                    ? std::string(driver.driverName) + " " + driver.driverInfo
                    : "driver " + std::to_string(props.driverVersion);
  info.subgroup_size = subgroup.subgroupSize;
  if (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT)
    info.subgroup_operations = subgroup.supportedOperations;
  info.shared_memory_bytes = props.limits.maxComputeSharedMemorySize;
  uint32_t ts_bits = 0;
  compute_queue_family(pd, &ts_bits);
  info.timestamps = props.limits.timestampComputeAndGraphics || ts_bits > 0;
  info.timestamp_period_ns = props.limits.timestampPeriod;
  info.unified_memory = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ||
                        props.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU;
  info.paths = forced_paths();
  if (info.paths.empty()) info.paths = info.type == "cpu" ? "cpu" : "gpu";
  return info;
}

const char* kNoDriver =
    "no Vulkan driver (ICD) found; Debian package mesa-vulkan-drivers brings lavapipe";

// A throw-away instance for listing devices.
struct ListingInstance {
  VkInstance instance = VK_NULL_HANDLE;
  ListingInstance() {
    load_vulkan_loader();
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "vkterrain";
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pApplicationInfo = &app;
    VkResult r = vkCreateInstance(&ci, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER) throw NoVulkanError(kNoDriver);
    check(r, "vkCreateInstance");
  }
  ~ListingInstance() {
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t n = 0;
  VkResult r = vkEnumeratePhysicalDevices(instance, &n, nullptr);
  if (r == VK_ERROR_INITIALIZATION_FAILED || n == 0) {
    throw NoVulkanError(
        "no Vulkan device found; Debian package mesa-vulkan-drivers brings lavapipe");
  }
  std::vector<VkPhysicalDevice> devices(n);
  VKT_CHECK(vkEnumeratePhysicalDevices(instance, &n, devices.data()));
  devices.resize(n);
  return devices;
}

int requested_device(int option) {
  if (option >= 0) return option;
  if (const char* env = std::getenv("VKTERRAIN_DEVICE"); env && *env) {
    char* end = nullptr;
    long v = std::strtol(env, &end, 10);
    if (*end != '\0' || v < 0)
      throw VulkanError(std::string("VKTERRAIN_DEVICE='") + env + "' is not a device index");
    return int(v);
  }
  return -1;
}

int best_device(const std::vector<DeviceInfo>& infos, const std::vector<VkPhysicalDevice>& pds) {
  int best = 0, best_rank = -1;
  for (size_t i = 0; i < pds.size(); ++i) {
    VkPhysicalDeviceProperties p{};
    vkGetPhysicalDeviceProperties(pds[i], &p);
    if (type_rank(p.deviceType) > best_rank) best_rank = type_rank(p.deviceType), best = int(i);
  }
  return best;
}

}  // namespace

uint64_t Context::validation_message_count() { return g_validation_messages.load(); }
void Context::forget_validation_messages(uint64_t count) { g_validation_messages -= count; }

std::vector<DeviceInfo> Context::list_devices(int* chosen) {
  ListingInstance li;
  auto pds = physical_devices(li.instance);
  std::vector<DeviceInfo> infos;
  for (size_t i = 0; i < pds.size(); ++i) infos.push_back(describe(pds[i], int(i)));
  if (chosen) {
    int req = requested_device(-1);
    *chosen = req >= 0 && req < int(pds.size()) ? req : best_device(infos, pds);
  }
  return infos;
}

Context::Context(const ContextOptions& options) {
  try {
    create_instance(options.validation || env_flag("VKTERRAIN_VALIDATION"));
    pick_device(requested_device(options.device));
    create_device();
    // Discrete-GPU paths forced on a unified device stage too (as a discrete GPU would).
    use_staging_ = !info_.unified_memory || options.force_staging ||
                   env_flag("VKTERRAIN_FORCE_STAGING") || forced_paths() == "gpu";
    if (options.pipeline_cache) load_pipeline_cache();
    if (!pipeline_cache_) {
      VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
      VKT_CHECK(vkCreatePipelineCache(device_, &ci, nullptr, &pipeline_cache_));
    }
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() { release(); }

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    staging_.reset();
    save_pipeline_cache();
    if (pipeline_cache_) vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
    if (once_fence_) vkDestroyFence(device_, once_fence_, nullptr);
    if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
    if (descriptor_pool_) vkDestroyDescriptorPool(device_, descriptor_pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_ && destroy_messenger_) destroy_messenger_(instance_, messenger_, nullptr);
  if (instance_) vkDestroyInstance(instance_, nullptr);
  device_ = VK_NULL_HANDLE;
  messenger_ = VK_NULL_HANDLE;
  destroy_messenger_ = nullptr;
  instance_ = VK_NULL_HANDLE;
  pipeline_cache_ = VK_NULL_HANDLE;
  once_fence_ = VK_NULL_HANDLE;
  command_pool_ = VK_NULL_HANDLE;
  descriptor_pool_ = VK_NULL_HANDLE;
}

void Context::create_instance(bool validation) {
  load_vulkan_loader();
  std::vector<const char*> layers, extensions;
  if (validation) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> props(n);
    vkEnumerateInstanceLayerProperties(&n, props.data());
    bool found = false;
    for (auto& p : props) found |= std::strcmp(p.layerName, kValidationLayer) == 0;
    if (!found) {
      throw VulkanError(std::string("validation requested but ") + kValidationLayer +
                        " is missing (Debian package vulkan-validationlayers)");
    }
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vkterrain";
  app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  // Synchronization validation too: a missing barrier between dependent dispatches is then
  // reported even on lavapipe, whose serial execution would otherwise hide it.
  VkValidationFeatureEnableEXT enables[] = {
      VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  if (validation) ci.pNext = &features;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) throw NoVulkanError(kNoDriver);
  check(r, "vkCreateInstance");
  // The messenger's entry points belong to this instance (the only one with the extension on):
  // kept in the context, so that no other instance (list_devices(), a second context) can
  // replace them before ~Context destroys the messenger.
  auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      instance_proc_addr(instance_, "vkCreateDebugUtilsMessengerEXT"));
  destroy_messenger_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
      instance_proc_addr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
  if (validation && create_messenger && destroy_messenger_) {
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = on_validation_message;
    VKT_CHECK(create_messenger(instance_, &mi, nullptr, &messenger_));
  }
}

void Context::pick_device(int index) {
  auto pds = physical_devices(instance_);
  std::vector<DeviceInfo> infos;
  for (size_t i = 0; i < pds.size(); ++i) infos.push_back(describe(pds[i], int(i)));
  if (index >= int(pds.size())) {
    throw VulkanError("device " + std::to_string(index) + " does not exist (" +
                      std::to_string(pds.size()) + " found; see `vkterrain devices`)");
  }
  if (index < 0) index = best_device(infos, pds);
  physical_ = pds[size_t(index)];
  info_ = infos[size_t(index)];
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(physical_, &props);
  limits_ = props.limits;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  queue_family_ = compute_queue_family(physical_, &timestamp_valid_bits_);
}

void Context::create_device() {
  float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = queue_family_;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  // 64-bit integers and doubles (exact integer cell moments, host/grid), when the device has both
  // (VKTERRAIN_NO_INT64=1 leaves them off, to test what a device without them gets).
  VkPhysicalDeviceFeatures have{}, enable{};
  vkGetPhysicalDeviceFeatures(physical_, &have);
  if (have.shaderInt64 && have.shaderFloat64 && !env_flag("VKTERRAIN_NO_INT64")) {
    enable.shaderInt64 = VK_TRUE;
    enable.shaderFloat64 = VK_TRUE;
    di.pEnabledFeatures = &enable;
    info_.int64_float64 = true;
  }
  VKT_CHECK(vkCreateDevice(physical_, &di, nullptr, &device_));
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

  // One pool for the context; kernels cache their sets, so the pool stays small in practice.
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 16384};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pi.maxSets = 2048;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &size;
  VKT_CHECK(vkCreateDescriptorPool(device_, &pi, nullptr, &descriptor_pool_));

  VkCommandPoolCreateInfo ci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  ci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  ci.queueFamilyIndex = queue_family_;
  VKT_CHECK(vkCreateCommandPool(device_, &ci, nullptr, &command_pool_));
}

uint32_t Context::memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                              VkMemoryPropertyFlags preferred) const {
  int fallback = -1;
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback < 0) fallback = int(i);
  }
  if (fallback < 0) throw VulkanError("no Vulkan memory type with the required properties");
  return uint32_t(fallback);
}

VkMemoryPropertyFlags Context::memory_flags(uint32_t type_index) const {
  return memory_.memoryTypes[type_index].propertyFlags;
}

StagingBuffer& Context::staging() {
  if (!staging_) staging_ = std::make_unique<StagingBuffer>(*this);
  return *staging_;
}

void Context::run_once(const std::function<void(VkCommandBuffer)>& record) {
  if (!once_cmd_) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = command_pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VKT_CHECK(vkAllocateCommandBuffers(device_, &ai, &once_cmd_));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VKT_CHECK(vkCreateFence(device_, &fi, nullptr, &once_fence_));
  }
  VKT_CHECK(vkResetCommandBuffer(once_cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VKT_CHECK(vkBeginCommandBuffer(once_cmd_, &bi));
  record(once_cmd_);
  VKT_CHECK(vkEndCommandBuffer(once_cmd_));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &once_cmd_;
  VKT_CHECK(vkResetFences(device_, 1, &once_fence_));
  VKT_CHECK(vkQueueSubmit(queue_, 1, &si, once_fence_));
  VKT_CHECK(vkWaitForFences(device_, 1, &once_fence_, VK_TRUE, UINT64_MAX));
}

// ---- on-disk pipeline cache -------------------------------------------------------------

void Context::load_pipeline_cache() {
  std::string dir;
  if (const char* env = std::getenv("VKTERRAIN_PIPELINE_CACHE")) {
    if (!*env || std::strcmp(env, "off") == 0) return;
    dir = env;
  } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    dir = std::string(xdg) + "/vkterrain";
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    dir = std::string(home) + "/.cache/vkterrain";
  } else {
    return;
  }
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(physical_, &props);
  char uuid[2 * VK_UUID_SIZE + 1];
  for (unsigned i = 0; i < VK_UUID_SIZE; ++i)
    std::snprintf(uuid + 2 * i, 3, "%02x", props.pipelineCacheUUID[i]);
  cache_path_ = dir + "/pipelines-" + std::to_string(props.vendorID) + "-" +
                std::to_string(props.deviceID) + "-" + uuid + ".bin";

  std::vector<char> data;
  if (std::ifstream in(cache_path_, std::ios::binary); in) {
    data.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Header (Vulkan spec, vkGetPipelineCacheData): length, version, vendor, device, UUID.
  // A cache from another driver or a corrupt file is ignored, not handed to the driver.
  bool valid = data.size() >= 32;
  if (valid) {
    uint32_t header[4];
    std::memcpy(header, data.data(), 16);
    valid = header[0] >= 32 && header[2] == props.vendorID && header[3] == props.deviceID &&
            std::memcmp(data.data() + 16, props.pipelineCacheUUID, VK_UUID_SIZE) == 0;
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  if (valid) {
    ci.initialDataSize = data.size();
    ci.pInitialData = data.data();
  }
  VKT_CHECK(vkCreatePipelineCache(device_, &ci, nullptr, &pipeline_cache_));
}

void Context::save_pipeline_cache() {
  if (cache_path_.empty() || !pipeline_cache_) return;
  size_t size = 0;
  if (vkGetPipelineCacheData(device_, pipeline_cache_, &size, nullptr) != VK_SUCCESS || !size)
    return;
  std::vector<char> data(size);
  if (vkGetPipelineCacheData(device_, pipeline_cache_, &size, data.data()) != VK_SUCCESS) return;
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(cache_path_).parent_path(), ec);
  // Write then rename, so that two processes never leave a half-written cache.
  std::string tmp = cache_path_ + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) return;
    out.write(data.data(), std::streamsize(size));
    if (!out) return;
  }
  std::filesystem::rename(tmp, cache_path_, ec);
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace vkt
