%YA800.0, 512.0, 0.0, 0.0, 1. !!open12 m baseline, mhld barrel distortion, 0a96, 0.00414029479422, -0.021640145497 L:0
---
...-.999557249008$%YAML:1.04029479422, -0.021640145497 L:0
---
...-.999557249008$%YAML:1.0
---
# TEMPLATE for gr 0.0, 1.0 ]
D1: !!open12 m baseline, mhld barrel distortion, 0a96, 0.00414029479422, -0.021640145497 L:0
---
...-.999557249008$%YAML:1.0
---
# TEMPLATE for gra010473, -3.55590700e-05]
  distortion_model: radtan
  intrinsics: [45š.587,„hs/usb3-stereo%YA.opML