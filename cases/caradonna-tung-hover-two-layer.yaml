# Caradonna & Tung hover rotor (NASA TM-81232, 1981) trimmed to its measured
# thrust at 8 deg collective, C_T = 0.00459, in two layers: the actuator
# model with BEMT inflow, then the unsteady free-vortex-wake model. The
# collective each layer needs is the model's error expressed as pitch
# (docs/validation.md sections 5 and 9.1). Rotor as docs/validation.md
# section 5: 2 blades, R = 1.143 m, c = 0.1905 m, NACA 0012 (builtin),
# untwisted, M_tip = 0.439, lifting span from r/R = 1/6, sea-level air.
# Format: docs/case_file.md.
name: caradonna-tung-hover-two-layer
flight: {advance_ratio: 0.0, density: 1.225, speed_of_sound: 340.3}
rotors:
  - name: rotor
    blades: 2
    radius: 1.143            # m
    root_cutout: 0.16667     # r/R
    chord: 0.1905            # m
    twist: 0.0
    airfoil: naca0012
    tip_mach: 0.439
    rotation: ccw
    hub: [0, 0, 0]
    flap: rigid
controls:
  rotor.theta0: {init: 8.0}  # deg
targets: {CFY: 0.00459}      # measured C_T at 8 deg
tolerance: {force: 1.0e-6}
layers:
  - {model: actuator, inflow: bemt, radial: 40, azimuthal: 72}
  # The unsteady model at its defaults: the hover march is not periodic, and
  # its loads are means of 12 revolutions with a standard error of about
  # 0.2% of C_T (docs/validation.md section 9.1); tolerance about 5x that.
  - {model: unsteady, jacobian: broyden, max_iterations: 12,
     tolerance: {force: 5.0e-5}}
