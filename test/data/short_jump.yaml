# A short jump for the node's phase test (test/test_jump.py): out at 1200 m, a pull at 1000 m.
canopy: ../../config/canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 1200}
jump: {exit_airspeed_mps: 40, deploy_altitude_m: 1000, reserve_canopy: ../../config/canopies/ra1_reserve.yaml}
duration_s: 600
toggles: [[0, 0, 0]]
