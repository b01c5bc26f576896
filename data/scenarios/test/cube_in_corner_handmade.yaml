# A 10 cm cube (A) held by the Kuka 361 (0.2 m beyond the flange, the tool pointing down) in the
# concave corner of data/meshes/corner_block.obj (B; inner faces x = 0, y = 0, z = 0 of its
# frame). A low plate on the corner's floor, 1 mm beyond the cube's +x face when the cube sits
# in the corner, blocks every state in which the cube stands on the floor displaced toward +x
# (nodes 2 and 3): the revised graph loses them and their arcs. With `samples: 0` their given
# configurations decide; with sampling (`cfverify verify ... --samples 3`) the node check finds
# configurations of nodes 2 and 3 short of the plate, and the plate then blocks only the
# motions 2 -> 6 and 3 -> 4. The graph is hand-made (cube_in_corner.handmade-graph.json, by
# make_handmade_graphs.py), for tests whose answer is known by construction; the bundled
# cube_in_corner.yaml generates its graph.
robot:
  urdf: ../../robots/kuka361/kuka361.urdf
part_a:
  box: [0.1, 0.1, 0.1]
  grasp: {position: [0, 0, 0.2], quaternion_wxyz: [1, 0, 0, 0]}       # X_tip_A
part_b:
  mesh: ../../meshes/corner_block.obj
  pose: {position: [0.05, 0.8, 0.4], quaternion_wxyz: [1, 0, 0, 0]}   # X_base_B
obstacles:
  - name: plate                    # B's frame: x in [0.101, 0.105], y in [0.02, 0.08], z in [0, 0.03]
    box: [0.004, 0.06, 0.03]
    pose: {position: [0.153, 0.85, 0.415], quaternion_wxyz: [1, 0, 0, 0]}
graph:
  file: cube_in_corner.handmade-graph.json
verify: {samples: 0, seed: 1, mode: traversal}
