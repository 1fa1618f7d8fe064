# Case A (thesis §5.2): normal gravity, pressure gradient 100 dyn/cm^3, 1 P, particles 1.01 g/cm^3.
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
name: A
description: Normal gravity case (thesis section 5.2, Figs 5.1-5.3)
notes:
  - "Box y, z sizes and boundaries: the thesis gives only the channel height 1.8 cm ('h = Height of the
    channel'); its Reynolds number is that of plane Poiseuille flow between the x walls, so we take
    walls at x = 0 and 1.8 cm and periodic y (period 0.8 cm) and z (period 3.6 cm)."
  - "Initial lattice: 'particles ... covering the full domain in the y-direction and 50% in the
    x-direction' (§5.1): a 3 x 3 x 8 periodic array (x, y, z), centre spacing 0.28, 0.8/3, 0.28 cm,
    the top sphere's surface at x = 0.80 cm, below half the height (0.9 cm), over 2.44 cm of the 3.6 cm period."
  - "Run length: Fig. 5.1 shows t = 0.541 and 0.811 s; we run to 0.9 s."
domain:
  size_cm: [1.8, 0.8, 3.6]
  boundaries: [wall, periodic, periodic]
fluid:
  density_g_cm3: 1.0
  viscosity_P: 1.0
forcing:
  mean_pressure_gradient_dyn_cm3: [0.0, 0.0, 100.0]   # grad p; drives the flow along -z
  gravity_cm_s2: [-981.0, 0.0, 0.0]
particles:
  radius_cm: 0.1
  density_g_cm3: 1.01
  arrangement:
    type: lattice
    counts: [3, 3, 8]
    spacing_cm: [0.28, 0.26666666666666666, 0.28]
    first_center_cm: [0.14, 0.13333333333333333, 0.58]
run:
  end_time_s: 0.9
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.541, 0.811]
