# Case B (thesis 5.3): compact packing, pressure gradient doubled to 200 dyn/cm^3, 1 P.
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
# Thesis quotations in the notes are cited between double quotes.
name: B
description: Normal gravity compact-configuration case (thesis section 5.3, Figs 5.4-5.5)
notes:
  - >-
    Domain: the thesis gives only the channel height, "h = Height of the channel", and its Reynolds
    number is that of plane Poiseuille flow between two walls ("calculated using the following formula
    for two-dimensional flows"); we take walls at x = 0 and 1.8 cm and periodic y (period 0.8 cm) and z
    (period 3.6 cm). The side walls of a rectangular pipe are studied separately in case A-duct.
  - >-
    Lattice: "the particles are placed in different configuration, i.e., in a more compact form"; the
    same 72 spheres as case A in a 4 x 3 x 6 array (x, y, z), spacing 0.24, 0.8/3, 0.24 cm (surface gaps
    0.04 cm in x and z, just above the force range 0.0375 cm at h = R/4), bottom gap to the wall 0.025
    cm, top surface at x = 0.945 cm (about half the height), over 1.40 cm of the period, centred like
    case A in z. Solid fraction of the lattice cell 0.27 against 0.20 for case A.
  - >-
    Gradient: the text says "the pressure gradient applied is doubled" (and again "despite the fact that
    the pressure gradient is doubled"), so we use 200 dyn/cm^3; the thesis prints Re from 100 dyn/cm^3.
  - >-
    Reynolds: the thesis prints "Re = \frac{0.1 * (1.8)^2}{8 * (1.0)^2} * 100" = 4.05 for case B, which
    is inconsistent with the doubled gradient; the summary prints both, 4.05 (gradient 100, as printed)
    and 8.1 (gradient 200, as simulated).
  - >-
    Repulsion: "ρ is equal to one and half times the velocity mesh size, $\varepsilon_w = 10^{-5}$ and
    $\varepsilon_p = 2\varepsilon_w$" (eqs 12-13); units not stated, taken as CGS (dlm.collision
    defaults eps_w = 1e-5, eps_p = 2e-5 cm^3/dyn, range 1.5 h = 0.0375 cm at h = R/4).
  - >-
    Run length: Fig. 5.4 shows "$t = 0.30705$ sec." and the x velocity rises "at $t = 0.183$ sec."; we
    run to 0.8 s, like the other 1 P cases.
  - >-
    Time step: the thesis writes "Let Δt be the time step" and gives no value. dlm runs B at CFL 0.2
    (dlm.cfl below; dt_max the default 1e-3 s), as A and F: with the default CFL 0.4 its steady slug
    speed changed by +2.56 % when dt_max and CFL were halved (39.112 -> 40.115 cm/s, docs/results at
    e7ec9cf) and by +0.78 % from CFL 0.2 to 0.1 (40.115 -> 40.427); the thesis repulsion between close
    spheres is what the step resolves (docs/scheme.md, section 12). CFL 0.2 takes twice the steps of
    0.4.
domain:
  size_cm: [1.8, 0.8, 3.6]
  boundaries: [wall, periodic, periodic]
fluid:
  density_g_cm3: 1.0
  viscosity_P: 1.0
forcing:
  mean_pressure_gradient_dyn_cm3: [0.0, 0.0, 200.0]   # grad p; drives the flow along -z
  gravity_cm_s2: [-981.0, 0.0, 0.0]
particles:
  radius_cm: 0.1
  density_g_cm3: 1.01
  arrangement:
    type: lattice
    counts: [4, 3, 6]
    spacing_cm: [0.24, 0.26666666666666666, 0.24]
    first_center_cm: [0.125, 0.13333333333333333, 0.96]
dlm:
  cfl: 0.2              # time change of the steady speed below 1 % (notes: Time step)
run:
  end_time_s: 0.8
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.30705, 0.8]
