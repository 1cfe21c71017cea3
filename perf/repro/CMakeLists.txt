# SPDX-License-Identifier: Apache-2.0
# vkt_experiments: the code that reproduces the papers' tables, plots and quality studies
# (`vkterrain bench ...`, `vkterrain striper`, `vkterrain fuse`'s tables). It may use the
# simulators and the evaluation area (host/eval); the onboard libraries never use it.
vkt_area(experiments DEPENDS eval mrf striper classify grid fusion io common sim)
