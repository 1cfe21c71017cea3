vkt_area(striper DEPENDS io common spectral texture classify)
