# The instructor's live-conditions tests (test/test_conditions.py): the RA-1 gliding north from
# 1500 m in calm air with no shear and no turbulence, so a wind shifts the ground track by itself.
canopy: ../../config/canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 1500, heading_deg: 0}
duration_s: 600
toggles: [[0, 0, 0]]
