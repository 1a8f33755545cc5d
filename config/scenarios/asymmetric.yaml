# Seed demonstration 3 (Fig. 5): 0.5 asymmetric deflection held for the whole descent (the right
# toggle at half travel: delta_a = right - left = 0.5), a steady descending right-hand spiral.
canopy: ../canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 1000, east_m: 0, north_m: 0, heading_deg: 0}
wind_enu_mps: [0, 0, 0]
atmosphere: seed_linear
duration_s: 120
toggles: [[0, 0, 0.5]]
