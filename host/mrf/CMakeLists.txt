# SPDX-License-Identifier: Apache-2.0
vkt_area(mrf DEPENDS sensors grid io common)
