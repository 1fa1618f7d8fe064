# Case A (thesis 5.2): normal gravity, pressure gradient 100 dyn/cm^3, 1 P, particles 1.01 g/cm^3.
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
# Thesis quotations in the notes are cited between double quotes.
name: A
description: Normal gravity case (thesis section 5.2, Figs 5.1-5.3)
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
    Run length: Fig. 5.1 shows "$t = 0.541$ sec." and "$t = 0.811$ sec."; we run to 0.9 s and take the
    snapshots at 0, 0.541 and 0.811 s.
  - >-
    Time step: the thesis writes "Let Δt be the time step" and gives no value. dlm runs A at CFL 0.2
    (dlm.cfl below; dt_max the default 1e-3 s), as B, C, D and F. With the default CFL 0.4 A's steady
    slug speed changed by +1.06 % when dt_max and CFL were halved (17.614 -> 17.801 cm/s, docs/results at
    e7ec9cf), beyond the 1 % of issue 9, and by +0.80 % from CFL 0.2 to 0.1 (17.801 -> 17.943; observed
    order 0.41): the thesis repulsion between close spheres sets A's late slug, and it is what the step
    resolves (docs/scheme.md, section 12). CFL 0.2 takes twice the steps of 0.4. With the former
    scheme (dlm.time_scheme: thesis, multiplier_memory_frame: grid) halving both changed it by 4 %.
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
dlm:
  cfl: 0.2              # time change of the steady speed below 1 % (notes: Time step)
run:
  end_time_s: 0.9
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.541, 0.811]
