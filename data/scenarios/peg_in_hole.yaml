# The paper's setting: the AGH square peg (A) held at its top end by the Kuka 361, its block (B)
# on a table in front of the robot, within easy reach. The graph is generated from three seeds
# in B's frame, the peg upright: against one wall of the hole, in a corner of the hole, and on
# the block's top (docs/verification.md, "The bundled scenarios").
robot:
  urdf: ../robots/kuka361/kuka361.urdf
part_a:
  mesh: ../parts/agh_peg_hole/4gon_peg.stl
  scale: 0.001                     # the STL is in millimetres
  # X_tip_A: the peg's top end (z = +50 mm in its frame) at the flange, its axis along -z of
  # the tool, so that the peg stands upright when the tool points down.
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}
part_b:
  mesh: ../parts/agh_peg_hole/4gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.1, 0.8, 0.55], quaternion_wxyz: [1, 0, 0, 0]}    # X_base_B
obstacles:
  - name: table                    # under the block (its top at the block's bottom, z = 0.525)
    box: [0.8, 0.8, 0.05]
    pose: {position: [0.1, 0.8, 0.5], quaternion_wxyz: [1, 0, 0, 0]}
    moves_with_b: true             # a placement sweep moves the table with the block
graph:
  generate:
    seeds:
      - {position: [0.00035359955, 0, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
      - {position: [0.00035359955, 0.00035359955, 0.03], quaternion_wxyz: [1, 0, 0, 0]}
      - {position: [0.025, 0, 0.075], quaternion_wxyz: [1, 0, 0, 0]}
verify: {samples: 5, seed: 1, mode: traversal}
# cfverify plan (docs/plan.md): from a home posture beside the table to the peg deep in the hole
# (its bottom 5 mm above the table), its face f5 flat against the hole's wall f8: the first seed.
plan:
  home: [1.0, 0.3, 1.2, 0, 1.0, 0]
  goal: '{face-face(f5,f8)}'
  max_acceleration: 2.0            # rad/s^2, every joint (the URDF gives 1 rad/s velocities)
  velocity_scaling: 0.5
  acceleration_scaling: 0.5
  compliant_speed: 0.01            # m/s
  clearance: 0.01                  # m
