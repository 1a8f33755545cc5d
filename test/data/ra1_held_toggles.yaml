# ra1 in calm air for 300 s, the toggles changed every 10-40 s (a 1 s stroke) and held in between, as a
# trainee flies: the flight test/test_identify.py identifies ra1 from and checks every reported value of.
canopy: ../../config/canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 3000}
duration_s: 300
toggles: [[0, 0, 0], [23.89, 0, 0], [24.89, 0.6, 0], [41.9, 0.6, 0], [42.9, 0, 0.5], [77.9, 0, 0.5], [78.9, 0.3, 0.3], [98.05, 0.3, 0.3], [99.05, 0.2, 0.7], [135, 0.2, 0.7], [136, 0.3, 0.3], [155.02, 0.3, 0.3], [156.02, 0, 0], [186.02, 0, 0], [187.02, 0.7, 0.2], [207.39, 0.7, 0.2], [208.39, 0, 0], [245.78, 0, 0], [246.78, 0.7, 0.2], [268.46, 0.7, 0.2], [269.46, 0, 0.5], [285.6, 0, 0.5], [286.6, 0.3, 0.3], [299.57, 0.3, 0.3], [300.57, 0.4, 0], [337.29, 0.4, 0], [338.29, 0.2, 0.7]]
