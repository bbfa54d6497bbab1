# paper-5.21-two-layer.yaml with `sectional_loads: true` on its actuator layer
# and `histories: true` on its unsteady layer: each layer-1 evaluation also
# returns the sectional loads over the disk, each layer-2 evaluation every
# blade's loads over its last revolution. Everything else, and so the trim,
# is that file's. Format: docs/case_file.md.
#
#   build/bin/trimctl solve cases/paper-5.21-histories.yaml --local
#   build/bin/trimctl evals --job JOB          # the evaluation ids, by layer
#   build/bin/trimctl history JOB-NNNNN > blade-loads.csv       # a layer-2 one
#   build/bin/trimctl plot azimuth JOB-NNNNN -o blade-loads.png # a layer-2 one
#   build/bin/trimctl plot disk JOB-NNNNN -o disk.png           # a layer-1 one
#   build/bin/trimctl export vtk JOB-NNNNN -o disk.vtu          # a layer-1 one
name: paper-5.21-histories
flight: {advance_ratio: 0.268}
reference: {rotor: rotor}
rotors:
  - name: rotor
    blades: 2
    radius: 1.143            # m (assumed, see paper-5.21-single.yaml)
    root_cutout: 0.2         # r/R (assumed)
    chord: 0.1905            # m, untapered: R / c = 6
    twist: 0.0               # untwisted
    airfoil: naca0012
    tip_mach: 0.439
    rotation: ccw
    hub: [0, 0, 0]
    flap: rigid
controls:                    # degrees
  rotor.theta0:  {init: 8.0}
  rotor.theta1c: {init: 0.0}
  rotor.theta1s: {init: -4.0}
  rotor.shaft:   {value: 0.0, frozen: true}
targets: {CFY: 0.00895, CMX: 0.0, CMZ: 0.0}
tolerance: {force: 1.0e-6, moment: 1.0e-7}
layers:
  - {model: actuator, inflow: pitt-peters, tip_loss: prandtl, radial: 40, azimuthal: 72,
     jacobian_step: 0.1, max_iterations: 20, sectional_loads: true}
  - {model: unsteady, jacobian: broyden, max_iterations: 12,
     tolerance: {force: 1.0e-5, moment: 5.0e-6}, histories: true}
