# Paper section 5.21 as a two-layer trim: the single-rotor case of
# paper-5.21-single.yaml (every geometry assumption is written there), first
# trimmed by the actuator model, then by the unsteady free-vortex-wake model
# starting from the actuator answer. The paper reports that its layer 2 moves
# the controls by about +1.1 deg (theta0), +1.4 deg (theta1c) and -0.4 deg
# (theta1s) and converges in 1-2 Newton iterations; this service's result is
# in docs/validation.md section 9. Format: docs/case_file.md.
#
# The second layer's Jacobian policy can be changed on the command line of the
# bench (build/bin/two_layer_bench CASE --jacobian fd|broyden|lower-layer) or
# by editing `jacobian:` below.
name: paper-5.21-two-layer
flight: {advance_ratio: 0.268}
reference: {rotor: rotor}
rotors:
  - name: rotor
    blades: 2
    radius: 1.143            # m (assumed, see above)
    root_cutout: 0.2         # r/R (assumed)
    chord: 0.1905            # m, untapered: R / c = 6
    twist: 0.0               # untwisted
    airfoil: naca0012
    tip_mach: 0.439
    rotation: ccw
    hub: [0, 0, 0]
    flap: rigid
controls:                    # degrees; start near the paper's layer-1 answer
  rotor.theta0:  {init: 8.0}
  rotor.theta1c: {init: 0.0}
  rotor.theta1s: {init: -4.0}
  rotor.shaft:   {value: 0.0, frozen: true}
targets: {CFY: 0.00895, CMX: 0.0, CMZ: 0.0}   # paper: C_FY = 0.0179 (see above)
tolerance: {force: 1.0e-6, moment: 1.0e-7}
layers:
  # Layer 1: the actuator model (as paper-5.21-single.yaml, but with the
  # static Pitt-Peters inflow: the paper's layer 1 is an actuator disk inside
  # a flow solver, whose inflow varies over the disk and answers the disk's
  # loading, including the hub moments of this rigid rotor, where uniform
  # inflow has no gradient at all; and with Prandtl's tip loss, which the
  # lifting line of layer 2 has by construction). Its answer and its last
  # Jacobian seed layer 2. Measured (docs/validation.md section 9.3): layer 2
  # starts 21.7 tolerances away (39 with Drees' linear inflow, 189 with
  # uniform inflow and no tip loss).
  - {model: actuator, inflow: pitt-peters, tip_loss: prandtl, radial: 40, azimuthal: 72,
     jacobian_step: 0.1, max_iterations: 20}
  # Layer 2: the unsteady free-vortex-wake model at its documented defaults
  # (docs/unsteady_model.md), Broyden-updated Jacobian (docs/architecture.md).
  # Its tolerance is 10x (force) and 50x (moment) looser than layer 1's: the
  # time march stops when the revolution-averaged loads change by < 1e-4 of
  # |C_F|, and its loads carry noise of that order (about 1e-6 on C_FY and
  # 4e-7 on the moments, docs/validation.md section 9.2), which a tighter
  # tolerance cannot resolve.
  - {model: unsteady, jacobian: broyden, max_iterations: 12,
     tolerance: {force: 1.0e-5, moment: 5.0e-6}}
