// SPDX-License-Identifier: Apache-2.0
#include "runtime/kernel.h"

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/vk_loader.h"

namespace vkt {
namespace {
// A value for a specialization constant the shader does not declare would be dropped without a
// word (Vulkan ignores it): e.g. a shader that kept a hard-coded constant the host now passes.
void check_extra_constants(const std::string& shader, const ShaderInterface& iface,
                           const std::vector<uint32_t>& extra) {
  for (size_t i = 0; i < extra.size(); ++i) {
    const size_t id = 3 + i;
    if (id >= 64 || !(iface.specialization_ids >> id & 1u)) {
      throw VulkanError(
          shader + ": given a value for specialization constant " + std::to_string(id) +
          ", which it does not declare (layout(constant_id = " + std::to_string(id) + "))");
    }
  }
}
}  // namespace

Kernel::Kernel(Context& context, const std::string& shader, std::array<uint32_t, 3> local_size,
               std::vector<uint32_t> extra_constants)
    : context_(context), name_(shader), local_size_(local_size) {
  ShaderCode code = shader_code(shader);
  interface_ = reflect(code);
  if (uint32_t missing = interface_.subgroup_operations & ~context.info().subgroup_operations) {
    throw VulkanError(shader + ": needs subgroup operations (" + subgroup_operation_names(missing) +
                      ") that " + context.info().name + " does not support in compute shaders");
  }
  if ((interface_.int64 || interface_.float64) && !context.info().int64_float64) {
    throw VulkanError(shader + ": needs shaderInt64 and shaderFloat64, which " +
                      context.info().name + " does not have enabled");
  }
  check_extra_constants(shader, interface_, extra_constants);
  const auto& lim = context.limits();
  uint64_t invocations = uint64_t(local_size[0]) * local_size[1] * local_size[2];
  for (int i = 0; i < 3; ++i) {
    if (local_size[i] == 0 || local_size[i] > lim.maxComputeWorkGroupSize[i]) {
      throw VulkanError(shader + ": local size " + std::to_string(local_size[i]) +
                        " exceeds the device's maxComputeWorkGroupSize");
    }
  }
  if (invocations > lim.maxComputeWorkGroupInvocations) {
    throw VulkanError(shader + ": " + std::to_string(invocations) +
                      " invocations per workgroup exceed maxComputeWorkGroupInvocations");
  }

  std::vector<VkDescriptorSetLayoutBinding> bindings(interface_.storage_buffers);
  for (uint32_t i = 0; i < interface_.storage_buffers; ++i) {
    bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  }
  VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dl.bindingCount = uint32_t(bindings.size());
  dl.pBindings = bindings.data();
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    VKT_CHECK(vkCreateDescriptorSetLayout(context.device(), &dl, nullptr, &set_layout_));
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, interface_.push_constant_bytes};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &set_layout_;
    pl.pushConstantRangeCount = interface_.push_constant_bytes ? 1 : 0;
    pl.pPushConstantRanges = &range;
    VKT_CHECK(vkCreatePipelineLayout(context.device(), &pl, nullptr, &layout_));

    VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    mi.codeSize = code.count * sizeof(uint32_t);
    mi.pCode = code.words;
    VKT_CHECK(vkCreateShaderModule(context.device(), &mi, nullptr, &module));

    std::vector<uint32_t> values = {local_size[0], local_size[1], local_size[2]};
    values.insert(values.end(), extra_constants.begin(), extra_constants.end());
    std::vector<VkSpecializationMapEntry> entries(values.size());
    for (uint32_t i = 0; i < values.size(); ++i) entries[i] = {i, i * 4, 4};
    VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(), values.size() * 4,
                              values.data()};
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = &spec;
    ci.layout = layout_;
    VKT_CHECK(vkCreateComputePipelines(context.device(), context.pipeline_cache(), 1, &ci, nullptr,
                                       &pipeline_));
  } catch (...) {
    if (module) vkDestroyShaderModule(context.device(), module, nullptr);
    if (layout_) vkDestroyPipelineLayout(context.device(), layout_, nullptr);
    if (set_layout_) vkDestroyDescriptorSetLayout(context.device(), set_layout_, nullptr);
    throw;
  }
  vkDestroyShaderModule(context.device(), module, nullptr);
  sets_ = std::make_unique<DescriptorSetCache>(context, set_layout_);
}

Kernel::~Kernel() {
  VkDevice d = context_.device();
  sets_.reset();  // sets a CommandList still holds are freed when it lets go of them
  vkDestroyPipeline(d, pipeline_, nullptr);
  vkDestroyPipelineLayout(d, layout_, nullptr);
  vkDestroyDescriptorSetLayout(d, set_layout_, nullptr);
}

Extent Kernel::groups_for(Extent e) const {
  auto div = [](uint32_t n, uint32_t d) { return n == 0 ? 0u : (n + d - 1) / d; };
  Extent g{div(e.x, local_size_[0]), div(e.y, local_size_[1]), div(e.z, local_size_[2])};
  check_groups(g);
  return g;
}

void Kernel::check_groups(Extent g) const {
  const auto& lim = context_.limits().maxComputeWorkGroupCount;
  uint32_t v[3] = {g.x, g.y, g.z};
  for (int i = 0; i < 3; ++i) {
    if (v[i] > lim[i]) {
      throw VulkanError(name_ + ": " + std::to_string(v[i]) + " workgroups along axis " +
                        std::to_string(i) + " exceed maxComputeWorkGroupCount " +
                        std::to_string(lim[i]));
    }
  }
}

DescriptorSetRef Kernel::descriptor_set(std::span<const BufferBase* const> buffers) {
  if (buffers.size() != interface_.storage_buffers) {
    throw VulkanError(name_ + ": " + std::to_string(buffers.size()) +
                      " buffers given, shader has " + std::to_string(interface_.storage_buffers) +
                      " bindings");
  }
  return sets_->get(buffers);
}

}  // namespace vkt
