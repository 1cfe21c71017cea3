# SPDX-License-Identifier: Apache-2.0
vkt_area(grid DEPENDS io common)
