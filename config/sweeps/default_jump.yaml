# Landing dispersion of the default jump (RA-1, 80 kg, exit 1000 m above the field, light
# turbulence, hands up all the way): the mean wind varies about the day's 3 m/s westerly and the
# exit point over 100 m east-west, as a spotter's error. Fly it with
#   ./dev run parafoil-sim-batch config/sweeps/default_jump.yaml --out dispersion/
scenario: ../scenarios/default.yaml
runs: 1000
seed: 2026
vary:
  wind_enu_mps: {normal: {mean: [3, 0, 0], std: [1.5, 1.5, 0]}}
  initial.east_m: {uniform: [-50, 50]}
