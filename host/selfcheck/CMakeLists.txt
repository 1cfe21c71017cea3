vkt_area(selfcheck)
