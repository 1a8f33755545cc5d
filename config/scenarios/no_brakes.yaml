# Seed demonstration 1 (Gunasinghe et al. 2017, Fig. 3): no brakes, no wind; the motion stays
# in the vertical plane of the initial heading.
canopy: ../canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 1000, east_m: 0, north_m: 0, heading_deg: 0}
wind_enu_mps: [0, 0, 0]
atmosphere: seed_linear
duration_s: 120
toggles: [[0, 0, 0]]
