# The viewer's browser test (src/cfverify/viewer/CMakeLists.txt): a generated graph of about 300
# states, verified in about 12 s. The scale benchmark's scenario (scale/agh_8gon_auto1650.yaml)
# with 150 automatic seeds instead of 1,650 and no further samples per infeasible node: most
# states put the peg where the arm cannot hold it, so most are infeasible, a few dozen reachable.
robot:
  urdf: ../../robots/kuka361/kuka361.urdf
part_a:
  mesh: ../../parts/agh_peg_hole/8gon_peg.stl
  scale: 0.001                     # the STL is in millimetres
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}     # X_tip_A
part_b:
  mesh: ../../parts/agh_peg_hole/8gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.1, 0.8, 0.55], quaternion_wxyz: [1, 0, 0, 0]}  # X_base_B
obstacles:
  - name: table                    # under the block (its top at the block's bottom, z = 0.525)
    box: [0.8, 0.8, 0.05]
    pose: {position: [0.1, 0.8, 0.5], quaternion_wxyz: [1, 0, 0, 0]}
graph: {generate: {auto_seeds: 150}}
verify: {samples: 0, seed: 1, mode: traversal, threads: 2}
