# SPDX-License-Identifier: Apache-2.0
vkt_area(classify DEPENDS common io)
