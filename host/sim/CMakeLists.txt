# SPDX-License-Identifier: Apache-2.0
vkt_area(sim DEPENDS io grid common fusion striper sensors)
