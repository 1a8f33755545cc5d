# The default jump's dispersion sweep from a 300 m exit: a third of the flight, for a quick look
# (the README's picture).
scenario: ../scenarios/default.yaml
runs: 300
seed: 2026
set: {initial.altitude_m: 300}
vary:
  wind_enu_mps: {normal: {mean: [3, 0, 0], std: [1.5, 1.5, 0]}}
  initial.east_m: {uniform: [-50, 50]}
