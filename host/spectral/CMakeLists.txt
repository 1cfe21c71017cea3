vkt_area(spectral DEPENDS common io)
