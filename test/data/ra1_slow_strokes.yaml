# ra1 in calm air for 300 s as ra1_held_toggles.yaml flies it, but each change of setting a 3 s stroke:
# a quasi-steady flight whose weak pitch-rate column the truncated fit used to bias (Cm_q 17 % low,
# both halves agreeing); test/test_identify.py checks that every value it reports is the file's.
canopy: ../../config/canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 3000}
duration_s: 300
toggles: [[0, 0, 0], [23.89, 0, 0], [26.89, 0.6, 0], [41.9, 0.6, 0], [44.9, 0, 0.5], [77.9, 0, 0.5], [80.9, 0.3, 0.3], [98.05, 0.3, 0.3], [101.05, 0.2, 0.7], [135, 0.2, 0.7], [138, 0.3, 0.3], [155.02, 0.3, 0.3], [158.02, 0, 0], [186.02, 0, 0], [189.02, 0.7, 0.2], [207.39, 0.7, 0.2], [210.39, 0, 0], [245.78, 0, 0], [248.78, 0.7, 0.2], [268.46, 0.7, 0.2], [271.46, 0, 0.5], [285.6, 0, 0.5], [288.6, 0.3, 0.3], [299.57, 0.3, 0.3], [302.57, 0.4, 0], [337.29, 0.4, 0], [340.29, 0.2, 0.7]]
