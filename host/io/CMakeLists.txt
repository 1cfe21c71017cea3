vkt_area(io)
