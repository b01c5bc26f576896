# The scale benchmark's scenario (bench/bench_scale.cc, docs/benchmarks.md): the AGH octagonal
# peg (A) held at its top end by the Kuka 361, its block (B) on a table in front of the robot,
# the graph generated from 1,650 automatic seeds (1,657 states and 3,165 arcs).
robot:
  urdf: ../../robots/kuka361/kuka361.urdf
part_a:
  mesh: ../../parts/agh_peg_hole/8gon_peg.stl
  scale: 0.001                     # the STL is in millimetres
  # X_tip_A: the peg's top end (z = +50 mm in its frame) at the flange, its axis along -z of
  # the tool, so that the peg stands upright when the tool points down.
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}
part_b:
  mesh: ../../parts/agh_peg_hole/8gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.1, 0.8, 0.55], quaternion_wxyz: [1, 0, 0, 0]}    # X_base_B
obstacles:
  - name: table                    # under the block (its top at the block's bottom, z = 0.525)
    box: [0.8, 0.8, 0.05]
    pose: {position: [0.1, 0.8, 0.5], quaternion_wxyz: [1, 0, 0, 0]}
graph: {generate: {auto_seeds: 1650}}
verify: {samples: 5, seed: 1, mode: traversal, threads: 2}
