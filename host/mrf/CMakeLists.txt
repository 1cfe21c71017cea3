vkt_area(mrf DEPENDS grid io sim common)
