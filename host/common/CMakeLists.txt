vkt_area(common)
