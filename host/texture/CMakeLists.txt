# SPDX-License-Identifier: Apache-2.0
vkt_area(texture DEPENDS io common)
