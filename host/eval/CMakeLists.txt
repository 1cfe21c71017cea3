# SPDX-License-Identifier: Apache-2.0
# vkt_eval: offline evaluation above the onboard libraries (truth rules, scoring, the choice
# between recipes or rules by held-out scores). The CLI, the experiments and the tests may link
# it; no onboard library may (tests/layout checks it). An evaluation of another pipeline adds
# its area to DEPENDS.
vkt_area(eval DEPENDS mrf sensors grid fusion io common)
