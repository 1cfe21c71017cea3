# SPDX-License-Identifier: Apache-2.0
vkt_area(sensors DEPENDS grid io common)
