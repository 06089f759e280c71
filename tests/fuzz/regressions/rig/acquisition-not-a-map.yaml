%YAML:1.0
---
# Hand-made minimal record for tests of record enumeration and `tubescope info`.
units: mm
cameras:
   - { id: cam0, pair: A, side: left,  serial: "SIM-0" }
   - { id: cam1, pair: A, side: right, serial: "SIM-1" }
   - { id: cam2, pair: B, side: left,  serial: "SIM-3" }
   - { id: cam3, pair: B, side: right, serial: "SIM-3" }
board:
   type: chessboard
   cols: 9
   rows: 6
   square_mm: 25.0
world_board:
   type: chessboard
   cols: 12
   rows: 9
   square_mm: 40.0
specimen:
   nominal_diameter_mm: 203.0
   up_world: [ 0., -1., 0. ]
   base_point_world: [ 0., 0., 0. ]
   sections_mm: [ 150., 450. ]
   roi_world: { min: [ -250., -700., -150. ], max: [ 250., 50., 350. ] }
lasers:
   axis_world: [ 1., 0., 0. ]
acquisition:
   interˆž“ ŒÅßÉ0.
