// SPDX-License-Identifier: Apache-2.0
#include "runtime/shader_registry.h"

#include <algorithm>
#include <unordered_map>
#include <vector>

#include "runtime/error.h"

namespace vkt {

ShaderCode shader_code(const std::string& name) {
  const auto& table = shader_registry();
  auto it = table.find(name);
  if (it == table.end()) throw VulkanError("no embedded shader named '" + name + "'");
  return it->second;
}

namespace {

// SPIR-V opcodes and decorations used below (SPIR-V spec, section 3).
enum : uint32_t {
  OpCapability = 17,
  OpTypeInt = 21,
  OpTypeFloat = 22,
  OpTypeVector = 23,
  OpTypeMatrix = 24,
  OpTypeArray = 28,
  OpTypeStruct = 30,
  OpTypePointer = 32,
  OpConstant = 43,
  OpVariable = 59,
  OpDecorate = 71,
  OpMemberDecorate = 72,
  CapabilityFloat64 = 10,
  CapabilityInt64 = 11,
  DecorationSpecId = 1,
  DecorationArrayStride = 6,
  DecorationMatrixStride = 7,
  DecorationBinding = 33,
  DecorationOffset = 35,
  StorageUniform = 2,
  StoragePushConstant = 9,
  StorageStorageBuffer = 12,
};

struct Module {
  std::unordered_map<uint32_t, std::vector<uint32_t>> types;  // id -> instruction words
  std::unordered_map<uint32_t, uint32_t> constants;           // id -> 32-bit value
  std::unordered_map<uint32_t, uint32_t> array_stride;
  std::unordered_map<uint32_t, uint32_t> matrix_stride;  // struct id * 65536 + member
  std::unordered_map<uint64_t, uint32_t> member_offset;  // struct id << 32 | member
  std::unordered_map<uint32_t, uint32_t> binding;        // variable id -> binding

  uint32_t size_of(uint32_t type) const {
    auto it = types.find(type);
    if (it == types.end()) return 0;
    const auto& w = it->second;
    switch (w[0] & 0xffff) {
      case OpTypeInt:
      case OpTypeFloat: return w[2] / 8;
      case OpTypeVector: return w[3] * size_of(w[2]);
      case OpTypeMatrix:
        return w[3] * 16;  // column-major, vec4-aligned columns (std430 upper bound)
      case OpTypeArray: {
        auto stride = array_stride.find(type);
        uint32_t n = constants.count(w[3]) ? constants.at(w[3]) : 0;
        return n * (stride != array_stride.end() ? stride->second : size_of(w[2]));
      }
      case OpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m + 2 < w.size(); ++m) {
          auto off = member_offset.find((uint64_t(type) << 32) | m);
          uint32_t o = off != member_offset.end() ? off->second : 0;
          end = std::max(end, o + size_of(w[m + 2]));
        }
        return end;
      }
      default: return 0;
    }
  }
};

// SPIR-V capabilities GroupNonUniform (61) .. GroupNonUniformQuad (68) map in order onto
// VkSubgroupFeatureFlagBits BASIC (0x1) .. QUAD (0x80) (SPIR-V spec 3.31; Vulkan spec, the
// "Subgroup Operations" table of supportedOperations).
uint32_t subgroup_bit_of_capability(uint32_t capability) {
  constexpr uint32_t kGroupNonUniform = 61, kGroupNonUniformQuad = 68;
  if (capability < kGroupNonUniform || capability > kGroupNonUniformQuad) return 0;
  return 1u << (capability - kGroupNonUniform);
}

}  // namespace

std::string subgroup_operation_names(uint32_t flags) {
  static const char* names[] = {
      "basic", "vote", "arithmetic", "ballot", "shuffle", "shuffle_relative", "clustered", "quad"};
  std::string out;
  for (int b = 0; b < 8; ++b)
    if (flags & (1u << b)) out += (out.empty() ? "" : ", ") + std::string(names[b]);
  return out;
}

ShaderInterface reflect(const ShaderCode& code) {
  if (code.count < 5 || code.words[0] != 0x07230203u) throw VulkanError("not a SPIR-V module");
  Module m;
  std::vector<std::pair<uint32_t, uint32_t>> variables;  // (pointer type, storage class) by id
  std::unordered_map<uint32_t, std::pair<uint32_t, uint32_t>> var_info;
  uint32_t out_subgroup = 0;
  bool out_int64 = false, out_float64 = false;
  uint64_t out_spec_ids = 0;
  for (size_t i = 5; i < code.count;) {
    uint32_t op = code.words[i] & 0xffff, len = code.words[i] >> 16;
    if (len == 0 || i + len > code.count) throw VulkanError("truncated SPIR-V module");
    const uint32_t* w = code.words + i;
    switch (op) {
      case OpTypeInt:
      case OpTypeFloat:
      case OpTypeVector:
      case OpTypeMatrix:
      case OpTypeArray:
      case OpTypeStruct:
      case OpTypePointer: m.types[w[1]] = std::vector<uint32_t>(w, w + len); break;
      case OpConstant:
        if (len >= 4) m.constants[w[2]] = w[3];
        break;
      case OpDecorate:
        if (len >= 4 && w[2] == DecorationArrayStride) m.array_stride[w[1]] = w[3];
        if (len >= 4 && w[2] == DecorationBinding) m.binding[w[1]] = w[3];
        if (len >= 4 && w[2] == DecorationSpecId && w[3] < 64) out_spec_ids |= uint64_t(1) << w[3];
        break;
      case OpMemberDecorate:
        if (len >= 5 && w[3] == DecorationOffset)
          m.member_offset[(uint64_t(w[1]) << 32) | w[2]] = w[4];
        break;
      case OpVariable: var_info[w[2]] = {w[1], w[3]}; break;
      case OpCapability:
        if (len >= 2) {
          out_subgroup |= subgroup_bit_of_capability(w[1]);
          out_int64 |= w[1] == CapabilityInt64;
          out_float64 |= w[1] == CapabilityFloat64;
        }
        break;
    }
    i += len;
  }
  ShaderInterface out;
  out.subgroup_operations = out_subgroup;
  out.int64 = out_int64;
  out.float64 = out_float64;
  out.specialization_ids = out_spec_ids;
  for (const auto& [id, info] : var_info) {
    auto [pointer_type, storage] = info;
    if (storage == StoragePushConstant) {
      const auto& ptr = m.types.at(pointer_type);
      out.push_constant_bytes = m.size_of(ptr[3]);
    } else if (storage == StorageStorageBuffer || storage == StorageUniform) {
      auto b = m.binding.find(id);
      if (b != m.binding.end()) out.storage_buffers = std::max(out.storage_buffers, b->second + 1);
    }
  }
  return out;
}

}  // namespace vkt
