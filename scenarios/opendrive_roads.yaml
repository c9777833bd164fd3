# truckmpc scenario (schema: docs/scenarios.md). Issue 11: lanes of OpenDRIVE road networks
# (data/opendrive/, esmini samples, MPL-2.0), followed on the lane's centre line.
name: opendrive_roads
description: >-
  One lane of each OpenDRIVE sample (data/opendrive/): a motorway-like road at 22-25 m/s, an urban
  street at about 10 m/s, a road of clothoid transitions, a route across linked roads through a
  junction and an on-ramp across a road link; the lane centre is smoothed as the CSV real roads
  are, under the GCDC limits |a_lat| <= 2 m/s^2 (table 5.3), |a_long| <= 1 m/s^2, with the
  weights of table 6.4.
plants: [four_wheel]
duration_s: auto
# Every variant names its file, its road (or route) and its lane.
road:
  type: opendrive
speed:
  profile: road
  speed_limit_mps: 13.89
  # 80 % of the GCDC limit (table 5.3), as in real_road.yaml.
  max_lateral_accel_mps2: 1.6
  max_accel_mps2: 0.7
  max_decel_mps2: 0.7
  max_jerk_mps3: 0.5
  min_speed_mps: 2.0
controller:
  q_diag: [40, 40, 35, 10, 1, 15]
  qf_diag: [80, 80, 70, 20, 2, 30]
  r_diag: [1, 16]
variants:
  # The middle of three driving lanes (ids -2, -3, -4) of a 1.46 km motorway-like road.
  - name: e6mini_motorway
    road: {type: opendrive, file: data/opendrive/e6mini.xodr, road: 0, lane: -3, ds_m: 1.0}
    speed: {speed_limit_mps: 24.0, start_speed_mps: 22.0}
  # The right driving lane of a 794 m urban street.
  - name: jolengatan_urban
    road: {type: opendrive, file: data/opendrive/jolengatan.xodr, road: 1, lane: -1, ds_m: 1.0}
    speed: {speed_limit_mps: 10.0}
  # Lines, arcs of radius 100-200 m and clothoids (spiral records) between them.
  - name: curves_clothoids
    road: {type: opendrive, file: data/opendrive/curves.xodr, road: 1, lane: -1, ds_m: 1.0}
    speed: {speed_limit_mps: 13.89}
  # Road 2, then road 0 through the direct junction 8 (laneLink -1 -> -1), 1.7 km.
  - name: soderleden_route
    road: {type: opendrive, file: data/opendrive/soderleden.xodr, route: [2, 0], lane: -1, ds_m: 1.0}
    speed: {speed_limit_mps: 13.89}
  # Road 1, then road 5 by its road link (contactPoint start): the on-ramp of the network, curving
  # to radius 36 m, 166 m. (Going on into road 0 ends where the junction's laneLink -1 -> -3 leads:
  # lane -3 of road 0 narrows to 0 at s = 100 m and continues as lane -2, 1.75 m away; the loader
  # reports that jump.)
  - name: soderleden_ramp
    road: {type: opendrive, file: data/opendrive/soderleden.xodr, route: [1, 5], lane: -1, ds_m: 1.0}
    speed: {speed_limit_mps: 10.0}
