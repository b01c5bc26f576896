# A 10 cm cube (A) held by the Kuka 361 (0.2 m beyond the flange, the tool pointing down) in the
# concave corner of data/meshes/corner_block.obj (B; inner faces x = 0, y = 0, z = 0 of its
# frame). The graph is generated from one seed, the cube in the corner. A low fixture plate on
# the corner's floor, 0.1 mm beyond the cube's +x face when the cube sits in the corner, blocks
# the states in which the cube tips or slides toward +x (their configurations put A into the
# plate): the revised graph loses them and their arcs (docs/verification.md).
robot:
  urdf: ../robots/kuka361/kuka361.urdf
part_a:
  box: [0.1, 0.1, 0.1]
  grasp: {position: [0, 0, 0.2], quaternion_wxyz: [1, 0, 0, 0]}       # X_tip_A
part_b:
  mesh: ../meshes/corner_block.obj
  pose: {position: [0.05, 0.8, 0.4], quaternion_wxyz: [1, 0, 0, 0]}   # X_base_B
obstacles:
  - name: plate                    # B's frame: x in [0.1001, 0.1041], y in [0.02, 0.08], z in [0, 0.03]
    box: [0.004, 0.06, 0.03]
    pose: {position: [0.1521, 0.85, 0.415], quaternion_wxyz: [1, 0, 0, 0]}
graph:
  generate:
    seeds:
      - {position: [0.05, 0.05, 0.05], quaternion_wxyz: [0, 1, 0, 0]}   # in the corner
verify: {samples: 0, seed: 1, mode: traversal}
