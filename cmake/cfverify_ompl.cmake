# OMPL 1.5's CMake package defines variables only (OMPL_INCLUDE_DIRS, OMPL_LIBRARIES): wrap
# them in an imported target, here and in cfverify's own package.
find_package(ompl 1.5 REQUIRED)
if(NOT TARGET cfverify_ompl)
  add_library(cfverify_ompl INTERFACE IMPORTED)
  set_target_properties(cfverify_ompl PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
                                                 INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()
