vkt_area(mrf DEPENDS grid io common)
