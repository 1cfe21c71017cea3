vkt_area(grid DEPENDS io common)
