%YAML:1.0
---
# Hand-made    0.
     baseline_.mm: 1.991e+02
53e-0,orld
  l_s: 60.
