# The paper's simulated rover: a round Khepera-like body on two wheels (Table 1 and appendix).
# SI units: metres, metres per second; fields of view in degrees (the name says so).
body_diameter: 0.055      # 5.5 cm
wheel_diameter: 0.01      # 1 cm (kinematics use wheel surface speeds, so this is descriptive)
wheelbase: 0.055          # distance between the wheels = body diameter (as libfastsim's 2r)
max_wheel_speed: 0.005    # 0.5 cm/s wheel surface speed; network output +-0.5 means +-0.5 cm/s
ir:                       # obstacle (wall) sensors; sensor k points at heading + k * 360/count deg
  count: 8
  range: 0.075            # 7.5 cm measured from the body surface along the beam
  fov_deg: 6.0            # beam width of the paper; each beam is simulated as its one centre ray
light:                    # target (light) sensors; cone k centred on heading + k * 360/count deg
  count: 8
  range: 1.0              # 100 cm measured from the body centre
  fov_deg: 30.0           # full cone width; a light is seen by a cone if within +-fov/2 (inclusive)
