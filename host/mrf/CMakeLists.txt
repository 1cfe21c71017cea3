vkt_area(mrf DEPENDS io common)
