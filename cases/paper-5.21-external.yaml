# Paper section 5.21 as a two-layer trim whose second layer is an external
# flow solver: the case of paper-5.21-two-layer.yaml, with layer 2 run by
# whatever command the workers registered as the solver `lifting-line`
# (docs/external_solvers.md). Here that is `trim-eval`, which runs
# rotortrim's own unsteady model behind the external-solver protocol, so this
# trim gives the same answer as paper-5.21-two-layer.yaml; for a CFD code,
# register its wrapper script under the same name instead:
#   trim-worker --coordinator HOST:PORT --external lifting-line=trim-eval
#   trimctl solve cases/paper-5.21-external.yaml --local --external lifting-line=trim-eval
# Format: docs/case_file.md.
name: paper-5.21-external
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
  # Layer 1: rotortrim's actuator model, as in paper-5.21-two-layer.yaml.
  - {model: actuator, inflow: pitt-peters, tip_loss: prandtl, radial: 40, azimuthal: 72,
     jacobian_step: 0.1, max_iterations: 20}
  # Layer 2: the external solver. `settings` go to the solver in
  # request.json and are part of each evaluation's content key; trim-eval
  # reads them as the layer keys of the built-in model it runs.
  - model: external
    solver: lifting-line
    settings: {model: unsteady}   # the built-in model's defaults
    deadline: 3600           # s per evaluation (default for external solvers: 1 day)
    jacobian: broyden
    max_iterations: 12
    tolerance: {force: 1.0e-5, moment: 5.0e-6}
