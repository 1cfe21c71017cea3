// SPDX-License-Identifier: Apache-2.0
// The pybind11 module vkterrain._core; python/vkterrain/__init__.py re-exports it.
#include "python/src/bindings.h"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "vkterrain: terrain classification on the GPU through Vulkan compute, with a CPU "
      "reference for every pass.";
  vkt::py::register_core(m);
  vkt::py::register_classifier(m);
  vkt::py::register_features(m);
  vkt::py::register_classify(m);
}
