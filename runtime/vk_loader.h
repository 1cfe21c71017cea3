// SPDX-License-Identifier: Apache-2.0
// Loads libvulkan.so.1 at run time and resolves the entry points the runtime uses.
// Why not link the loader: a machine without it must still run the CPU backend and get a
// one-line message naming the missing package, not a dynamic-linker failure at start-up.
#pragma once
#include <vulkan/vulkan.h>

#include <string>

#define VKT_GLOBAL_FUNCTIONS(X)             \
  X(vkCreateInstance)                       \
  X(vkEnumerateInstanceExtensionProperties) \
  X(vkEnumerateInstanceLayerProperties)     \
  X(vkEnumerateInstanceVersion)

#define VKT_INSTANCE_FUNCTIONS(X)             \
  X(vkDestroyInstance)                        \
  X(vkEnumeratePhysicalDevices)               \
  X(vkGetPhysicalDeviceProperties)            \
  X(vkGetPhysicalDeviceProperties2)           \
  X(vkGetPhysicalDeviceFeatures)              \
  X(vkGetPhysicalDeviceQueueFamilyProperties) \
  X(vkGetPhysicalDeviceMemoryProperties)      \
  X(vkEnumerateDeviceExtensionProperties)     \
  X(vkCreateDevice)                           \
  X(vkGetDeviceProcAddr)

#define VKT_DEVICE_FUNCTIONS(X)     \
  X(vkDestroyDevice)                \
  X(vkGetDeviceQueue)               \
  X(vkDeviceWaitIdle)               \
  X(vkCreateBuffer)                 \
  X(vkDestroyBuffer)                \
  X(vkGetBufferMemoryRequirements)  \
  X(vkAllocateMemory)               \
  X(vkFreeMemory)                   \
  X(vkBindBufferMemory)             \
  X(vkMapMemory)                    \
  X(vkUnmapMemory)                  \
  X(vkFlushMappedMemoryRanges)      \
  X(vkInvalidateMappedMemoryRanges) \
  X(vkCreateShaderModule)           \
  X(vkDestroyShaderModule)          \
  X(vkCreateDescriptorSetLayout)    \
  X(vkDestroyDescriptorSetLayout)   \
  X(vkCreatePipelineLayout)         \
  X(vkDestroyPipelineLayout)        \
  X(vkCreateComputePipelines)       \
  X(vkDestroyPipeline)              \
  X(vkCreatePipelineCache)          \
  X(vkDestroyPipelineCache)         \
  X(vkGetPipelineCacheData)         \
  X(vkCreateDescriptorPool)         \
  X(vkDestroyDescriptorPool)        \
  X(vkAllocateDescriptorSets)       \
  X(vkFreeDescriptorSets)           \
  X(vkUpdateDescriptorSets)         \
  X(vkCreateCommandPool)            \
  X(vkDestroyCommandPool)           \
  X(vkAllocateCommandBuffers)       \
  X(vkFreeCommandBuffers)           \
  X(vkBeginCommandBuffer)           \
  X(vkEndCommandBuffer)             \
  X(vkResetCommandBuffer)           \
  X(vkCmdBindPipeline)              \
  X(vkCmdBindDescriptorSets)        \
  X(vkCmdPushConstants)             \
  X(vkCmdDispatch)                  \
  X(vkCmdDispatchIndirect)          \
  X(vkCmdPipelineBarrier)           \
  X(vkCmdCopyBuffer)                \
  X(vkCmdFillBuffer)                \
  X(vkCmdWriteTimestamp)            \
  X(vkCmdResetQueryPool)            \
  X(vkCreateQueryPool)              \
  X(vkDestroyQueryPool)             \
  X(vkGetQueryPoolResults)          \
  X(vkQueueSubmit)                  \
  X(vkQueueWaitIdle)                \
  X(vkCreateFence)                  \
  X(vkDestroyFence)                 \
  X(vkWaitForFences)                \
  X(vkResetFences)

#define VKT_DECLARE_PFN(name) extern PFN_##name name;
VKT_GLOBAL_FUNCTIONS(VKT_DECLARE_PFN)
VKT_INSTANCE_FUNCTIONS(VKT_DECLARE_PFN)
VKT_DEVICE_FUNCTIONS(VKT_DECLARE_PFN)
#undef VKT_DECLARE_PFN

namespace vkt {

// Opens the loader once (thread-safe) and resolves every core entry point above from the
// loader's own exports: those dispatch on their first argument, so they are the same for every
// instance and device of the process, and no instance (a throw-away one of list_devices(), a
// second Context, one with or without the validation layer) ever replaces them. Throws
// NoVulkanError naming the missing package.
void load_vulkan_loader();
// An extension entry point of one instance (e.g. vkCreateDebugUtilsMessengerEXT): null when the
// instance did not enable it. Keep it with that instance, never in a process-wide pointer.
PFN_vkVoidFunction instance_proc_addr(VkInstance instance, const char* name);

}  // namespace vkt
