vkt_area(fusion DEPENDS io common spectral texture classify)
