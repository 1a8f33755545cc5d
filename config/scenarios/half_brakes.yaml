# Seed demonstration 2 (Fig. 4): half brakes applied gradually, held, then released.
canopy: ../canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 1000, east_m: 0, north_m: 0, heading_deg: 0}
wind_enu_mps: [0, 0, 0]
atmosphere: seed_linear
duration_s: 120
toggles: [[0, 0, 0], [20, 0, 0], [30, 0.5, 0.5], [60, 0.5, 0.5], [65, 0, 0]]
