vkt_area(striper DEPENDS io common sim spectral texture classify)
