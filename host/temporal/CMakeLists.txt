# SPDX-License-Identifier: Apache-2.0
vkt_area(temporal DEPENDS io grid mrf)
