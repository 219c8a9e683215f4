# tawex_pin design space "tawex-wide": the default space (design_space.yaml) with links 1 and 2 up to 190 mm
# and the link joint up to 80 mm along the hand (the optimum of the default space sat on those bounds).
# Keys are parameter keys of Params.with_overrides (Table 1 aliases such as exo.d_y5, indexed
# entries such as exo.d_1[0], or any other field); values in SI units (m). `initial` is where the
# optimisers start (default: the value of the base preset). Any parameter field may be added.
format: tawex-design-space/1
name: tawex-wide
# link masses follow the bar lengths (a bar of linear density bar_density [kg/m] added or removed
# along each changed translation); `none` keeps the preset's mass properties.
mass_model: bar
bar_density: 0.0972           # [kg/m] aluminium 2700 kg/m^3 x 4 mm x 9 mm section
variables:
  - {key: exo.d_y5,   lower: -0.010, upper: 0.050}    # Euler-joint offset L4 -> L5 [m] (paper 30 mm)
  - {key: exo.d_x6,   lower: -0.010, upper: 0.040}    # Euler-joint offset L5 -> L6 [m] (paper 10 mm)
  - {key: exo.d_y3,   lower: 0.090,  upper: 0.190}    # link 1 [m] (paper 120 mm)
  - {key: exo.d_y4,   lower: 0.090,  upper: 0.190}    # link 2 [m] (paper 120 mm)
  - {key: "exo.d_1[0]", lower: -0.100, upper: -0.045} # base placement on the forearm, x [m] (paper -68 mm)
  - {key: "exo.d_1[1]", lower: -0.010, upper: 0.050}  # base placement on the forearm, y [m] (paper 12 mm)
  - {key: "exo.d_7[2]", lower: -0.025, upper: -0.003} # height of L6 above the hand IMU (negative z) [m] (paper -5 mm; authors' code -25 mm)
  - {key: "exo.d_7[1]", lower: -0.080, upper: -0.010} # L6 -> hand IMU along the hand [m] (paper -30 mm)
