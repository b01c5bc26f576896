# The bundled peg_in_hole.yaml with a small hand-made graph (peg_in_hole.handmade-graph.json,
# configurations computed from the parts' dimensions by make_handmade_graphs.py and checked with
# `cfverify contacts`), for tests whose answer is known by construction.
robot:
  urdf: ../../robots/kuka361/kuka361.urdf
part_a:
  mesh: ../../parts/agh_peg_hole/4gon_peg.stl
  scale: 0.001                     # the STL is in millimetres
  # X_tip_A: the peg's top end (z = +50 mm in its frame) at the flange, its axis along -z of
  # the tool, so that the peg stands upright when the tool points down.
  grasp: {position: [0, 0, 0.05], quaternion_wxyz: [0, 1, 0, 0]}
part_b:
  mesh: ../../parts/agh_peg_hole/4gon_box_t5mm.stl
  scale: 0.001
  pose: {position: [0.1, 0.8, 0.55], quaternion_wxyz: [1, 0, 0, 0]}    # X_base_B
obstacles:
  - name: table                    # under the block (its top at the block's bottom, z = 0.525)
    box: [0.8, 0.8, 0.05]
    pose: {position: [0.1, 0.8, 0.5], quaternion_wxyz: [1, 0, 0, 0]}
graph:
  file: peg_in_hole.handmade-graph.json
verify: {samples: 5, seed: 1, mode: traversal}
