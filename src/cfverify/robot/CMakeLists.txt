# The robot layer: URDF model, FK, Jacobian, all-branch IK, link collisions (docs/robot.md).
# KDL, urdfdom and FCL stay private: the public headers use Eigen and cfverify types only.
cfverify_add_library(robot
  SOURCES robot_model.cc kinematics.cc ik.cc collision.cc shape_mesh.cc
  PUBLIC_DEPS cfverify::geometry cfverify::common Eigen3::Eigen
  PRIVATE_DEPS ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES} fcl)
# find_package(orocos_kdl) and find_package(urdfdom) give variables, not targets.
target_include_directories(cfverify_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS}
                                                         ${urdfdom_INCLUDE_DIRS})

cfverify_add_test(cfverify_robot_test
  SOURCES robot_model_test.cc kinematics_test.cc ik_test.cc ik_ur_test.cc ik_redundant_test.cc
          dh_fk_test.cc collision_test.cc
  DEPS cfverify::robot)

# Proves that FK + Jacobian allocate nothing, by counting every malloc of the process (its own
# executable: it replaces malloc). Skipped under AddressSanitizer, which owns malloc.
cfverify_add_test(cfverify_robot_noalloc_test
  SOURCES noalloc_test.cc $<TARGET_OBJECTS:cfverify_malloc_counter>
  DEPS cfverify::robot)
