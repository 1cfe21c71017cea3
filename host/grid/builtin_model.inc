// Generated: the built-in class model (host/grid/README.md, "Built-in model", has the command).
R"json(
{
  "format": "vkterrain-class-model",
  "version": 1,
  "classes": [
    "road",
    "rough",
    "obstacle"
  ],
  "features": [
    "height_std",
    "height_range",
    "height_disturbance",
    "max_step"
  ],
  "feature_index": [
    2,
    3,
    4,
    5
  ],
  "mean": {
    "road": [
      0.005729458760470152,
      0.021494310349225998,
      0.0037345809396356344,
      0.04396389052271843
    ],
    "rough": [
      0.026240970939397812,
      0.08021696656942368,
      0.01621578074991703,
      0.1967993676662445
    ],
    "obstacle": [
      0.538670003414154,
      1.7070332765579224,
      0.43608739972114563,
      0.9877214431762695
    ]
  },
  "stddev": {
    "road": [
      0.00867157056927681,
      0.029869548976421356,
      0.00596426147967577,
      0.10912296175956726
    ],
    "rough": [
      0.1170094832777977,
      0.36949676275253296,
      0.09745915234088898,
      0.4378245174884796
    ],
    "obstacle": [
      0.5717829465866089,
      1.8763200044631958,
      0.4900939166545868,
      1.026727557182312
    ]
  },
  "training": {
    "scans": 6,
    "cells": {
      "road": 8560,
      "rough": 27510,
      "obstacle": 4143
    }
  }
}
)json"
