// SPDX-License-Identifier: Apache-2.0
// Kernel: one compute pipeline built from an embedded shader. The buffer bindings and the
// push-constant size are read from the SPIR-V, so a C++ caller that passes the wrong number of
// buffers or a push struct of the wrong size gets an error naming the shader, not a crash.
// The local size is given through specialization constants 0, 1, 2 (the shader declares
// `layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z_id = 2) in;`); further
// specialization constants take ids 3, 4, ... (extra_constants[i] is id 3 + i; the shader must
// declare each one it is given, else the constructor throws).
#pragma once
#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "runtime/descriptor_sets.h"
#include "runtime/shader_registry.h"

namespace vkt {

class Context;
class BufferBase;

struct Extent {
  uint32_t x = 1, y = 1, z = 1;
};

class Kernel {
 public:
  Kernel(Context& context, const std::string& shader,
         std::array<uint32_t, 3> local_size = {64, 1, 1},
         std::vector<uint32_t> extra_constants = {});
  ~Kernel();
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  const std::string& name() const { return name_; }
  std::array<uint32_t, 3> local_size() const { return local_size_; }
  uint32_t buffer_count() const { return interface_.storage_buffers; }
  uint32_t push_constant_bytes() const { return interface_.push_constant_bytes; }
  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }

  // Workgroups covering `elements` invocations, checked against maxComputeWorkGroupCount.
  Extent groups_for(Extent elements) const;
  void check_groups(Extent groups) const;
  // A descriptor set binding `buffers` to bindings 0..n-1 (cached per set of buffers). It stays
  // valid while the caller holds the reference (a CommandList holds those it records).
  DescriptorSetRef descriptor_set(std::span<const BufferBase* const> buffers);
  size_t cached_descriptor_sets() const { return sets_->size(); }

 private:
  Context& context_;
  std::string name_;
  std::array<uint32_t, 3> local_size_;
  ShaderInterface interface_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::unique_ptr<DescriptorSetCache> sets_;  // after set_layout_ exists
};

}  // namespace vkt
