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
      0.0055003478191792965,
      0.02083669602870941,
      0.0037003392353653908,
      0.04234730452299118
    ],
    "rough": [
      0.023987410590052605,
      0.07322428375482559,
      0.014989151619374752,
      0.16207192838191986
    ],
    "obstacle": [
      0.48554953932762146,
      1.530074119567871,
      0.40708017349243164,
      0.8461835384368896
    ]
  },
  "stddev": {
    "road": [
      0.008268238045275211,
      0.028694678097963333,
      0.00590651435777545,
      0.10809770971536636
    ],
    "rough": [
      0.10848136991262436,
      0.34355756640434265,
      0.0940646231174469,
      0.32890811562538147
    ],
    "obstacle": [
      0.5524947047233582,
      1.8086891174316406,
      0.49963271617889404,
      0.8436338901519775
    ]
  },
  "training": {
    "scans": 6,
    "cells": {
      "road": 8544,
      "rough": 29735,
      "obstacle": 4184
    }
  }
}
)json"
