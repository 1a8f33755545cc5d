# A whole jump's first part (jump.py): out of the door at 4000 m into calm air at 40 m/s (the
# aircraft's airspeed on the jump run, about 80 kt), freefall belly to earth, a pull at 1000 m, line
# stretch, the slider-reefed opening of the RA-1 in brakes and the canopy ride to the ground, with
# the reserve packed and an AAD armed (its default 225 m).
canopy: ../canopies/ra1.yaml
payload_mass_kg: 80
initial: {altitude_m: 4000, east_m: 0, north_m: 0, heading_deg: 0}
wind_enu_mps: [0, 0, 0]
atmosphere: isa
jump: {exit_airspeed_mps: 40, deploy_altitude_m: 1000, reserve_canopy: ../canopies/ra1_reserve.yaml}
duration_s: 900
toggles: [[0, 0, 0]]
