vkt_area(texture DEPENDS io common)
