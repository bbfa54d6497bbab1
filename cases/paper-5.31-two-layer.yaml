# Paper section 5.31 as a two-layer trim: the tilt rotor of
# paper-5.31-tiltrotor.yaml (every geometry assumption is written there),
# first trimmed by the actuator model with the static Pitt-Peters inflow and
# Prandtl's tip loss (as paper-5.21-two-layer.yaml), then by the unsteady free-vortex-wake model:
# both rotors and their wakes in one free wake (side by side, they interact
# only through it). The paper gives no control values for this case; the
# layer-2 counts are in docs/validation.md section 9.3. Format:
# docs/case_file.md.
name: paper-5.31-two-layer
flight: {speed: 30.0}        # m/s
reference: {rotor: right, point: [0, 0, 0]}
rotors:
  - name: left
    blades: 3
    radius: 5.8              # m: diameter 11.6 m
    root_cutout: 0.10        # r/R (assumed)
    chord: 0.64              # m (assumed)
    twist: &twist            # deg against r/R (assumed, see above)
      - [0.10, 30.0]
      - [0.20, 20.5]
      - [0.30, 13.5]
      - [0.40, 8.5]
      - [0.50, 4.8]
      - [0.60, 2.2]
      - [0.75, 0.0]
      - [0.90, -3.0]
      - [1.00, -5.0]
    airfoil: naca0012        # (assumed)
    tip_mach: 0.68
    rotation: cw
    hub: [-7.1, 0, 0]        # m (assumed)
    flap: rigid
  - name: right
    blades: 3
    radius: 5.8
    root_cutout: 0.10
    chord: 0.64
    twist: *twist
    airfoil: naca0012
    tip_mach: 0.68
    rotation: ccw
    hub: [7.1, 0, 0]
    flap: rigid
controls:                    # degrees
  shaft:   {init: 30.0, drives: [left.shaft, right.shaft]}
  theta0:  {init: 10.0, drives: [left.theta0, right.theta0]}
  theta1c: {init: 0.0, drives: [left.theta1c, right.theta1c]}
  # left.theta1s and right.theta1s are not listed: frozen at 0.
targets: {CFY: 0.015, CFZ: -0.00867, CMX: 0.0}
tolerance: {force: 1.0e-6, moment: 1.0e-7}
layers:
  - {model: actuator, inflow: pitt-peters, tip_loss: prandtl, radial: 40, azimuthal: 72,
     jacobian_step: 0.1, max_iterations: 20}
  # Layer 2: the unsteady free-vortex-wake model at its defaults but for a
  # 4-revolution wake (as cases/paper-5.32-two-layer.yaml; docs/unsteady_model.md).
  # Its march becomes periodic to 1e-4 of |C_F|; its tolerance is about 10x
  # the noise that leaves (as cases/paper-5.21-two-layer.yaml).
  - {model: unsteady, wake_revolutions: 4, jacobian: broyden, max_iterations: 12,
     tolerance: {force: 1.0e-5, moment: 5.0e-6}}
