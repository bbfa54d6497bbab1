# Paper section 5.32 as a two-layer trim: the coaxial case of
# paper-5.32-coaxial.yaml (every geometry assumption is written there), first
# trimmed by the actuator model, then by the unsteady free-vortex-wake model
# starting from the actuator answer (docs/validation.md section 9).
# Format: docs/case_file.md.
name: paper-5.32-two-layer
flight: {advance_ratio: 0.169}
reference: {rotor: upper, point: [0, -0.5, 0]}
rotors:
  - name: upper
    blades: 2                # (assumed)
    radius: 0.945            # m
    root_cutout: 0.2         # r/R (assumed)
    chord: &chord            # m: 0.175 m to 0.95 R, taper ratio 1/3 to the tip
      - [0.95, 0.175]
      - [1.00, 0.05833]
    twist: 0.0               # untwisted
    airfoil: naca0012
    tip_mach: 0.347
    rotation: ccw            # (assumed)
    hub: [0, 0, 0]           # m
    flap: rigid
  - name: lower
    blades: 2
    radius: 0.945
    root_cutout: 0.2
    chord: *chord
    twist: 0.0
    airfoil: naca0012
    tip_mach: 0.347
    rotation: cw
    hub: [0, -0.175, 0]      # m: 0.175 m below the upper hub
    flap: rigid
controls:                    # degrees; start near the paper's layer-1 answer
  shaft:         {init: 5.0, drives: [upper.shaft, lower.shaft]}
  upper.theta0:  {init: 10.0}
  upper.theta1c: {init: 1.0}
  upper.theta1s: {init: -4.0}
  lower.theta0:  {init: 10.0}
  lower.theta1c: {init: 1.0}
  lower.theta1s: {value: -4.0, frozen: true}   # the paper's +4 deg (see above)
targets: {CFX: 0.0, CFY: 0.02, CFZ: -0.001889, CMX: 0.0, CMY: 0.0, CMZ: 0.0}
tolerance: {force: 1.0e-6, moment: 1.0e-7}
layers:
  # Layer 1: the actuator model with the static Pitt-Peters inflow and
  # Prandtl's tip loss, as in paper-5.21-two-layer.yaml. Each rotor's inflow
  # answers its own thrust and hub moments, which on this rigid coaxial are
  # what the cyclic trims; with Drees' fixed gradients layer 1's Jacobian
  # overstates the upper rotor's roll moment per degree of theta1s 2.5 times
  # (Pitt-Peters: 1.5 times) and has no thrust from theta1c
  # (docs/actuator_model.md). Layer 2 starts 354 tolerances away (407 with
  # Drees' linear inflow, 780 with uniform inflow and no tip loss; measured
  # in docs/validation.md section 9.3).
  - {model: actuator, inflow: pitt-peters, tip_loss: prandtl, radial: 40, azimuthal: 72,
     jacobian_step: 0.1, max_iterations: 20}
  # Layer 2: the unsteady free-vortex-wake model at its defaults but for a
  # 4-revolution wake; both rotors and their wakes interact in one wake
  # (docs/unsteady_model.md). With the default 8 revolutions layer 2 takes
  # 28 evaluations instead of 9 (docs/validation.md section 9.3). Its march
  # becomes periodic to 1e-4 of |C_F|; its tolerance is about 10x the noise
  # that leaves (as cases/paper-5.21-two-layer.yaml).
  - {model: unsteady, wake_revolutions: 4, jacobian: broyden, max_iterations: 12,
     tolerance: {force: 1.0e-5, moment: 5.0e-6}}
