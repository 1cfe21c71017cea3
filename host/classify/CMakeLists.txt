vkt_area(classify DEPENDS common io)
