// SPDX-License-Identifier: Apache-2.0
// Context: one Vulkan instance, one device, one compute queue, one descriptor pool and one
// on-disk pipeline cache. Not thread-safe: use one context from one thread at a time.
#pragma once
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vkt {

class StagingBuffer;

struct DeviceInfo {
  int index = -1;
  std::string name;
  std::string type;         // discrete, integrated, virtual, cpu, other
  std::string driver;       // driver name and version
  std::string api_version;  // e.g. 1.3.238
  uint32_t subgroup_size = 0;
  uint32_t subgroup_operations = 0;  // VkSubgroupFeatureFlags usable in compute shaders (0 if none)
  uint32_t shared_memory_bytes = 0;
  bool timestamps = false;  // timestampComputeAndGraphics and valid bits on the compute queue
  double timestamp_period_ns = 0;
  bool unified_memory = false;  // CPU or integrated device: buffers are mapped directly
  // shaderInt64 and shaderFloat64, enabled on the device when both are supported (set by the
  // Context; list_devices() leaves it false).
  bool int64_float64 = false;
  // Which code paths the passes take where CPU devices and GPUs want different ones (FFT, GLCM
  // counting, ...): "cpu" on CPU devices, "gpu" on the rest; VKTERRAIN_PATHS=gpu|cpu overrides
  // it (VKTERRAIN_PATHS=gpu on lavapipe tests every discrete-GPU path, staging included).
  std::string paths;
  bool cpu_paths() const { return paths == "cpu"; }
};

struct ContextOptions {
  int device = -1;             // -1: VKTERRAIN_DEVICE if set, else the best device
  bool validation = false;     // also switched on by VKTERRAIN_VALIDATION=1
  bool force_staging = false;  // also VKTERRAIN_FORCE_STAGING=1: staging copies even when unified
  bool pipeline_cache = true;  // on-disk cache, $VKTERRAIN_PIPELINE_CACHE or ~/.cache/vkterrain
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Every device of every installed driver, in enumeration order; `chosen` gets the index
  // the default rule (discrete > integrated > virtual > CPU, or VKTERRAIN_DEVICE) would use.
  static std::vector<DeviceInfo> list_devices(int* chosen = nullptr);

  const DeviceInfo& info() const { return info_; }
  VkDevice device() const { return device_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  VkDescriptorPool descriptor_pool() const { return descriptor_pool_; }
  VkPipelineCache pipeline_cache() const { return pipeline_cache_; }
  VkCommandPool command_pool() const { return command_pool_; }
  const VkPhysicalDeviceLimits& limits() const { return limits_; }
  uint32_t timestamp_valid_bits() const { return timestamp_valid_bits_; }
  bool use_staging() const { return use_staging_; }

  // Index of a memory type with all of `required` among `type_bits`, preferring `preferred`.
  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                       VkMemoryPropertyFlags preferred = 0) const;
  VkMemoryPropertyFlags memory_flags(uint32_t type_index) const;

  // The staging buffer that uploads and downloads of device-local buffers copy through (made on
  // first use, freed with the context).
  StagingBuffer& staging();

  // Records a command buffer, submits it and waits (uploads, downloads, staging copies).
  void run_once(const std::function<void(VkCommandBuffer)>& record);

  // Validation messages (warnings and errors) seen by any context of this process.
  static uint64_t validation_message_count();
  // Tests that provoke a message on purpose take it off the count afterwards.
  static void forget_validation_messages(uint64_t count);
  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }

 private:
  void create_instance(bool validation);
  void pick_device(int index);
  void create_device();
  void load_pipeline_cache();
  void save_pipeline_cache();
  void release();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger_ = nullptr;  // this instance's own
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer once_cmd_ = VK_NULL_HANDLE;
  VkFence once_fence_ = VK_NULL_HANDLE;
  VkPhysicalDeviceLimits limits_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  uint32_t timestamp_valid_bits_ = 0;
  bool use_staging_ = false;
  std::unique_ptr<StagingBuffer> staging_;
  std::string cache_path_;
  DeviceInfo info_;
};

}  // namespace vkt
