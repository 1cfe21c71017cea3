vkt_area(sensors DEPENDS io common)
