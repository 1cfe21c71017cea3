# SPDX-License-Identifier: Apache-2.0
vkt_area(striper DEPENDS io common spectral texture classify)
