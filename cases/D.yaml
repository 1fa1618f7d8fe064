# Case D (thesis 5.5): gradient 400 -> 10 dyn/cm^3 and particle density 1.01 -> 1.1 g/cm^3 at t = 0.402 s.
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
# Thesis quotations in the notes are cited between double quotes.
name: D
description: Reduced pressure gradient case (thesis section 5.5, Fig. 5.8)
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
    Gradient: "the pressure gradient is decreased from 400 dyn/cm³ to 10 dyn/cm³"; the printed Reynolds
    number uses 400 (16.2), the gradient before the switch.
  - >-
    Switch time: the thesis gives none, only "after the flow in the channel is nearly fully developed"
    and "At this instant the particle density is changed from 1.01 g/cm³ to 1.1 g/cm³"; we switch both
    at 0.402 s, the event time of case C, since "The behavior of both curves is identically opposite to
    that in case (C)". By then the clear-channel start-up flow has reached about 70 % of its centreline
    velocity (slowest mode decays as exp(-π² ν t / h²)) and the thesis reports the 1 P slug velocity
    nearly steady "at $t = 0.2$ sec".
  - >-
    Repulsion: "ρ is equal to one and half times the velocity mesh size, $\varepsilon_w = 10^{-5}$ and
    $\varepsilon_p = 2\varepsilon_w$" (eqs 12-13); units not stated, taken as CGS (dlm.collision
    defaults eps_w = 1e-5, eps_p = 2e-5 cm^3/dyn, range 1.5 h = 0.0375 cm at h = R/4).
  - >-
    Run length: no snapshot time is printed for case D, only that "the velocity of the slug decreases
    quickly in the z-direction as the pressure gradient is reduced suddenly"; we run to 0.6 s (about 0.2
    s after the switch; at G = 400 the CFL time step is about 6e-5 s at CFL 0.4 and h = R/4).
  - >-
    Time step: the thesis writes "Let Δt be the time step" and gives no value. dlm runs D at CFL 0.2
    (dlm.cfl below; dt_max the default 1e-3 s), as A and F: with the default CFL 0.4 its steady slug
    speed changed by +1.50 % when dt_max and CFL were halved (56.213 -> 57.057 cm/s before the event,
    docs/results at e7ec9cf; +2.08 % after it) and by +0.81 % from CFL 0.2 to 0.1 (+0.97 % after it);
    the thesis repulsion between close spheres is what the step resolves (docs/scheme.md, section 12).
    CFL 0.2 takes twice the steps of 0.4.
domain:
  size_cm: [1.8, 0.8, 3.6]
  boundaries: [wall, periodic, periodic]
fluid:
  density_g_cm3: 1.0
  viscosity_P: 1.0
forcing:
  mean_pressure_gradient_dyn_cm3: [0.0, 0.0, 400.0]   # grad p; drives the flow along -z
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
  end_time_s: 0.6
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.402, 0.6]
events:
  - time_s: 0.402
    set:
      forcing.mean_pressure_gradient_dyn_cm3: [0.0, 0.0, 10.0]
      particles.density_g_cm3: 1.1
    note: gradient 400 -> 10 dyn/cm^3 and particle density 1.01 -> 1.1 g/cm^3 (thesis 5.5)
