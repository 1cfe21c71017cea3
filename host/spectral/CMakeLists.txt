# SPDX-License-Identifier: Apache-2.0
vkt_area(spectral DEPENDS common io)
