# Case A-duct: case A in a rectangular duct (no-slip walls in x and y).
# Units: CGS throughout (cm, g, s, dyn, P); every dimensional key names its unit.
# Thesis quotations in the notes are cited between double quotes.
name: A-duct
description: Case A with side walls in y (rectangular pipe cross-section 1.8 x 0.8 cm)
notes:
  - >-
    Domain: the thesis simulates "pipes with rectangular cross-sections" but gives only the height, "h =
    Height of the channel"; A-duct is case A with no-slip walls in y as well (cross-section 1.8 x 0.8
    cm, periodic in z with period 3.6 cm), to show how much side walls change the slug motion against
    the plane channel of case A.
  - >-
    Lattice: as case A ("covering the full domain in the y-direction and 50% in the x-direction") but
    with walls in y the 3 spheres per row at spacing 0.8/3 cm would leave only 0.033 cm to each side
    wall; the y rows are at 0.14, 0.40, 0.66 cm (spacing 0.26 cm, gap to each side wall 0.04 cm, gap
    between spheres 0.06 cm), so no sphere starts within the wall force range ρ/2 = 0.019 cm (h = R/4)
    of any wall nor within the particle force range ρ = 0.0375 cm of another sphere. x and z as in case
    A.
  - >-
    Repulsion: "ρ is equal to one and half times the velocity mesh size, $\varepsilon_w = 10^{-5}$ and
    $\varepsilon_p = 2\varepsilon_w$" (eqs 12-13); units not stated, taken as CGS (dlm.collision
    defaults eps_w = 1e-5, eps_p = 2e-5 cm^3/dyn, range 1.5 h = 0.0375 cm at h = R/4).
  - >-
    Run length: as case A (Fig. 5.1 shows "$t = 0.811$ sec."); we run to 0.9 s.
  - >-
    Time step: the thesis writes "Let Δt be the time step" and gives no value; dlm uses its defaults
    dt_max = 1e-3 s and CFL 0.4. Measured with the former scheme (dlm.time_scheme: thesis,
    multiplier_memory_frame: grid; docs/results): halving both lowers the steady slug speed from 3.40 to 3.15 cm/s (7 %); the
    splitting is first order in dt, and the value extrapolated to dt -> 0 is 2.90 cm/s. For
    time-accurate numbers set dlm.dt_max_s smaller (cost grows as 1/dt). Not yet remeasured with today's default scheme (docs/scheme.md).
domain:
  size_cm: [1.8, 0.8, 3.6]
  boundaries: [wall, wall, periodic]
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
    spacing_cm: [0.28, 0.26, 0.28]
    first_center_cm: [0.14, 0.14, 0.58]
run:
  end_time_s: 0.9
  output_interval_s: 0.005
  field_output_interval_s: 0.1
  snapshot_times_s: [0.0, 0.541, 0.811]
