# Case F (thesis 5.7): pressure gradient 200 dyn/cm^3, viscosity 5 P.
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
# Thesis quotations in the notes are cited between double quotes.
name: F
description: Increased viscosity - increased pressure gradient case (thesis section 5.7, Fig. 5.10)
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
    Run length: the x velocity rises "at $t = 0.3$ sec"; we run to 1.0 s, like case E.
  - >-
    Time step: the thesis writes "Let Δt be the time step" and gives no value; dlm uses its defaults
    dt_max = 1e-3 s and CFL 0.4. Measured with the former scheme (dlm.time_scheme: thesis,
    multiplier_memory_frame: grid; docs/results): halving both lowers the steady slug speed from 10.38 to 9.13 cm/s (12 %); the
    splitting is first order in dt, and the value extrapolated to dt -> 0 is 7.88 cm/s. For
    time-accurate numbers set dlm.dt_max_s smaller (cost grows as 1/dt). With today's default scheme
    (surface markers; docs/scheme.md, section 11) and CFL 0.4 the spheres overlap by more than R/2 at
    t = 0.804 s and the run stops; with CFL 0.2 it runs to 1 s (smallest gap -0.0100 cm, steady
    7.705 cm/s; 7.705 with dt_max 5e-4 s too, since CFL 0.2 sets 2432 of its 2678 steps). So F runs
    at CFL 0.2 (dlm.cfl below), and its second time step is the convergence level dt / 4 (dt_max
    2.5e-4 s, CFL 0.1), not the level dt / 2 (dlm-dt2 in config/config.yaml), whose step is nearly its own.
domain:
  size_cm: [1.8, 0.8, 3.6]
  boundaries: [wall, periodic, periodic]
fluid:
  density_g_cm3: 1.0
  viscosity_P: 5.0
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
  cfl: 0.2              # F's spheres run away at 0.4 with the markers (notes: Time step)
run:
  end_time_s: 1.0
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.5, 1.0]
