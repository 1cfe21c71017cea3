# SPDX-License-Identifier: Apache-2.0
vkt_area(fusion DEPENDS io common spectral texture classify)
