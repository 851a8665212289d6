# One slow platoon in the ego's lane, the other two lanes empty (sim/platoon_traffic.py): car following and
# the decision to pull out and pass, with nobody else to read. Everything not set here is the paper scenario's.
traffic:
  source: platoon
  vehicles: 6                    # the platoon's cars
  initial_speed_mps: [15.0, 18.0]  # the platoon's one speed, drawn per episode (its IDM v0 too)
  first_gap_m: [30.0, 60.0]      # from the ego's front bumper to the platoon's last car
  gap_m: [15.0, 25.0]            # between the platoon's cars, bumper to bumper
