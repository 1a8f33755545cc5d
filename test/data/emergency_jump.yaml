# The node's emergency-procedure test (test/test_emergencies.py): out at 1500 m with no pull altitude
# (the trainee pulls by the deploy service), a line-over on the main, the RA-1's reserve.
canopy: ../../config/canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 1500}
jump: {exit_airspeed_mps: 40, malfunction: {kind: line_over, side: left},
       reserve_canopy: ../../config/canopies/ra1_reserve.yaml}
duration_s: 600
toggles: [[0, 0, 0]]
