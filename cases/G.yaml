# Case G (thesis 5.8): pressure gradient 200 dyn/cm^3, viscosity 10 P.
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
# Thesis quotations in the notes are cited between double quotes.
name: G
description: Increased viscosity case (thesis section 5.8, Fig. 5.11)
notes:
  - >-
    Domain: the thesis gives only the channel height, "h = Height of the channel", and its Reynolds
    number is that of plane Poiseuille flow between two walls ("calculated using the following formula
    for two-dimensional flows"); we take walls at x = 0 and 1.8 cm and periodic y (period 0.8 cm) and z
    (period 3.6 cm). The side walls of a rectangular pipe are studied separately in case A-duct.
  - >-
    Lattice: particles "covering the full domain in the y-direction and 50% in the x-direction",
    "placing the particles in three dimensional periodic arrays, close enough to form slugs": a 3 x 3 x
    8 array (x, y, z) of 72 spheres, centre spacing 0.28, 0.8/3, 0.28 cm (surface gaps 0.08, 0.067, 0.08
    cm, all above the force range 0.0375 cm), bottom gap to the wall 0.04 cm, top surface at x = 0.80 cm
    below half the height (0.9 cm), over 2.16 cm of the 3.6 cm period (solid fraction of the lattice
    cell 0.20).
  - >-
    Repulsion: "ρ is equal to one and half times the velocity mesh size, $\varepsilon_w = 10^{-5}$ and
    $\varepsilon_p = 2\varepsilon_w$" (eqs 12-13); units not stated, taken as CGS (dlm.collision
    defaults eps_w = 1e-5, eps_p = 2e-5 cm^3/dyn, range 1.5 h = 0.0375 cm at h = R/4).
  - >-
    Viscosity: "the pressure gradient applied is same as for case (F) but the value of viscosity is
    doubled", i.e. 10 P, which the printed Re = 0.081 confirms.
  - >-
    Run length: events are described "at $t = 0.5$ sec" and later "When the flow is nearly developed";
    we run to 1.0 s.
  - >-
    Time step: the thesis writes "Let Δt be the time step" and gives no value; dlm uses its defaults
    dt_max = 1e-3 s and CFL 0.4. Measured at h = 0.025 cm with the former scheme (dlm.time_scheme: thesis,
    multiplier_memory_frame: grid; docs/results): halving both lowers the steady slug speed from 5.44 to 4.75 cm/s (13 %); the
    splitting is first order in dt, and the value extrapolated to dt -> 0 is 4.07 cm/s. For
    time-accurate numbers set dlm.dt_max_s smaller (cost grows as 1/dt). Not yet remeasured with today's default scheme (docs/scheme.md).
  - >-
    Grid: the thesis discretizes the domain with a triangulation "where h is the mesh size" and gives no
    value. dlm runs G at h = R/5 = 0.02 cm (dlm.h_cm below; 90 x 40 x 180 cells), not the R/4 of the
    other cases, with the repulsion range kept at 0.0375 cm (range_h 1.875): on d/h 10, 12, 16 the
    Richardson band in space of its steady slug speed is 2.35 %, against 3.6 % at d/h 8 (issue 9 asks
    for 3 %; docs/scheme.md, section 12). It costs 2.0x the run time of d/h 8.
domain:
  size_cm: [1.8, 0.8, 3.6]
  boundaries: [wall, periodic, periodic]
fluid:
  density_g_cm3: 1.0
  viscosity_P: 10.0
forcing:
  mean_pressure_gradient_dyn_cm3: [0.0, 0.0, 200.0]   # grad p; drives the flow along -z
  gravity_cm_s2: [-981.0, 0.0, 0.0]
particles:
  radius_cm: 0.1
  density_g_cm3: 1.01
  arrangement:
    type: lattice
    counts: [3, 3, 8]
    spacing_cm: [0.28, 0.26666666666666666, 0.28]
    first_center_cm: [0.14, 0.13333333333333333, 0.58]
dlm:
  h_cm: 0.02            # space band below 3 % (notes: Grid)
  collision:
    range_h: 1.875      # 1.875 x 0.02 = 0.0375 cm, the range of the other cases
run:
  end_time_s: 1.0
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.5, 1.0]
