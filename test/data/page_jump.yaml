# A jump the trainee flies from the page (test/test_trainer_page.py): out at 250 m with no pull
# altitude and no AAD, so the canopy opens only when the page deploys it (a low hop-and-pop, kept
# short for the test's sake).
canopy: ../../config/canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 250}
jump: {exit_airspeed_mps: 40, aad_altitude_m: null, reserve_canopy: ../../config/canopies/ra1_reserve.yaml}
duration_s: 600
toggles: [[0, 0, 0]]
