name: randomize
plants: [bicycle]
duration_s: 5
road: {type: straight, length_m: 200}
speed: {profile: constant, speed_mps: 10}
randomize:
  avoidable_only: false
  max_attempts: 10
  lead: {gap_m: [25, 60], speed_mps: [5, 20], width_m: 2.5}
  brake: {count: [0, 2], t_s: [1, 4], decel_mps2: [0.5, 4], to_speed_fraction: [0, 1], resume: {after_s: [1, 2], accel_mps2: [0.5, 1]}}
  cut_in: {probability: 0.3, t_s: [1, 4], gap_m: [10, 40], relative_speed_mps: [-3, 2], duration_s: [3, 6], lane_offset_m: -3.5, width_m: 2, settling_s: 5}
