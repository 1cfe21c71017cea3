vkt_area(sim DEPENDS io grid common fusion striper)
